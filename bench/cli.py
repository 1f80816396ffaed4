"""``python -m bench``: run the cases, print the table, write the JSON.

    python -m bench                        # default: 20 s windows, both runtimes if OpenRTM exists
    python -m bench --full                 # 10-minute windows
    python -m bench --runtime embedded --duration 5 --cases bare,main
    python -m bench --peer cxx             # the C++ OpenRTM-aist peer (bench/cxx/build.sh first)
    python -m bench --baseline DIR         # also the component, rtmlite, rtc.conf of DIR
"""
import argparse
import datetime
import json
import math
import os
import shlex
import shutil
import sys
import tempfile
import time

import numpy as np

from bench import cases, cxxpeer, machine, procs, report
from bench.procs import REPO
from rh_lab.processes import Processes
from rtmlite import affinity

DEFAULT_CASES = ("bare", "floor", "main", "cost", "throughput")
CASES = DEFAULT_CASES + ("instructions",)
"""``instructions`` (callgrind, a few minutes) only when asked for."""
RUNTIMES = ("embedded", "openrtm")
PEERS = ("python", "cxx")
OPENRTM_CANDIDATES = (sys.executable, "/opt/openrtm-venv/bin/python")
FULL_DURATION_S = 600.0
UNIX_DIR_KEY = "ORBunixTransportDirectory"   # omniORB reads its parameters from the environment


def find_openrtm_python():
    """The first candidate interpreter that can import OpenRTM_aist, or None."""
    for python in OPENRTM_CANDIDATES:
        if os.path.exists(python) and machine.interpreter(python).get("openrtm_aist"):
            return python
    return None


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=20.0,
                   help="seconds per window at the nominal rate (default 20)")
    p.add_argument("--full", action="store_true",
                   help="the long runs: %.0f-minute windows" % (FULL_DURATION_S / 60))
    p.add_argument("--rate", type=float, default=1000.0, help="nominal rate in Hz (default 1000)")
    p.add_argument("--runtime", choices=RUNTIMES + ("both",), default=None,
                   help="default: both when an OpenRTM interpreter is found, else embedded")
    p.add_argument("--openrtm-python", default=None,
                   help="interpreter with OpenRTM_aist (default: this one or /opt/openrtm-venv)")
    p.add_argument("--cases", default=",".join(DEFAULT_CASES),
                   help="comma list of %s (default all but instructions, which needs "
                   "valgrind)" % ",".join(CASES))
    p.add_argument("--throughput-rates", default=",".join(
        "%g" % r for r in cases.Settings.throughput_rates), help="Hz, comma list, ascending")
    p.add_argument("--step-duration", type=float, default=5.0,
                   help="seconds per throughput step (default 5)")
    p.add_argument("--subscription", choices=("flush", "new", "periodic"), default="flush",
                   help="subscription type of the four connections (default flush: every "
                        "cycle's sample is sent, synchronously in onExecute)")
    p.add_argument("--netns", action="store_true",
                   help="the peer and the component (with omniNames) on two network "
                        "namespaces joined by veth, as two hosts (rh_lab.netns; needs "
                        "root); TCP endpoints only")
    p.add_argument("--peer", choices=PEERS, default="python",
                   help="the peer on the four ports: python (bench/peer.py on rtmlite, the "
                        "default) or cxx (bench/cxx: a C++ OpenRTM-aist component; build it "
                        "first with bench/cxx/build.sh)")
    p.add_argument("--peer-tcp-only", action="store_true",
                   help="the peer publishes loopback TCP only, as a component whose rtc.conf "
                        "names no giop:unix: endpoint (OpenRTM's default): the component's "
                        "writes to it go over TCP")
    p.add_argument("--baseline", default=None, metavar="DIR",
                   help="A/B: run the project runtime a second time with the component "
                        "file, rtmlite and rtc.conf of the checkout DIR (e.g. a git worktree "
                        "of an earlier commit), reported as runtime 'baseline' beside "
                        "'embedded'")
    p.add_argument("--baseline-first", action="store_true",
                   help="with --baseline: run the baseline before this checkout")
    p.add_argument("--no-peer", action="store_true",
                   help="diagnostic: no peer, no port connected (the EC and the component alone)")
    p.add_argument("--ec-priority", type=int, default=0, metavar="N",
                   help="run the component's EC thread at SCHED_FIFO priority N "
                        "(exec_cxt.periodic.priority; needs root or an rtprio limit; "
                        "OpenRTM-aist-Python ignores the key)")
    p.add_argument("--chrt", type=int, default=0, metavar="N",
                   help="run the component and the peer processes, every thread, under "
                        "chrt -f N (both runtimes alike; needs root or an rtprio limit)")
    p.add_argument("--chrt-bare", action="store_true",
                   help="with --chrt: the bare loop under chrt -f N as well, so that it is "
                        "compared under the same scheduling")
    p.add_argument("--cpu-affinity", default="", metavar="CPUS",
                   help="run the component, the peer and every other process of the bench "
                        "on these CPUs (comma list): manager.cpu_affinity in the component's "
                        "rtc.conf, taskset for the others")
    p.add_argument("--background-load", type=int, default=0, metavar="N",
                   help="run N busy processes (bench/load.py, about half a core each) "
                        "for the whole invocation: numbers under a reproducible load")
    p.add_argument("--warmup", type=float, default=1.0,
                   help="seconds after activation before a window (default 1)")
    p.add_argument("--jointnum", type=int, default=6)
    p.add_argument("--out", default=os.path.join(REPO, "out", "bench", "results.json"))
    p.add_argument("--profile", type=float, default=0.0, metavar="SECONDS",
                   help="after the main window, py-spy the component for SECONDS (needs py-spy)")
    p.add_argument("--keep-raw", action="store_true",
                   help="keep the raw recordings (.npz) next to the JSON")
    args = p.parse_args(argv)
    chosen = [c.strip() for c in args.cases.split(",") if c.strip()]
    unknown = sorted(set(chosen) - set(CASES))
    if unknown:
        p.error("unknown case(s) %s; choose from %s" % (", ".join(unknown), ", ".join(CASES)))
    args.cases = chosen
    try:
        args.throughput_rates = tuple(float(r) for r in args.throughput_rates.split(","))
    except ValueError:
        p.error("--throughput-rates: a comma list of numbers")
    if args.full:
        args.duration = FULL_DURATION_S
    if args.duration <= 0 or args.rate <= 0 or args.step_duration <= 0:
        p.error("durations and rates must be > 0")
    if args.background_load < 0:
        p.error("--background-load: a number of processes >= 0")
    if not (0 <= args.ec_priority <= 99 and 0 <= args.chrt <= 99):
        p.error("--ec-priority, --chrt: 1..99 (0: normal scheduling)")
    try:
        cpus = affinity.parse_cpus(args.cpu_affinity)
    except ValueError as err:
        p.error("--cpu-affinity: %s" % err)
    if cpus and not cpus <= os.sched_getaffinity(0):
        p.error("--cpu-affinity: this machine lets the bench use CPUs %s"
                % affinity.listed(os.sched_getaffinity(0)))
    if args.peer == "cxx" and not args.no_peer:
        missing = cxxpeer.missing_reason()
        if missing:
            p.error("--peer cxx: " + missing)
    if args.baseline is not None:
        args.baseline = os.path.abspath(args.baseline)
        if not os.path.isfile(os.path.join(args.baseline, cases.COMPONENT_NAME)):
            p.error("--baseline %s: no %s there" % (args.baseline, cases.COMPONENT_NAME))
    return args


