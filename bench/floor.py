"""The floor under a port's CPU cost: bare omniORBpy ``InPortCdr.put`` calls between two
processes on loopback, no runtime, no component.

A server process holds one ``OpenRTM::InPortCdr`` servant whose ``put`` returns PORT_OK
at once; a client process runs a loop on absolute deadlines, first alone, then calling
``put`` ``--calls`` times per cycle with a TimedDoubleSeq-sized payload (the difference
is the calls' cost). The CPU of each process per call is what any Python
runtime on omniORBpy pays per data-port sample on this machine, before doing anything
of its own -- the component at 1 kHz with four connected ports pays it four times a
cycle (two calls made, two served).

    python -m bench.floor serve --ior-file FILE [--unix]
    python -m bench.floor call --ior-file FILE --rate 1000 --duration 10 --calls 2
    python -m bench.floor both --ior-file FILE --peer-ior-file PEER [--peer-ior-file PEER2]
                               [--unix] [--batched] --rate 1000 ...

``both`` is the component's pattern in one process: it serves puts (its sink's IOR in
FILE) and, once every PEER file exists, makes ``--calls`` puts per cycle to each sink
named there for ``--duration``; with a peer that also puts to it each cycle, the
process's CPU is what these ports cost a Python component in one process (GIL
hand-overs between the loop and the ORB thread included) before any runtime work. The
sinks may be the InPorts of a live OpenRTM component (the IORs its connector profiles
publish), and FILE's sink the target of that component's OutPorts.

``--batched`` (``both``): each cycle's puts are all sent before any reply is awaited
(omniORB's AMI pollers), the one way omniORB offers to batch flush writes.

``--unix``: the server also publishes omniORB's Unix-domain endpoint (as the project's
rtc.conf does), which the client then uses. ``--call-timeout MS`` (``both``): the puts
made carry that deadline, as every OpenRTM component's do (OpenRTM's default
``-ORBclientCallTimeOutPeriod``, rtmlite's flush put bound); omniORB then waits for the
socket with ``poll()`` before each send and each receive of them.
"""
import argparse
import os
import sys
import time

import omniORB
from omniORB import CORBA, tcInternal
from rtctree.rtc import RTC, OpenRTM, OpenRTM__POA

from rtmlite import rtcd

ORB_ARGS = ["-ORBendPoint", "giop:tcp:127.0.0.1:"]
PAYLOAD_VALUES = 7     # JointGripVel's size: six joint velocities and the gripper's


def _payload():
    """A little-endian TimedDoubleSeq of PAYLOAD_VALUES zeros, as a peer decodes it
    (marshalled once: what is measured is the call). Needs the ORB initialised."""
    value = RTC.TimedDoubleSeq(RTC.Time(0, 0), [0.0] * PAYLOAD_VALUES)
    return omniORB.cdrMarshal(tcInternal.typeCodeFromClassOrRepoId(RTC.TimedDoubleSeq),
                              value, True)


class _Sink(OpenRTM__POA.InPortCdr):
    served = 0      # puts answered (read once at the end: no lock)

    def put(self, data):
        self.served += 1
        return OpenRTM.PORT_OK


def _serving(ior_file, unix):
    """An ORB serving one _Sink, its IOR written to ior_file; (the ORB, the sink)."""
    orb = CORBA.ORB_init(["floor"] + ORB_ARGS + ["-ORBendPoint", "giop:unix:"] * unix,
                         CORBA.ORB_ID)
    poa = orb.resolve_initial_references("RootPOA")
    poa._get_the_POAManager().activate()
    sink = _Sink()
    ref = poa.servant_to_reference(sink)
    with open(ior_file + ".tmp", "w", encoding="ascii") as f:
        f.write(orb.object_to_string(ref))
    os.replace(ior_file + ".tmp", ior_file)
    return orb, sink


def serve(ior_file, unix=False):
    _serving(ior_file, unix)[0].run()


def _loop(puts, payload, rate, count):
    """count cycles on absolute deadlines, each calling every put of puts with payload;
    CPU seconds used."""
    period = round(1e9 / rate)
    clock, sleep = time.monotonic_ns, time.sleep
    cpu0 = time.process_time()
    deadline = clock()
    for _ in range(count):
        for put in puts:
            put(payload)
        deadline += period
        delay = deadline - clock()
        if delay > 0:
            sleep(delay / 1e9)
    return time.process_time() - cpu0


