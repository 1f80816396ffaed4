"""Run a component file with its ``onExecute`` timed, in a process of its own.

The component file is loaded as a module, its class's ``onExecute`` is wrapped with two
monotonic clock reads (about 0.1 µs each) that record when each cycle's onExecute started
and how long it took, and the file's own ``main`` is run. The component, its runtime
and its ports are the real ones; only the measurement is added. After ``--count``
cycles the records go to ``--out`` (``.npz``) from a helper thread, while the component
keeps running.

    python -m bench.host --component RH_HandCtrlWrapper.py --class RH_HandCtrlWrapper \\
        --count 20000 --out host.npz -- -f rtc.conf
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


def instrument(cls, count, done):
    """Wrap cls.onExecute; return (start ns, duration ns) arrays filled for count cycles,
    then ``done`` is set."""
    starts = array("q", bytes(8 * count))
    costs = array("q", bytes(8 * count))
    state = [0]
    on_execute, clock = cls.onExecute, time.monotonic_ns

    def timed_on_execute(self, ec_id):
        t0 = clock()
        ret = on_execute(self, ec_id)
        t1 = clock()
        i = state[0]
        if i < count:
            starts[i] = t0
            costs[i] = t1 - t0
            state[0] = i + 1
            if i + 1 == count:
                done.set()
        return ret

    cls.onExecute = timed_on_execute
    return starts, costs


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--component", required=True, help="the component file")
    parser.add_argument("--class", dest="cls", required=True, help="the component class name")
    parser.add_argument("--count", type=int, required=True, help="cycles to record")
    parser.add_argument("--out", required=True)
    parser.add_argument("args", nargs=argparse.REMAINDER, help="-- then the component's argv")
    args = parser.parse_args(argv)
    rest = args.args[1:] if args.args[:1] == ["--"] else args.args
    module = load(os.path.abspath(args.component))
    done = threading.Event()
    starts, costs = instrument(getattr(module, args.cls), args.count, done)

    def dump():
        done.wait()
        np.savez(args.out + ".tmp.npz", starts=np.frombuffer(starts, dtype=np.int64),
                 costs=np.frombuffer(costs, dtype=np.int64))
        os.replace(args.out + ".tmp.npz", args.out)

    threading.Thread(target=dump, name="bench-host-dump", daemon=True).start()
    return module.main([args.component] + rest)


if __name__ == "__main__":
    sys.exit(main())