def select_runtimes(args):
    """[(runtime, python)] to run, or raise SystemExit with a reason."""
    openrtm = args.openrtm_python
    if openrtm is None and args.runtime != "embedded":
        openrtm = find_openrtm_python()
    wanted = args.runtime or ("both" if openrtm else "embedded")
    out = []
    if wanted in ("embedded", "both"):
        out.append(("embedded", sys.executable))
        if args.baseline:
            out.insert(0 if args.baseline_first else 1, ("baseline", sys.executable))
    if wanted in ("openrtm", "both"):
        if not openrtm:
            raise SystemExit("--runtime %s: no interpreter with OpenRTM_aist found "
                             "(give --openrtm-python)" % wanted)
        out.append(("openrtm", openrtm))
    return out


def _clean(value):
    """JSON without NaN/inf (null instead) or numpy scalars, so any JSON reader takes it."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def _run(errors, what, func, *args):
    """Run one case; a failure is recorded (with its reason) and does not stop the rest."""
    print("bench: %s ..." % what, file=sys.stderr, flush=True)
    t0 = time.monotonic()
    try:
        value = func(*args)
    except cases.CaseError as err:
        value = {"error": str(err)}
        errors.append(what)
        print("bench: %s FAILED: %s" % (what, err), file=sys.stderr, flush=True)
    value["wall_s"] = time.monotonic() - t0
    return value


def _merge(runtime_results, run, value):
    """A case's figures into the runtime's results; its bookkeeping under runs.<run>."""
    meta = {key: value.pop(key) for key in ("wall_s", "loadavg_after", "error", "records")
            if key in value}
    runtime_results["runs"][run] = meta
    runtime_results.update(value)


def main(argv=None):
    args = parse_args(argv)
    runtimes = select_runtimes(args)
    workdir = tempfile.mkdtemp(prefix="rh-bench-")
    settings = cases.Settings(duration=args.duration, rate=args.rate,
                              throughput_rates=args.throughput_rates,
                              step_duration=args.step_duration, jointnum=args.jointnum,
                              sample_interval=5.0 if args.duration >= 120 else 1.0,
                              profile_s=args.profile, warmup=args.warmup,
                              subscription=args.subscription, peer=not args.no_peer,
                              ec_priority=args.ec_priority, chrt=args.chrt,
                              chrt_bare=args.chrt_bare, workdir=workdir,
                              netns=args.netns, peer_kind=args.peer,
                              peer_tcp_only=args.peer_tcp_only,
                              baseline_dir=args.baseline or "", cpu_affinity=args.cpu_affinity)
    pythons = {r: py for r, py in runtimes if r != "baseline"}
    if "embedded" not in pythons:   # the peer and the bare loop still run on this one
        pythons["bench"] = sys.executable
    results = {
        "schema": 1,
        "command": " ".join(["python -m bench"] + [shlex.quote(a) for a in (
            sys.argv[1:] if argv is None else argv)]),
        "started": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "machine": dict(machine.describe(pythons), **(
            {"cxx_peer": cxxpeer.describe()} if args.peer == "cxx" else {})),
        "settings": {"rate_hz": args.rate, "duration_s": args.duration,
                     "throughput_rates_hz": list(args.throughput_rates),
                     "step_duration_s": args.step_duration, "jointnum": args.jointnum,
                     "warmup_s": args.warmup, "subscription": args.subscription,
                     "peer": not args.no_peer, "ec_priority": args.ec_priority,
                     "background_load": args.background_load, "chrt": args.chrt,
                     "chrt_bare": args.chrt_bare, "cpu_affinity": args.cpu_affinity,
                     "netns": args.netns, "peer_kind": args.peer,
                     "peer_tcp_only": args.peer_tcp_only,
                     "baseline": args.baseline,
                     "cases": args.cases,
                     "runtimes": [r for r, _ in runtimes]},
        "runtimes": {},
    }
    errors = []
    load = Processes(cwd=REPO)
    # omniORB's Unix-domain sockets of every process of the run (they inherit it), removed
    # with the working directory instead of piling up in /tmp/omni-$USER.
    socket_dir = os.environ.get(UNIX_DIR_KEY)
    os.environ[UNIX_DIR_KEY] = os.path.join(workdir, "omni")
    try:
        for seed in range(args.background_load):
            load.start([sys.executable, "-m", "bench.load", "--seed", str(seed)],
                       env=procs.env_for("embedded"), name="bench-load")
        if "bare" in args.cases:
            results["bare_loop"] = _run(errors, "bare loop", cases.bare, settings,
                                        "throughput" in args.cases)
        if "floor" in args.cases:
            results["orb_floor"] = _run(errors, "omniORBpy put floor", cases.floor, settings)
        if "instructions" in args.cases:
            results["instructions"] = _run(errors, "instructions per cycle (callgrind)",
                                           cases.instructions, settings)
        for runtime, python in runtimes:
            r = results["runtimes"].setdefault(runtime, {"runs": {}})
            if "main" in args.cases:
                _merge(r, "main", _run(errors, "%s: main window (latency, CPU, memory)" % runtime,
                                       cases.main, settings, runtime, python))
            if "cost" in args.cases or "throughput" in args.cases:
                steps = "throughput" in args.cases
                _merge(r, "cost", _run(errors, "%s: instrumented window (EC timing, onExecute "
                                       "cost)%s" % (runtime, " + throughput steps" * steps),
                                       cases.instrumented, settings, runtime, python, steps))
        if "bare" in args.cases:
            again = cases.Settings(**{**vars(settings), "duration": min(settings.duration, 60.0)})
            results["bare_loop_end"] = _run(errors, "bare loop (again, for the load's drift)",
                                            cases.bare, again)
        results["finished"] = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
        results["errors"] = errors
        results["comparison"] = report.comparisons(results)
        results["targets"] = report.targets(results)
    finally:
        load.stop_all()
        if socket_dir is None:
            del os.environ[UNIX_DIR_KEY]
        else:
            os.environ[UNIX_DIR_KEY] = socket_dir
        if args.keep_raw:
            raw = os.path.join(os.path.dirname(args.out), "raw")
            shutil.rmtree(raw, ignore_errors=True)
            shutil.copytree(workdir, raw)
        shutil.rmtree(workdir, ignore_errors=True)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w", encoding="utf-8") as f:
        json.dump(_clean(results), f, indent=1)
        f.write("\n")
    print("\n".join(report.header(results)))
    print(report.table(results))
    ab = report.ab_lines(results)
    if ab:
        print("\n".join(ab))
    print("results: %s" % args.out)
    if errors:
        print("failed: " + ", ".join(errors), file=sys.stderr)
    return 1 if errors else 0
