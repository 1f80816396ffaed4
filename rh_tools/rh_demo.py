"""rh-demo: the whole system on one machine, the way a user would run it.

Starts a naming service on loopback if none answers at ``--naming``, launches
RH_HandCtrlWrapper, the simulated RH unit (a 30 mm object between the fingers) and the
RMRC stand-in as three rtcd processes, wires, configures and activates them from the
RTSProfile (rtresurrect, rtstart), closes the gripper on the object and opens it again
with ``rh-gripper``, prints a timeline, writes ``run.csv`` and ``run.png`` (width and
gripper velocity against time) to ``--out`` and shuts everything down, also on Ctrl-C.
"""
from __future__ import annotations

import argparse
import csv
import importlib.util
import os
import signal
import subprocess
import sys
import time

from rh_client import codes, plot
from rh_client.errors import RTCError
from rh_client.exitcodes import ExitCodes
from rh_client.naming import Naming, add_network_options
from rh_client.orb import command_main, endpoint_for, get_orb, shutdown_orb
from rh_client.ports import Samples, Tap, find_port
from rh_lab import system as rhsystem
from rh_lab.processes import executable

EXIT = ExitCodes(
    ("ok", 0, "the close ended in a grasp of the object and the open completed"),
    ("failed", 1, "otherwise"),
    ("interrupted", 130, "interrupted (Ctrl-C or SIGTERM)"),
)
__doc__ += "\n" + EXIT.docstring()
TAP_RATE = 100.0          # Hz: ThPos and JointGripVel are sampled at this rate for the record
STATUS_RATE = 50.0        # Hz: the wrapper's status_rate during the demo
PROGRESS_EVERY = 0.5      # s: timeline lines while the gripper moves
GRASP_TOLERANCE = 0.001   # m


class Recorder:
    """The three streams of the run, each a Samples record: (arrival time, value)."""

    def __init__(self, t0, jointnum=6):
        def last(s):
            return s.data[jointnum] if len(s.data) > jointnum else None

        self.t0 = t0
        self.streams = {"width": Samples(last), "velocity": Samples(last),
                        "status": Samples(lambda s: tuple(s.data))}

    def snapshot(self):
        """{stream: [(t relative to t0, value)]}."""
        return {name: [(t - self.t0, v) for t, v in samples.rows()]
                for name, samples in self.streams.items()}


def tap_system(orb, system, recorder):
    """Taps on RHUnitSim0.ThPos (width), RH_HandCtrlWrapper0.JointGripVel (gripper
    velocity) and RH_HandCtrlWrapper0.GripperStatus; returns them (close them after)."""
    naming = Naming(orb, system.naming)
    _, wrapper = naming.find_component(rhsystem.WRAPPER)
    _, unit = naming.find_component(rhsystem.UNIT)
    periodic = {"dataport.publisher.push_rate": str(TAP_RATE)}
    streams = recorder.streams
    return [
        Tap(orb, find_port(unit, "ThPos"), streams["width"],
                   name="rh_demo_width", subscription="periodic", extra=periodic),
        Tap(orb, find_port(wrapper, "JointGripVel"), streams["velocity"],
                   name="rh_demo_velocity", subscription="periodic", extra=periodic),
        Tap(orb, find_port(wrapper, "GripperStatus"), streams["status"],
                   name="rh_demo_status", subscription="new"),
    ]


def rh_gripper(naming, *args):
    """Run the rh-gripper command; (exit status, output)."""
    exe = executable("rh-gripper")
    argv = [exe] if os.path.exists(exe) else [sys.executable, "-m", "rh_tools.rh_gripper"]
    argv += ["--naming", naming] + list(args)
    print("$ rh-gripper --naming %s %s" % (naming, " ".join(args)), flush=True)
    result = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    output = (result.stdout + result.stderr).rstrip()
    for line in output.splitlines():
        print("  " + line)
    print("  (exit status %d)" % result.returncode, flush=True)
    return result.returncode, output


def timeline(status_rows):
    """Lines for a reader: every change of mode/condition/reason, progress while moving."""
    lines = ["   t [s]  mode      condition     width [mm]  reason"]
    last_key, last_t = None, -1e9
    for t, values in status_rows:
        if len(values) < 5:
            continue
        mode, cond, width, held, reason = values[:5]
        key = (mode, cond, reason)
        moving = mode in (codes.Mode.OPENING, codes.Mode.CLOSING)
        if key == last_key and not (moving and t - last_t >= PROGRESS_EVERY):
            continue
        text = "%8.3f  %-9s %-13s %9s  %s" % (
            t, codes.mode_name(mode), codes.condition_name(cond),
            "unknown" if width < 0 else "%.1f" % (width * 1000.0),
            codes.reason_name(reason) if key != last_key and mode == codes.Mode.STANDBY else "")
        if held and key != last_key:
            text += " (holding an object of %.1f mm)" % (held * 1000.0)
        lines.append(text.rstrip())
        last_key, last_t = key, t
    return lines


def write_csv(path, streams, step=0.01):
    """One row every ``step`` s: width and velocity (ThPos / JointGripVel) and the status."""
    ends = [rows[-1][0] for rows in streams.values() if rows]
    if not ends:
        return 0
    index = {name: 0 for name in streams}
    current = {name: None for name in streams}
    count = 0
    with open(path, "w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow(["t_s", "width_m", "gripper_velocity_m_s", "mode", "condition",
                      "held_width_m", "reason"])
        t, end = 0.0, max(ends)
        while t <= end + 1e-9:
            for name, rows in streams.items():
                while index[name] < len(rows) and rows[index[name]][0] <= t:
                    current[name] = rows[index[name]][1]
                    index[name] += 1
            t += step
            if all(value is None for value in current.values()):
                continue
            status = current["status"] or (None,) * 5
            out.writerow(["%.3f" % (t - step), _num(current["width"]), _num(current["velocity"]),
                          _code(status[0]), _code(status[1]), _num(status[3]), _code(status[4])])
            count += 1
    return count