def call(ior_file, rate, duration, calls):
    """Print the CPU seconds of the loop alone and with `calls` puts per cycle (half of
    duration each), and the number of puts made."""
    orb = CORBA.ORB_init(["floor"] + ORB_ARGS, CORBA.ORB_ID)
    with open(ior_file, encoding="ascii") as f:
        sink = orb.string_to_object(f.read())._narrow(OpenRTM.InPortCdr)
    payload = _payload()
    sink.put(payload)  # connect before measuring
    count = max(1, round(duration * rate / 2))
    alone = _loop((), payload, rate, count)
    with_calls = _loop((sink.put,) * calls, payload, rate, count)
    print("%f %f %d" % (alone, with_calls, count * calls), flush=True)
    orb.destroy()


def _batched(sinks, calls, timeout_ms):
    """One callable making every put of a cycle at once: each sent through omniORB's AMI
    poller (``invoke_sendp``, what a ``sendp_put`` stub of ``omniidl -Wbami`` calls), then
    every reply collected -- the cycle's puts in flight together instead of one round
    trip after another."""
    descriptor = OpenRTM.InPortCdr._d_put
    targets = tuple(sink._obj for sink in sinks for _ in range(calls))
    wait_ms = timeout_ms or 1000

    def put_all(payload):
        pollers = [obj.invoke_sendp("put", descriptor, (payload,), "put_excep")
                   for obj in targets]
        for poller in pollers:
            poller.poll("put", wait_ms)
    return (put_all,)


def both(ior_file, peer_ior_files, rate, duration, calls, unix=False, call_timeout_ms=0,
         batched=False):
    """Serve (as serve()) and, once every file of peer_ior_files exists, put to each of
    those sinks `calls` times per cycle (each put with a deadline of call_timeout_ms, 0:
    none; with batched, all of a cycle's puts sent before any reply is awaited) for
    duration; print the CPU seconds of the process and of the loop's thread over the
    loop, the puts made, and the puts served over the loop."""
    orb, own_sink = _serving(ior_file, unix)
    while not all(os.path.exists(path) for path in peer_ior_files):
        time.sleep(0.01)
    payload = _payload()
    sinks = []
    for path in peer_ior_files:
        with open(path, encoding="ascii") as f:
            sink = orb.string_to_object(f.read())._narrow(OpenRTM.InPortCdr)
        if call_timeout_ms:
            omniORB.setClientCallTimeout(sink, call_timeout_ms)
        sink.put(payload)   # connect before measuring
        sinks.append(sink)
    if batched:
        puts = _batched(sinks, calls, call_timeout_ms)
        puts[0](payload)    # the AMI invoker's threads start before measuring
    else:
        puts = tuple(sink.put for sink in sinks for _ in range(calls))
    count = max(1, round(duration * rate))
    thread0, served0 = time.thread_time(), own_sink.served
    used = _loop(puts, payload, rate, count)
    print("%f %f %d %d" % (used, time.thread_time() - thread0, count * len(sinks) * calls,
                           own_sink.served - served0), flush=True)
    orb.destroy()
    # The AMI invoker's threads (--batched) outlive destroy(); interpreter teardown with
    # them about aborts the process (SIGABRT, seen 1 run in 15), as rtcd.leave explains.
    rtcd.leave(0)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("serve")
    s.add_argument("--ior-file", required=True)
    s.add_argument("--unix", action="store_true", help="publish giop:unix: as well")
    c = sub.add_parser("call")
    c.add_argument("--ior-file", required=True)
    c.add_argument("--rate", type=float, default=1000.0)
    c.add_argument("--duration", type=float, default=10.0)
    c.add_argument("--calls", type=int, default=2)
    b = sub.add_parser("both")
    b.add_argument("--ior-file", required=True)
    b.add_argument("--peer-ior-file", required=True, action="append",
                   help="a sink to put to (repeatable: one more sink per file)")
    b.add_argument("--unix", action="store_true", help="publish giop:unix: as well")
    b.add_argument("--rate", type=float, default=1000.0)
    b.add_argument("--duration", type=float, default=10.0)
    b.add_argument("--calls", type=int, default=2)
    b.add_argument("--call-timeout", type=int, default=0, metavar="MS",
                   help="deadline of each put made, in ms (0: none)")
    b.add_argument("--batched", action="store_true",
                   help="send all of a cycle's puts before awaiting any reply (AMI pollers)")
    args = parser.parse_args(argv)
    if args.command == "both":
        both(args.ior_file, args.peer_ior_file, args.rate, args.duration, args.calls, args.unix,
             args.call_timeout, args.batched)
    elif args.command == "serve":
        serve(args.ior_file, args.unix)
    else:
        call(args.ior_file, args.rate, args.duration, args.calls)
    return 0


if __name__ == "__main__":
    sys.exit(main())
