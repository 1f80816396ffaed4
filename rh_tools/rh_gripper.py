"""rh-gripper: open, close, stop and query the RH gripper through RH_HandCtrlWrapper.

    rh-gripper [--naming HOST:PORT] [--component NAME] COMMAND [options]

    open | close | stop  [--wait] [--timeout S]   the service operation; with --wait,
                                                  until the motion has ended
    close --expect WIDTH [--epsilon E]            close, wait, and check the held width
    move WIDTH [--wait] [--timeout S]             move to a width (30mm, 3cm, 0.03 = metres),
                                                  through JARA MCI's moveGripper
    cond | mode                                   print the condition / mode
    watch [--count N] [--duration S]              print each change of GripperStatus

``--endpoint ADDR`` is the address this command's ORB listens on and publishes (watch and
--wait receive GripperStatus there); by default 127.0.0.1 when the naming service is on
this host, else this host's address on the route to the naming service.

The component is found in the naming service by its instance name, bound either as
``NAME.rtc`` or under OpenRTM's default ``HOST.host_cxt/NAME.rtc`` (a full naming path,
or an rtshell path ``/host:port/...``, works too). The ``com_tool_ctrl`` reference is
obtained the standard OpenRTM way, by connecting to the service port
``ComRHHandWrap`` and taking the IOR it publishes; the connector is released on exit.
So this also works against the original C++ component. ``move`` needs the component's
``ManipulatorCommonInterface_Middle`` port (not in the spec): moveGripper takes a whole
percentage of max_width, so the width is rounded to 1 % of max_width (0.7 mm at 70 mm).
"""
from __future__ import annotations

import argparse
import math
import re
import sys
import time

from omniORB import CORBA

from rh_client import codes, interrupts, portio
from rh_client.errors import (
    CommunicationError,
    NotActiveError,
    RTCError,
)
from rh_client.exitcodes import ExitCodes
from rh_client.gripper import Gripper, call_failure
from rh_client.naming import add_network_options, split_rtshell_path
from rh_client.orb import command_main, endpoint_for, get_orb, shutdown_orb
from rh_client.ports import nv_dict
from rh_hardware import PER_METRE, SERVICE_INSTANCE, SERVICE_PORT, STATUS_PORT
from rh_idl import JARA_ARM

EXIT = ExitCodes(
    ("ok", 0, "done"),
    ("refused", 1, "the component answered with an error code"),
    ("usage", 2, "usage"),
    ("interrupted", 3, "the motion ended without reaching its target (stopped, obstruction, "
     "timeout, ...)"),
    ("wait_timeout", 4, "--wait gave up (--timeout)"),
    ("not_active", 5, "the component is not active"),
    ("not_found", 6, "naming service, component or port not found"),
    ("communication", 7, "communication failure"),
    ("no_samples", 8, "watch received no GripperStatus for five status periods (at least "
     "2 s): the component cannot reach this host's endpoint, or stopped writing"),
    ("mismatch", 9, "close --expect: closed, but the held width is not within WIDTH +/- E "
     "(no object, or one of another size)"),
)
__doc__ += "\n" + EXIT.docstring()
DEFAULT_EPSILON = "5mm"
DEFAULT_COMPONENT = "RH_HandCtrlWrapper0"
POLL_INTERVAL = 0.01
MIN_SILENCE = 2.0   # s: watch gives up after no GripperStatus for this long at least
TARGET = {"open": codes.Condition.OPEN, "close": codes.Condition.CLOSED}


def length(text):
    """A length with its unit (``30mm``, ``3cm``, ``0.03m``; none: metres) -> metres."""
    match = re.fullmatch(r"\s*([-+0-9.eE]+)\s*(mm|cm|m)?\s*", text)
    try:
        value = float(match.group(1)) / PER_METRE[match.group(2) or "m"]
    except (AttributeError, ValueError):
        raise argparse.ArgumentTypeError(
            "%r is not a length (e.g. 30mm, 3cm, 0.03)" % text) from None
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError("%r: a length must be finite and >= 0" % text)
    return value


