"""Run a component file with its ``onExecute`` timed, in a process of its own.

The component file is loaded as a module, its class's ``onExecute`` is wrapped with two
monotonic clock reads (about 0.1 µs each) that record when each cycle's onExecute started
and how long it took, and two reads of the thread's CPU clock (the CPU it used: the
round trips' waiting is not in it) -- and the runtime's ``OutPort.write`` and ``InPort.isNew``/``read``
likewise, to split that time -- and the file's own ``main`` is run. The component, its runtime
and its ports are the real ones; only the measurement is added. Up to ``--capacity``
cycles are kept; when the file ``<out>.dump`` appears, a helper thread writes them to
``--out`` (``.npz``) while the component keeps running.

    python -m bench.host --component RH_HandCtrlWrapper.py --class RH_HandCtrlWrapper \\
        --capacity 100000 --out host.npz -- -f rtc.conf
"""
import argparse
import importlib.util
import os
import sys
import threading
import time
from array import array

import numpy as np


def load(path):
    name = os.path.splitext(os.path.basename(path))[0]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


class Recorder:
    """Per cycle: when onExecute started, how long it took, the CPU it used, and how much
    of its time was spent in OutPort.write and in InPort.isNew/read (wrapped likewise)."""

    def __init__(self, capacity):
        self.capacity, self.i = capacity, 0
        self.arrays = {name: array("q", bytes(8 * capacity))
                       for name in ("starts", "costs", "cpu", "writes", "reads")}
        self.acc = [0, 0]    # ns in writes, reads during the current onExecute

    def wrap_on_execute(self, cls):
        on_execute, clock, acc = cls.onExecute, time.monotonic_ns, self.acc
        cpu_clock = time.thread_time_ns
        starts, costs, cpu = self.arrays["starts"], self.arrays["costs"], self.arrays["cpu"]
        writes, reads = self.arrays["writes"], self.arrays["reads"]

        def timed_on_execute(component, ec_id):
            acc[0] = acc[1] = 0
            c0 = cpu_clock()
            t0 = clock()
            ret = on_execute(component, ec_id)
            t1 = clock()
            c1 = cpu_clock()
            i = self.i
            if i < self.capacity:
                starts[i], costs[i], writes[i], reads[i] = t0, t1 - t0, acc[0], acc[1]
                cpu[i] = c1 - c0
                self.i = i + 1
            return ret

        cls.onExecute = timed_on_execute

    def wrap_port_method(self, cls, name, slot):
        method, clock, acc = getattr(cls, name), time.monotonic_ns, self.acc

        def timed(port, *args):
            t0 = clock()
            ret = method(port, *args)
            acc[slot] += clock() - t0
            return ret

        setattr(cls, name, timed)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--component", required=True, help="the component file")
    parser.add_argument("--class", dest="cls", required=True, help="the component class name")
    parser.add_argument("--capacity", type=int, required=True, help="most cycles kept")
    parser.add_argument("--out", required=True)
    parser.add_argument("args", nargs=argparse.REMAINDER, help="-- then the component's argv")
    args = parser.parse_args(argv)
    rest = args.args[1:] if args.args[:1] == ["--"] else args.args
    module = load(os.path.abspath(args.component))
    recorder = Recorder(args.capacity)
    recorder.wrap_on_execute(getattr(module, args.cls))
    runtime = module.OpenRTM_aist   # the runtime the component file chose
    recorder.wrap_port_method(runtime.OutPort, "write", 0)
    recorder.wrap_port_method(runtime.InPort, "isNew", 1)
    recorder.wrap_port_method(runtime.InPort, "read", 1)

    def dump():
        while not os.path.exists(args.out + ".dump"):
            time.sleep(0.05)
        count = recorder.i
        np.savez(args.out + ".tmp.npz", **{name: np.frombuffer(values, dtype=np.int64)[:count]
                                           for name, values in recorder.arrays.items()})
        os.replace(args.out + ".tmp.npz", args.out)

    threading.Thread(target=dump, name="bench-host-dump", daemon=True).start()
    return module.main([args.component] + rest)


if __name__ == "__main__":
    sys.exit(main())
