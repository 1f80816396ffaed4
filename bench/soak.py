"""Soak: the demo system for a long run at 1 kHz with a motion every few seconds, watched
for growth of memory, threads and file descriptors in every process, and for motions that
do not complete. Not part of CI (30 minutes by default).

    python -m bench.soak                      # 30 minutes, report in out/soak/
    python -m bench.soak --duration 300 --pause 0.5 --out out/soak-5min

The system is rh_lab.system's (RH_HandCtrlWrapper, the simulated unit with a 30 mm
object, the RMRC stand-in; each in an rtcd process of its own, wired by rtresurrect,
omniNames on a free loopback port). The soak closes (a grasp of the object) and opens
(to the full width) in turn, each command sent when the last motion has ended and
``--pause`` s have passed, through com_tool_ctrl; GripperStatus tells when and why each
motion ended. Every ``--sample`` s it reads VmRSS, the thread count and the open file
descriptors of each process from /proc, and the wrapper's EC counters.

Verdict (exit status 1 if any fails): after a warm-up (the first 10 %, at most 60 s),
the median of the last tenth of the samples against the first tenth: threads and file
descriptors at most one higher (omniORB's thread and socket per connection come and
go), resident memory no more than max(2 MiB, 3 %) higher; every motion
ended as asked (close: OBJECT_GRASPED or COMPLETED, open: COMPLETED) within its timeout,
and every command answered 0. Writes ``soak.json`` (settings, verdict, motions,
samples) and ``samples.csv`` into ``--out``.
"""
import argparse
import csv
import json
import os
import statistics
import sys
import time

from rh_client import codes
from rh_client.gripper import Gripper
from rh_client.orb import exit_process, get_orb, shutdown_orb
from rh_client.ports import Samples, Tap, nv_dict
from rh_lab import system as rhsystem
from rh_lab.processes import free_port

RSS_SLACK_KB, RSS_SLACK_FRACTION = 2048, 0.03
CLOSE_OK = {int(codes.Reason.OBJECT_GRASPED), int(codes.Reason.COMPLETED)}
OPEN_OK = {int(codes.Reason.COMPLETED)}


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python -m bench.soak", description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=1800.0, help="seconds (default 1800)")
    p.add_argument("--rate", type=float, default=1000.0, help="EC rate in Hz (default 1000)")
    p.add_argument("--pause", type=float, default=1.0,
                   help="seconds between the end of a motion and the next command (default 1)")
    p.add_argument("--grip-vel", type=float, default=0.01,
                   help="the wrapper's grip_vel in m/s (default the spec's 0.01: 4 s motions)")
    p.add_argument("--sample", type=float, default=10.0,
                   help="seconds between resource samples (default 10)")
    p.add_argument("--out", default=os.path.join("out", "soak"), help="report directory")
    args = p.parse_args(argv)
    for name in ("duration", "rate", "grip_vel", "sample"):
        if not getattr(args, name) > 0:
            p.error("--%s must be > 0" % name.replace("_", "-"))
    if args.pause < 0:
        p.error("--pause must be >= 0")
    return args


def proc_sample(pid):
    """(rss_kb, threads, fds) of a live process, from /proc."""
    with open("/proc/%d/status" % pid, encoding="ascii") as f:
        fields = dict(line.split(":", 1) for line in f if ":" in line)
    return (int(fields["VmRSS"].split()[0]), int(fields["Threads"]),
            len(os.listdir("/proc/%d/fd" % pid)))


def ec_stats(rtc):
    props = nv_dict(rtc.get_owned_contexts()[0].get_profile().properties)
    return {k[len("stats."):]: float(v) for k, v in props.items() if k.startswith("stats.")}


class Motions:
    """Commands in turn and the end of each motion, from GripperStatus samples."""

    def __init__(self, gripper, status, timeout):
        self.gripper, self.status, self.timeout = gripper, status, timeout
        self.records = []

    def run_one(self, operation, accepted):
        seen = len(self.status.rows())
        started = time.monotonic()
        result = int(self.gripper.call(operation))
        record = {"op": operation, "t": started, "result": result, "reason": None,
                  "seconds": None, "ok": False}
        self.records.append(record)
        if result != 0:
            return record

        def ended(values):   # a STANDBY sample after a moving one, both after the command
            moving = False
            for mode, _cond, _width, _held, reason in (v[:5] for v in values[seen:]):
                if mode != codes.Mode.STANDBY:
                    moving = True
                elif moving:
                    return int(reason)
            return None
        try:
            reason = self.status.wait(ended, self.timeout, "the end of %s" % operation)
        except TimeoutError:
            return record
        record.update(reason=reason, seconds=time.monotonic() - started,
                      ok=reason in accepted)
        return record