class CommandFailed(Exception):
    """Ends a command with an exit status and a message."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


def _failed(err):
    """A client error -> CommandFailed with the exit status it means."""
    if isinstance(err, NotActiveError):
        return CommandFailed(EXIT["not_active"], str(err))
    if isinstance(err, CommunicationError):
        return CommandFailed(EXIT["communication"], str(err))
    return CommandFailed(EXIT["not_found"], str(err))


def format_status(sample, unit):
    """One GripperStatus sample as a line: time, mode, condition, width, held, reason."""
    values = list(sample.data) + [0.0] * (5 - len(sample.data))
    mode, cond, width, held, reason = values[:5]
    stamp = time.strftime("%H:%M:%S", time.localtime(sample.tm.sec))
    ended = int(mode) in (codes.Mode.STANDBY, codes.ERROR)   # while moving: the last motion's
    return "%s.%03d  %-8s %-11s width %s  held %s  reason %s" % (
        stamp, sample.tm.nsec // 1000000, codes.mode_name(mode), codes.condition_name(cond),
        "unknown" if width < 0 else "%.4g %s" % (width, unit),
        "%.4g %s" % (held, unit) if held else "-", codes.reason_name(reason) if ended else "-")


def _command(gripper, args, out):
    if args.command == "move":
        if not _move(gripper, args, out):
            return EXIT["refused"]
    else:
        operation = "gripper_" + args.command
        result = gripper.call(operation)
        print("%s -> %d %s" % (operation, result, codes.result_name(result)), file=out)
        if result != codes.Result.OK:
            return EXIT["refused"]
    if not (args.wait or getattr(args, "expect", None) is not None):
        return EXIT["ok"]
    port = gripper.status_port()
    feed = gripper.status_reader(port) if port is not None else None
    try:
        return _wait(gripper, args, feed, out)
    finally:
        if feed is not None:
            feed.close()


def _move(gripper, args, out):
    """moveGripper to args.width (the nearest whole percent of max_width); True if OK."""
    unit = gripper.length_unit()
    try:
        conf = gripper.rtc.get_configuration().get_active_configuration_set()
        max_width = float(nv_dict(conf.configuration_data)["max_width"])
        max_width /= PER_METRE.get(unit, 1.0)
    except (CORBA.Exception, KeyError, ValueError) as err:
        raise CommandFailed(EXIT["communication"], "cannot read max_width: %s" % err) from None
    ratio = int(round(args.width / max_width * 100.0))
    try:
        answer = gripper.mci().moveGripper(ratio)
    except CORBA.Exception as err:
        raise _failed(call_failure(err, "moveGripper")) from None
    print("moveGripper(%d) -> %d (%s), %d %% of max_width %.4g mm = %.4g mm" % (
        ratio, answer.id, answer.comment, ratio, max_width * 1000.0, max_width * ratio * 10.0),
        file=out)
    return answer.id == JARA_ARM.OK


def _verdict(args, cond, final, unit):
    """The exit status of a motion waited for, from its end condition and final status."""
    if args.command == "move":
        done = final is None or int(final[4]) == codes.Reason.COMPLETED
        return EXIT["ok"] if done else EXIT["interrupted"]
    target = TARGET.get(args.command)
    if target is not None and cond != target:
        return EXIT["interrupted"]
    if getattr(args, "expect", None) is None:
        return EXIT["ok"]
    if final is None:
        return EXIT["mismatch"]
    width, held = final[2:4]
    held_m = (held or width) / PER_METRE.get(unit, 1.0)
    return EXIT["ok"] if abs(held_m - args.expect) <= args.epsilon else EXIT["mismatch"]


def _wait(gripper, args, feed, out):
    """Poll get_mode until STANDBY; the end condition decides the exit status."""
    start = time.monotonic()
    deadline = start + args.timeout
    while True:
        mode = gripper.call("get_mode")
        if mode == codes.Mode.STANDBY:
            break
        if mode == codes.ERROR:
            print("get_mode -> -1: the component reports an abnormal state", file=out)
            return EXIT["refused"]
        if time.monotonic() > deadline:
            print("still %s after %.1f s (--timeout)" % (codes.mode_name(mode), args.timeout),
                  file=out)
            return EXIT["wait_timeout"]
        time.sleep(POLL_INTERVAL)
    elapsed = time.monotonic() - start
    cond = gripper.call("get_cond")
    unit = gripper.length_unit()
    final = _final_status(feed) if feed is not None else None
    detail = ""
    if final is not None:
        width, held, reason = final[2:5]
        detail = " (%s, width %.4g %s" % (codes.reason_name(reason), width, unit)
        if held:
            detail += ", holding an object of %.4g %s" % (held, unit)
        detail += ")"
    print("%s after %.2f s%s" % (codes.condition_name(cond), elapsed, detail), file=out)
    status = _verdict(args, cond, final, unit)
    if status == EXIT["mismatch"]:
        print("expected %.4g m +/- %.4g m: %s" % (
            args.expect, args.epsilon, "no GripperStatus sample to check" if final is None
            else "the fingers ended outside it"), file=out)
    return status


def _final_status(feed, patience=0.5):
    """The values of the first STANDBY status sample, or None if none came in time."""
    for sample in feed.samples(duration=patience):
        data = sample.value.data
        if len(data) >= 5 and int(data[0]) == codes.Mode.STANDBY:
            return list(data)
    return None


def _query(gripper, args, out):
    operation = "get_" + args.command
    value = gripper.call(operation)
    name = (codes.condition_name if args.command == "cond" else codes.mode_name)(value)
    print("%d %s" % (value, name), file=out)
    return EXIT["refused"] if value == codes.ERROR else EXIT["ok"]


def silence_limit(status_rate):
    """How long watch waits for a GripperStatus sample before it gives up: five periods
    of the component's status_rate, at least 2 s."""
    try:
        rate = float(status_rate)
    except ValueError:
        rate = 0.0
    return max(MIN_SILENCE, 5.0 / rate) if rate > 0 else MIN_SILENCE


