"""rh-port: print, inject, log and plot the data ports of running OpenRTM components.

    rh-port [--naming HOST:PORT] [--endpoint ADDR] COMMAND ...
    print  PORT [PORT ...] [--count N] [--duration S] [--rate] [--format text|csv|json]
    inject PORT VALUE ... [--rate HZ [--count N | --duration S]] | --from-csv FILE
    log    PORT [PORT ...] --out FILE.csv [--count N] [--duration S]
    plot   FILE.csv [--out FILE.png]

PORT is ``COMPONENT:PORT``: an instance name as rh-gripper takes it (``NAME.rtc`` or
``HOST.host_cxt/NAME.rtc``), a naming path or an rtshell path
(``/127.0.0.1:2809/host.host_cxt/NAME.rtc:Th``). The data type is the port's own
``dataport.data_type`` (any type whose stubs are loaded: the RTC basic, extended and
interface types); values are the sample's members but ``tm``, flattened (see
rh_client.datatypes), the CSV is rh_client.portlog's. Each connector this process makes
is released when it ends, also on Ctrl-C and SIGTERM.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

from omniORB import CORBA
from rtctree.rtc import OpenRTM

from rh_client import datatypes, interrupts, plot, portio, portlog
from rh_client.errors import NotFoundError, RTCError, describe
from rh_client.exitcodes import ExitCodes
from rh_client.naming import add_network_options, split_rtshell_path
from rh_client.orb import command_main, endpoint_for, get_orb, shutdown_orb

EXIT = ExitCodes(
    ("ok", 0, "done"),
    ("refused", 1, "the InPort refused a sample"),
    ("usage", 2, "usage (also values that do not fit the port's type: nothing is sent)"),
    ("silent", 3, "a port sent nothing for --silence s"),
    ("unknown_type", 4, "the port's data type is unknown"),
    ("not_found", 6, "naming service, component or port not found"),
    ("communication", 7, "communication failure"),
)
__doc__ += "\n" + EXIT.docstring()
DEFAULT_SILENCE = 5.0     # s without a sample before print/log give up
SUMMARY_PERIOD = 1.0      # s between --rate lines
DEFAULT_LINGER = 1.0      # s the inject connector outlives the last sample
FLUSH_PERIOD = 0.5        # s: how far a log file may lag behind


class CommandFailed(Exception):
    """Ends the command with an exit status and a message."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


# ---- print and log ------------------------------------------------------------------