def verdict(samples, motions, duration):
    """{check: (passed, detail)} over the samples after the warm-up."""
    warm = min(60.0, 0.1 * duration)
    rows = [s for s in samples if s["elapsed"] >= warm]
    checks = {}
    if len(rows) < 4:
        checks["enough samples"] = (False, "%d samples after the warm-up" % len(rows))
        return checks
    for proc in sorted({s["process"] for s in rows}):
        mine = [s for s in rows if s["process"] == proc]
        first, last = mine[:max(1, len(mine) // 10)], mine[-max(1, len(mine) // 10):]
        # omniORB starts and ends a thread (and a socket) per connection: one either way
        # is breathing, a leak grows beyond it
        for metric, slack in (("threads", 1), ("fds", 1), ("rss_kb", None)):
            a = statistics.median(s[metric] for s in first)
            b = statistics.median(s[metric] for s in last)
            allowed = slack if slack is not None else max(RSS_SLACK_KB, RSS_SLACK_FRACTION * a)
            checks["%s %s" % (proc, metric)] = (b - a <= allowed, "%g -> %g (allowed +%g)"
                                                % (a, b, allowed))
    failed = [m for m in motions if not m["ok"]]
    checks["motions completed"] = (bool(motions) and not failed, "%d of %d%s" % (
        len(motions) - len(failed), len(motions),
        "; failed: %s" % failed[:5] if failed else ""))
    return checks


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    os.makedirs(args.out, exist_ok=True)
    say = lambda text: print(text, flush=True)   # noqa: E731
    group = rhsystem.members(overrides={rhsystem.WRAPPER: {"grip_vel": args.grip_vel}})
    started_at = time.strftime("%Y-%m-%dT%H:%M:%S")
    samples, records, checks = [], [], {}
    system = rhsystem.System(workdir=os.path.join(args.out, "system"), naming="127.0.0.1:%d" % free_port(),
                             rate=args.rate, group=group, say=say)
    gripper = tap = None
    try:
        system.start()
        orb = get_orb()
        gripper = Gripper(orb, system.naming, rhsystem.WRAPPER)
        status = Samples(lambda sample: list(sample.data))
        tap = Tap(orb, gripper.status_port(), status, name="soak_status")
        stroke = 0.07 / args.grip_vel
        motions = Motions(gripper, status, timeout=stroke * 1.5 + 5.0)
        pids = {name: child.pid for name, child in system.children.items()}
        if system.naming_process is not None:
            pids["omniNames"] = system.naming_process.pid
        begin = time.monotonic()
        next_sample = begin
        closing = True
        while True:
            now = time.monotonic()
            if now >= next_sample:
                stats = ec_stats(gripper.rtc)
                for name, pid in pids.items():
                    rss, threads, fds = proc_sample(pid)
                    samples.append({"elapsed": round(now - begin, 3), "process": name,
                                    "rss_kb": rss, "threads": threads, "fds": fds,
                                    "ec_ticks": stats["ticks"] if name == rhsystem.WRAPPER
                                    else "", "ec_skipped": stats["skipped"]
                                    if name == rhsystem.WRAPPER else ""})
                say("%6.0f s  %s  motions %d (%d failed)" % (
                    now - begin, "  ".join("%s %d kB %d thr %d fd" % (
                        s["process"], s["rss_kb"], s["threads"], s["fds"])
                        for s in samples[-len(pids):]),
                    len(motions.records), sum(not m["ok"] for m in motions.records)))
                next_sample += args.sample
            if now - begin >= args.duration:
                break
            motions.run_one("gripper_close" if closing else "gripper_open",
                            CLOSE_OK if closing else OPEN_OK)
            closing = not closing
            time.sleep(args.pause)   # the pace of the soak, not a synchronisation
        records = motions.records
        checks = verdict(samples, records, args.duration)
    finally:
        for closable in (tap, gripper):
            if closable is not None:
                closable.close()
        system.stop()
        shutdown_orb()
    seconds = [m["seconds"] for m in records if m["seconds"] is not None]
    report = {"started": started_at, "settings": vars(args), "verdict": {
        name: {"passed": ok, "detail": detail} for name, (ok, detail) in checks.items()},
        "motion_seconds": {"min": min(seconds), "mean": statistics.mean(seconds),
                           "max": max(seconds)} if seconds else None,
        "motions": records, "samples": samples}
    with open(os.path.join(args.out, "soak.json"), "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)
    if samples:
        with open(os.path.join(args.out, "samples.csv"), "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=list(samples[0]))
            writer.writeheader()
            writer.writerows(samples)
    for name, (ok, detail) in checks.items():
        say("%-4s %-32s %s" % ("ok" if ok else "FAIL", name, detail))
    if report["motion_seconds"]:
        say("motions: %d, %.2f..%.2f s (mean %.2f)" % (
            len(records), report["motion_seconds"]["min"], report["motion_seconds"]["max"],
            report["motion_seconds"]["mean"]))
    passed = bool(checks) and all(ok for ok, _ in checks.values())
    say("soak %s; report in %s" % ("PASSED" if passed else "FAILED", args.out))
    return 0 if passed else 1


if __name__ == "__main__":
    exit_process(main())