def _num(value):
    return "" if value is None else "%.6g" % value


def _code(value):
    return "" if value is None else "%d" % value


def summary(streams, object_width):
    """(lines, ok): close and open durations and the grasp, from the status stream."""
    rows = [(t, v) for t, v in streams["status"] if len(v) >= 5]
    motions, start = [], None
    for t, (mode, cond, width, held_width, reason) in ((t, v[:5]) for t, v in rows):
        if mode in (codes.Mode.OPENING, codes.Mode.CLOSING) and start is None:
            start = (t, mode)
        elif mode == codes.Mode.STANDBY and start is not None:
            motions.append((start[1], t - start[0], cond, width, held_width, reason))
            start = None
    lines, ok = [], len(motions) == 2
    for mode, duration, cond, width, held_width, reason in motions:
        lines.append("%s: %.2f s, ended %s (%s) at %.1f mm%s" % (
            "close" if mode == codes.Mode.CLOSING else "open", duration,
            codes.condition_name(cond), codes.reason_name(reason), width * 1000.0,
            ", holding %.1f mm" % (held_width * 1000.0) if held_width else ""))
    if ok:
        close, opened = motions
        ok = (close[0] == codes.Mode.CLOSING and close[5] == codes.Reason.OBJECT_GRASPED
              and abs(close[4] - object_width) <= GRASP_TOLERANCE
              and opened[0] == codes.Mode.OPENING and opened[2] == codes.Condition.OPEN)
    return lines, ok


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def run(args):
    os.makedirs(args.out, exist_ok=True)
    t_start = time.monotonic()

    def say(text):
        print("[%5.1f s] %s" % (time.monotonic() - t_start, text), flush=True)

    extra = {rhsystem.WRAPPER: {"Manipulator.RH_HandCtrlWrapper.conf.default.status_rate":
                                "%g" % STATUS_RATE}}
    group = rhsystem.members(object_width=args.object_width)
    endpoint = args.endpoint or endpoint_for(args.naming)
    system = rhsystem.System(workdir=args.out, naming=args.naming, extra_conf=extra,
                             group=group, say=say, endpoint=endpoint)
    taps = []
    orb = get_orb(endpoint=endpoint)
    try:
        system.start()
        recorder = Recorder(time.monotonic())
        taps = tap_system(orb, system, recorder)
        say("recording ThPos, JointGripVel and GripperStatus")
        close_status, _ = rh_gripper(system.naming, "--endpoint", endpoint, "close", "--wait")
        open_status, _ = rh_gripper(system.naming, "--endpoint", endpoint, "open", "--wait")
        time.sleep(0.2)   # the last samples of the run (not a synchronisation)
    finally:
        for tap in taps:
            try:
                tap.close()
            except RTCError:
                pass
        say("shutting down")
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            system.stop()
        finally:
            signal.signal(signal.SIGINT, previous)
    streams = recorder.snapshot()
    print()
    print("Timeline (GripperStatus):")
    for line in timeline(streams["status"]):
        print(line)
    lines, ok = summary(streams, args.object_width)
    print()
    for line in lines:
        print(line)
    csv_path = os.path.join(args.out, "run.csv")
    png_path = os.path.join(args.out, "run.png")
    rows = write_csv(csv_path, streams)
    plot.demo_png(png_path, streams)
    print("wrote %s (%d rows) and %s; component logs in %s" % (csv_path, rows, png_path,
                                                                 args.out))
    ok = ok and close_status == 0 and open_status == 0
    print("demo %s in %.1f s" % ("succeeded" if ok else "FAILED", time.monotonic() - t_start))
    return EXIT["ok"] if ok else EXIT["failed"]


def main(argv=None):
    """The command; returns the exit status."""
    return command_main(_main, argv)


def build_parser():
    parser = argparse.ArgumentParser(prog="rh-demo", description=__doc__.split("\n\n")[0],
                                     epilog=EXIT.sentence())
    parser.add_argument("--out", default=os.path.join("out", "demo"),
                        help="directory for run.csv, run.png and the logs (default %(default)s)")
    add_network_options(parser, "naming service to use; one is started on a free loopback "
                        "port if none answers there", short=False,
                        endpoint_help="address the components and the recorder listen on and "
                        "publish (default: 127.0.0.1 for a local naming service, else the "
                        "local address of the route to it)")
    parser.add_argument("--object-width", type=float, default=0.03, metavar="M",
                        help="width of the simulated object [m] (default %(default)s)")
    return parser


def _main(argv):
    parser = build_parser()
    args = parser.parse_args(argv)
    if importlib.util.find_spec("matplotlib") is None:   # before the run, not after it
        parser.error("run.png needs matplotlib: pip install 'rh-handctrlwrapper[demo]' "
                     "(make demo installs it)")
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        return run(args)
    except KeyboardInterrupt:
        print("rh-demo: interrupted; everything it started has been stopped", file=sys.stderr)
        return EXIT["interrupted"]
    finally:
        signal.signal(signal.SIGTERM, previous)
        shutdown_orb()


if __name__ == "__main__":
    sys.exit(main())