def _text_line(sample, data_type, several):
    clock = time.strftime("%H:%M:%S", time.localtime(sample.value.tm.sec))
    values = " ".join("%.6g" % v if isinstance(v, float) else str(v)
                      for v in data_type.flatten(sample.value))
    return "%s%s.%06d  %s" % (sample.label + "  " if several else "", clock,
                              sample.value.tm.nsec // 1000, values)


def _json_line(sample, data_type, t0):
    record = {"arrival_s": round(sample.arrival - t0, 6), "port": sample.label,
              "tm": datatypes.stamp_text(sample.value.tm)}
    record.update(data_type.plain(sample.value))
    return json.dumps(record, default=str)


class RateSummary:
    """--rate: per port, once a period, the arrival rate and the gaps between samples."""

    def __init__(self, labels, out, period=SUMMARY_PERIOD):
        self._out = out
        self._period = period
        self._start = time.monotonic()
        self._next = self._start + period
        self._arrivals = {label: [] for label in labels}
        self._last = dict.fromkeys(labels)

    def add(self, sample):
        self._arrivals[sample.label].append(sample.arrival)
        self.tick()

    def tick(self):
        now = time.monotonic()
        if now < self._next:
            return
        span = now - (self._next - self._period)
        for label, arrivals in self._arrivals.items():
            previous = self._last[label]
            times = ([previous] if previous is not None else []) + arrivals
            gaps = [b - a for a, b in zip(times, times[1:], strict=False)]
            gap_text = ("gaps mean %.2f ms, max %.2f ms" % (
                1000.0 * sum(gaps) / len(gaps), 1000.0 * max(gaps))) if gaps else "no gaps"
            print("%-32s %8.1f Hz  %6d samples in %.2f s  %s" % (
                label, len(arrivals) / span, len(arrivals), span, gap_text),
                file=self._out, flush=True)
            if arrivals:
                self._last[label] = arrivals[-1]
            arrivals.clear()
        self._next = now + self._period


def _read(orb, args, out, csv_stream=None):
    """print/log: tap the ports and show or record each sample until done."""
    refs = [portio.find(orb, args.naming, target, args.type) for target in args.ports]
    t0 = time.monotonic()     # before the first connect: no sample arrives earlier
    reader = portio.Reader(orb, refs, subscription=args.subscription, push_rate=args.push_rate,
                           name="rh_port_" + args.command)
    try:
        fmt = "csv" if csv_stream is not None else args.format
        writer = portlog.Writer(csv_stream or out, t0) if fmt == "csv" else None
        summary = RateSummary([r.label for r in refs], out) if args.rate else None
        several = len(refs) > 1
        counts = dict.fromkeys(reader.types, 0)
        flushed = t0
        for sample in reader.samples(args.count, args.duration, args.silence):
            counts[sample.label] += 1
            data_type = reader.types[sample.label]
            if summary is not None:
                summary.add(sample)
            elif writer is not None:
                writer.write(sample, data_type)
            elif fmt == "json":
                print(_json_line(sample, data_type, t0), file=out)
            else:
                print(_text_line(sample, data_type, several), file=out)
            if csv_stream is None:
                out.flush()
            elif sample.arrival - flushed > FLUSH_PERIOD:
                csv_stream.flush()
                flushed = sample.arrival
        return counts
    finally:
        reader.close()


def _print(orb, args, out):
    _read(orb, args, out)
    return EXIT["ok"]


def _log(orb, args, out):
    with open(args.out, "w", newline="", encoding="utf-8") as stream:
        try:
            counts = _read(orb, args, out, csv_stream=stream)
        except KeyboardInterrupt:
            counts = None
    if counts is not None:
        print("wrote %s: %s" % (args.out, ", ".join(
            "%d rows of %s" % (n, label) for label, n in counts.items())), file=out)
    else:
        print("wrote %s (interrupted)" % args.out, file=out)
    return EXIT["ok"]


# ---- inject -----------------------------------------------------------------------

def _samples_to_send(ref, args):
    """[(delay from the start in s, [value texts])], each checked against the type."""
    if args.from_csv:
        if args.values or args.rate:
            raise CommandFailed(EXIT["usage"], "--from-csv replays a file: no VALUES, no --rate")
        try:
            rows = portlog.read(args.from_csv)
        except (OSError, portlog.LogFormatError) as err:
            raise CommandFailed(EXIT["usage"], str(err)) from None
        ports = list(dict.fromkeys(row.port for row in rows))
        if args.csv_port:
            rows = [row for row in rows if row.port == args.csv_port]
        elif len(ports) > 1:
            raise CommandFailed(EXIT["usage"], "%s holds several ports (%s): choose one with "
                                "--csv-port" % (args.from_csv, ", ".join(ports)))
        if not rows:
            raise CommandFailed(EXIT["usage"], "%s has no rows%s" % (
                args.from_csv, " of " + args.csv_port if args.csv_port else ""))
        plan = [(row.arrival - rows[0].arrival, row.values) for row in rows]
    else:
        if not args.values:
            raise CommandFailed(EXIT["usage"], "give the values to send (%s: %s)" % (
                ref.data_type.name, ref.data_type.describe()))
        if args.rate is None and (args.count is not None or args.duration is not None):
            raise CommandFailed(EXIT["usage"], "--count and --duration go with --rate")
        plan = [(0.0, args.values)]
    for number, (_, texts) in enumerate(plan, start=1):
        try:
            ref.data_type.encode(ref.data_type.build(texts))
        except datatypes.ValueMismatch as err:
            where = " (row %d of %s)" % (number, args.from_csv) if args.from_csv else ""
            raise CommandFailed(EXIT["usage"], "%s%s: %s; nothing sent" % (
                ref.label, where, err)) from None
    return plan


def _schedule(plan, args):
    """(delay, texts) pairs to send: the plan, or its one sample repeated at --rate."""
    if args.rate is None:
        yield from plan
        return
    texts = plan[0][1]
    number = 0
    while args.count is None or number < args.count:
        delay = number / args.rate
        if args.duration is not None and delay >= args.duration:
            return
        yield delay, texts
        number += 1


def _inject(orb, args, out):
    if args.rate is not None and args.rate <= 0:
        raise CommandFailed(EXIT["usage"], "--rate must be > 0")
    ref = portio.find(orb, args.naming, args.port, args.type)
    plan = _samples_to_send(ref, args)
    sent, refused = 0, {}
    injector = portio.injector(orb, ref, name="rh_port_inject")
    start = time.monotonic()
    try:
        for delay, texts in _schedule(plan, args):
            wait = start + delay - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            status = injector.send(ref.data_type.build(texts))
            sent += 1
            if status != OpenRTM.PORT_OK:
                refused[str(status)] = refused.get(str(status), 0) + 1
        elapsed = time.monotonic() - start
        time.sleep(args.linger)
    except KeyboardInterrupt:
        elapsed = time.monotonic() - start
    finally:
        injector.close()
    if sent == 1 and args.rate is None and not args.from_csv:
        print("%s <- %s" % (ref.label, " ".join(plan[0][1])), file=out)
    else:
        print("sent %d samples to %s in %.2f s" % (sent, ref.label, elapsed), file=out)
    if refused:
        print("rh-port: %s refused %s" % (ref.label, ", ".join(
            "%d with %s" % (n, status) for status, n in refused.items())), file=sys.stderr)
        return EXIT["refused"]
    return EXIT["ok"]


# ---- plot -------------------------------------------------------------------------

def _plot(args, out):
    target = args.out or os.path.splitext(args.csv)[0] + ".png"
    try:
        rows = portlog.read(args.csv)
        panels = plot.log_png(target, rows, title=os.path.basename(args.csv))
    except (OSError, portlog.LogFormatError, ValueError) as err:
        raise CommandFailed(EXIT["usage"], str(err)) from None
    print("wrote %s (%d rows, %d port%s)" % (target, len(rows), panels,
                                            "" if panels == 1 else "s"), file=out)
    return EXIT["ok"]


# ---- the command ------------------------------------------------------------------

def build_parser():
    parser = argparse.ArgumentParser(
        prog="rh-port", description="Print, inject, log and plot the data ports of running "
        "OpenRTM components (rtprint, rtinject and rtlog for this Python).",
        epilog="PORT is COMPONENT:PORT (instance name, naming path or rtshell path "
        "/HOST:PORT/ctx/NAME.rtc:PORT). " + EXIT.sentence())
    add_network_options(parser, "naming service when PORT names none")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def reading(cmd):
        cmd.add_argument("ports", nargs="+", metavar="PORT", help="OutPort(s) to read")
        cmd.add_argument("--count", type=int, help="stop after this many samples (all ports)")
        cmd.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
        cmd.add_argument("--subscription", choices=portio.SUBSCRIPTIONS, default="new",
                         help="how the port sends to us (default %(default)s)")
        cmd.add_argument("--push-rate", type=float, metavar="HZ",
                         help="with --subscription periodic: samples per second")
        cmd.add_argument("--silence", type=float, default=DEFAULT_SILENCE, metavar="S",
                         help="give up when a port sent nothing for S s (default %(default)s)")
        cmd.add_argument("--type", metavar="NAME",
                         help="data type instead of the port's dataport.data_type")

    show = sub.add_parser("print", help="print each sample as it arrives")
    reading(show)
    show.add_argument("--format", choices=("text", "csv", "json"), default="text",
                      help="text: time and values; csv: as log writes; json: one object a "
                      "line (default %(default)s)")
    show.add_argument("--rate", action="store_true",
                      help="instead of the samples, their arrival rate and gaps once a second")
    log = sub.add_parser("log", help="record ports into one CSV with arrival times")
    reading(log)
    log.add_argument("--out", required=True, metavar="FILE.csv", help="the CSV to write")
    log.set_defaults(rate=False, format="csv")

    inject = sub.add_parser("inject", help="send samples to an InPort")
    inject.add_argument("port", metavar="PORT", help="the InPort")
    inject.add_argument("values", nargs="*", metavar="VALUE",
                        help="the sample's values (its members but tm, flattened; put -- "
                        "before values such as -1e-3)")
    inject.add_argument("--rate", type=float, metavar="HZ", help="send repeatedly at HZ")
    inject.add_argument("--count", type=int, help="with --rate: this many samples")
    inject.add_argument("--duration", type=float, metavar="S", help="with --rate: for S s")
    inject.add_argument("--from-csv", metavar="FILE",
                        help="replay the rows of an rh-port CSV at their own timing")
    inject.add_argument("--csv-port", metavar="NAME",
                        help="with --from-csv: the rows of this port (the file's port column)")
    inject.add_argument("--type", metavar="NAME",
                        help="data type instead of the port's dataport.data_type")
    inject.add_argument("--linger", type=float, default=DEFAULT_LINGER, metavar="S",
                        help="keep the connector S s after the last sample (default "
                        "%(default)s): an InPort's samples go with its connector, so the "
                        "component must have read them by then")

    draw = sub.add_parser("plot", help="draw an rh-port CSV as a PNG")
    draw.add_argument("csv", metavar="FILE.csv")
    draw.add_argument("--out", metavar="FILE.png", help="default: FILE.png beside the CSV")
    return parser


def main(argv=None, orb=None, out=None):
    """The command; returns the exit status. ``orb`` and ``out`` may be injected."""
    return command_main(run, argv, orb, out)


def run(argv=None, orb=None, out=None):
    out = out or sys.stdout
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit_:
        return EXIT["usage"] if exit_.code else EXIT["ok"]
    if args.command == "plot":
        return _report(lambda: _plot(args, out))
    previous = interrupts.sigterm_as_interrupt()
    own_orb = orb is None
    try:
        orb = orb or get_orb(endpoint=args.endpoint or endpoint_for(_naming_of(args)))
        if args.command == "inject":
            return _report(lambda: _inject(orb, args, out))
        if args.command == "log":
            return _report(lambda: _log(orb, args, out))
        return _report(lambda: _print(orb, args, out))
    except KeyboardInterrupt:
        return EXIT["ok"]
    finally:
        if own_orb:
            shutdown_orb()
        interrupts.restore(previous)


def _naming_of(args):
    """The naming service of the (first) port the command names."""
    target = args.port if args.command == "inject" else args.ports[0]
    component = target.rpartition(":")[0] or target
    return split_rtshell_path(component, args.naming)[0]


def _report(command):
    """Run a command; its errors as one line on stderr and an exit status."""
    try:
        return command()
    except CommandFailed as err:
        message, status = str(err), err.status
    except portio.SilentPortError as err:
        message, status = str(err), EXIT["silent"]
    except datatypes.UnknownTypeError as err:
        message, status = str(err), EXIT["unknown_type"]
    except portio.PortUsageError as err:
        message, status = str(err), EXIT["usage"]
    except NotFoundError as err:
        message, status = str(err), EXIT["not_found"]
    except RTCError as err:
        message, status = str(err), EXIT["communication"]
    except CORBA.Exception as err:
        message, status = describe(err), EXIT["communication"]
    print("rh-port: %s" % message, file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