def _watch(gripper, args, out):
    port = gripper.status_port()
    if port is None:
        raise CommandFailed(EXIT["not_found"], "the component has no %s port" % STATUS_PORT)
    unit = gripper.length_unit()
    patience = silence_limit(gripper.parameter("status_rate", ""))
    feed = gripper.status_reader(port)
    print("watching %s:%s (Ctrl-C to stop)" % (gripper.path, STATUS_PORT), file=out, flush=True)
    last, printed = None, 0
    try:
        for sample in feed.samples(duration=args.duration or None, silence=patience):
            values = tuple(sample.value.data)
            if values == last:
                continue
            last = values
            print(format_status(sample.value, unit), file=out, flush=True)
            printed += 1
            if args.count is not None and printed >= args.count:
                break
    except portio.SilentPortError:
        raise CommandFailed(EXIT["no_samples"], "no %s sample for %.1f s: the component "
                            "cannot reach this process at %s (see --endpoint), or it stopped "
                            "writing" % (STATUS_PORT, patience, args.endpoint)) from None
    except KeyboardInterrupt:
        pass
    finally:
        feed.close()
    return EXIT["ok"]


def build_parser():
    parser = argparse.ArgumentParser(
        prog="rh-gripper", description="Open, close, stop and query the RH gripper "
        "through RH_HandCtrlWrapper's com_tool_ctrl service.",
        epilog=EXIT.sentence())
    add_network_options(parser, "naming service")
    parser.add_argument("--component", "-c", default=DEFAULT_COMPONENT, metavar="NAME",
                        help="instance name or naming path (default %(default)s)")
    parser.add_argument("--port", default=SERVICE_PORT, help="service port (default %(default)s)")
    parser.add_argument("--instance", default=SERVICE_INSTANCE,
                        help="provider instance name (default %(default)s)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    commands = {}
    for name, text in (("open", "open the gripper"), ("close", "close the gripper"),
                       ("stop", "stop the gripper's motion"),
                       ("move", "move to a width (JARA MCI moveGripper)")):
        cmd = commands[name] = sub.add_parser(name, help=text)
        if name == "move":
            cmd.add_argument("width", type=length, help="30mm, 3cm, 0.03m or 0.03 (metres)")
        cmd.add_argument("--wait", action="store_true", help="wait until the motion has ended")
        cmd.add_argument("--timeout", type=float, default=30.0,
                         help="seconds --wait waits at most (default %(default)s)")
    commands["close"].add_argument(
        "--expect", type=length, metavar="WIDTH", help="wait, then exit 0 only if the held "
        "width is within WIDTH +/- epsilon (else 9)")
    commands["close"].add_argument("--epsilon", type=length, default=length(DEFAULT_EPSILON),
                                   metavar="E", help="for --expect (default %s)" % DEFAULT_EPSILON)
    sub.add_parser("cond", help="print the condition (0 closed, 1 open, 2 moving, "
                   "3 interrupted, -1 abnormal)")
    sub.add_parser("mode", help="print the mode (0 standby, 1 opening, 2 closing, -1 abnormal)")
    watch = sub.add_parser("watch", help="print each change of GripperStatus")
    watch.add_argument("--count", type=int, help="stop after this many lines")
    watch.add_argument("--duration", type=float, help="stop after this many seconds")
    return parser


def main(argv=None, orb=None, out=None):
    """The command; returns the exit status. ``orb`` and ``out`` may be injected."""
    return command_main(run, argv, orb, out)


def run(argv=None, orb=None, out=None):
    out = out or sys.stdout
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return EXIT["usage"] if exit_.code else EXIT["ok"]
    previous = interrupts.sigterm_as_interrupt()
    gripper = None
    own_orb = orb is None
    try:
        if args.endpoint is None:
            args.endpoint = endpoint_for(split_rtshell_path(args.component, args.naming)[0])
        orb = orb or get_orb(endpoint=args.endpoint)
        gripper = Gripper(orb, args.naming, args.component, args.port, args.instance)
        if args.command in ("open", "close", "stop", "move"):
            return _command(gripper, args, out)
        if args.command in ("cond", "mode"):
            return _query(gripper, args, out)
        return _watch(gripper, args, out)
    except (CommandFailed, RTCError) as err:
        failure = err if isinstance(err, CommandFailed) else _failed(err)
        print("rh-gripper: %s" % failure, file=sys.stderr)
        return failure.status
    except KeyboardInterrupt:
        print("rh-gripper: interrupted", file=sys.stderr)
        return EXIT["interrupted"] if args.command in ("open", "close", "move") else EXIT["ok"]
    finally:
        if gripper is not None:
            gripper.close()
        if own_orb:
            shutdown_orb()
        interrupts.restore(previous)


if __name__ == "__main__":
    sys.exit(main())
