"""rh-supervise: bring a system up from its RTSProfile and keep it wired.

    rh-supervise [--interval S] [--no-start] PROFILE.xml

Waits until every component of the profile answers, restores it (``rtresurrect``: its
connectors and configuration) and activates it (``rtstart``) -- unless ``--no-start``,
for a system already up. Then, every ``--interval`` seconds, looks at each connector of
the profile on both of its ports; when it is gone from either (a peer restarted, a link
outage made a port drop it, OpenRTM's rule for a failed call), the half still
registered is disconnected and the connector is made again as soon as both ports
answer. Every such action is logged.

It never activates, deactivates, configures or commands anything after the start: a
restarted component is wired again and left as its process started it (logged, so that
a person activates it). The components keep OpenRTM's semantics; the watchdogs that
stop the gripper are theirs. Ends on Ctrl-C or SIGTERM.
"""
from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading
import time

import rtsprofile.rts_profile
from omniORB import CORBA
from rtctree.rtc import RTC, SDOPackage

from rh_client.errors import RTCError, describe
from rh_client.exitcodes import ExitCodes
from rh_client.naming import DEFAULT_NAMING, Naming
from rh_client.orb import command_main, endpoint_for, get_orb, shutdown_orb
from rh_lab import processes

log = logging.getLogger("rh-supervise")

EXIT = ExitCodes(
    ("ok", 0, "ended by Ctrl-C or SIGTERM"),
    ("start_failed", 1, "the start failed (rtresurrect or rtstart)"),
    ("usage", 2, "usage, or a profile that cannot be read"),
)
__doc__ += "\n" + EXIT.docstring()

CALL_TIMEOUT_MS = 1000
"""Calls to a peer behind a cut link give up after this, so that a round never waits
long for a host that went away and the next one starts soon after it is back."""
STARTUP_TIMEOUT = 60.0


class Link:
    """One connector of the profile: its two ports named "Instance.Port", the paths
    (``host:port/name.rtc``) of the components that hold them, its name and properties."""

    def __init__(self, connector, source, target, paths):
        self.name = connector.name
        self.source_path = source.properties.get("COMPONENT_PATH_ID") or paths[source.instance_name]
        self.target_path = target.properties.get("COMPONENT_PATH_ID") or paths[target.instance_name]
        self.source_port, self.target_port = source.port_name, target.port_name
        self.properties = dict(connector.properties)
        self.wired = None   # unknown until the first look

    def __str__(self):
        return "%s -> %s" % (self.source_port, self.target_port)


def links_of(profile):
    """The Links of a profile's data and service port connectors."""
    paths = {c.instance_name: c.path_uri for c in profile.components}
    return ([Link(c, c.source_data_port, c.target_data_port, paths)
             for c in profile.data_port_connectors] +
            [Link(c, c.source_service_port, c.target_service_port, paths)
             for c in profile.service_port_connectors])


class Components:
    """The profile's components found through the naming service, and their ports by
    name; looked up again whenever a call fails (a restarted process has new objects)."""

    def __init__(self, orb):
        self.orb = orb
        self._ports = {}     # path -> {port name: port}
        self._known = {}     # path -> the IOR last seen there, to tell a restart
        self.why = {}        # path -> why it was last found unreachable

    def ports(self, path):
        """{port name: port} of the component at ``host:port/name.rtc``, or None when it
        is not bound or does not answer (why: ``self.why[path]``)."""
        naming_address, _, name = path.partition("/")
        try:
            obj = Naming(self.orb, naming_address).resolve(name)
        except RTCError as err:
            return self._unreachable(path, str(err))
        if obj is None:
            return self._unreachable(path, "not bound in the naming service")
        try:
            ior = self.orb.object_to_string(obj)
            if path in self._ports and self._known.get(path) == ior:
                return self._ports[path]
            ports = {p.get_port_profile().name: p for p in obj._narrow(RTC.RTObject).get_ports()}
        except CORBA.Exception as err:
            return self._unreachable(path, "does not answer: %s" % describe(err))
        if self._known.get(path, ior) != ior:
            log.info("%s was restarted (a new object in the naming service): its "
                     "connectors are made again; it is not activated or configured here",
                     path)
        self._known[path] = ior
        self._ports[path] = ports
        return ports

    def _unreachable(self, path, why):
        self._ports.pop(path, None)
        self.why[path] = why
        return None

    def forget(self, path):
        self._ports.pop(path, None)


def _holds(port, other):
    """The connector ids on ``port`` whose port list has ``other``; None: no answer."""
    try:
        return {prof.connector_id for prof in port.get_connector_profiles()
                if any(p._is_equivalent(other) for p in prof.ports)}
    except CORBA.Exception:
        return None


class Supervisor:
    """Looks at the Links every ``interval`` s and makes again those that are gone, until
    ``stop`` is set."""

    def __init__(self, orb, links, interval):
        self.orb, self.links, self.interval = orb, links, interval
        self.components = Components(orb)
        self.stop = threading.Event()

    def run(self):
        while not self.stop.is_set():
            started = time.monotonic()
            for link in self.links:
                self.check(link)
            self.stop.wait(max(0.0, self.interval - (time.monotonic() - started)))

    def check(self, link):
        """Look at one connector; make it again when it is missing and both ends answer."""
        source = self.components.ports(link.source_path)
        target = self.components.ports(link.target_path)
        if source is None or target is None:
            if link.wired is not False:
                path = link.source_path if source is None else link.target_path
                log.warning("%s: %s %s; waiting for it", link, path, self.components.why[path])
            link.wired = False
            return
        out, into = source.get(link.source_port), target.get(link.target_port)
        if out is None or into is None:
            log.error("%s: no port %s", link, link.source_port if out is None else
                      link.target_port)
            link.wired = False
            return
        on_source, on_target = _holds(out, into), _holds(into, out)
        if on_source is None or on_target is None:
            for path, held in ((link.source_path, on_source), (link.target_path, on_target)):
                if held is None:
                    self.components.forget(path)
            if link.wired is not False:
                log.warning("%s: a port does not answer; waiting for it", link)
            link.wired = False
            return
        if on_source & on_target:
            if link.wired is False:
                log.info("%s: connected", link)
            link.wired = True
            return
        for port, stale in ((out, on_source - on_target), (into, on_target - on_source)):
            for connector_id in stale:
                log.info("%s: disconnecting the half left of connector %s", link, connector_id)
                try:
                    port.disconnect(connector_id)
                except CORBA.Exception as err:
                    log.warning("%s: disconnect %s: %s", link, connector_id,
                                describe(err))
        self.connect(link, out, into)

    def connect(self, link, out, into):
        props = [SDOPackage.NameValue(k, CORBA.Any(CORBA.TC_string, v))
                 for k, v in link.properties.items()]
        profile = RTC.ConnectorProfile(link.name, "", [out, into], props)
        t0 = time.monotonic()
        try:
            code, profile = out.connect(profile)
        except CORBA.Exception as err:
            log.warning("%s: connect failed: %s; trying again", link, describe(err))
            link.wired = False
            return
        if code != RTC.RTC_OK:
            log.warning("%s: the port refused the connection (%s); trying again", link, code)
            link.wired = False
            return
        log.info("%s: connector %s made again (%.0f ms)", link, profile.connector_id,
                 (time.monotonic() - t0) * 1000.0)
        link.wired = True

    def wait_for_components(self, paths, timeout):
        """True once every component answers, False when stopped first; RuntimeError
        after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        missing = list(paths)
        while missing:
            missing = [p for p in missing if self.components.ports(p) is None]
            if not missing:
                return True
            if time.monotonic() > deadline:
                raise RuntimeError("not answering after %.0f s: %s" % (timeout,
                                                                      ", ".join(missing)))
            if self.stop.wait(0.2):
                return False


def rtshell(*argv):
    processes.rtshell(*argv, timeout=120)
    log.info("%s: done", " ".join(argv))


def build_parser():
    parser = argparse.ArgumentParser(prog="rh-supervise", description=__doc__.split("\n\n")[0],
                                     epilog=EXIT.sentence())
    parser.add_argument("profile", help="the system's RTSProfile (XML), e.g. docs/system.xml")
    parser.add_argument("--interval", type=float, default=0.2, metavar="S",
                        help="seconds between two looks at the connectors (default %(default)s)")
    parser.add_argument("--no-start", action="store_true",
                        help="the system is up already: do not rtresurrect/rtstart, only "
                             "keep it wired")
    return parser


def main(argv=None):
    """The command; returns the exit status."""
    return command_main(run, argv)


def run(argv=None):
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit_:
        return EXIT["usage"] if exit_.code else EXIT["ok"]
    logging.basicConfig(level=logging.INFO, stream=sys.stderr,
                        format="%(asctime)s rh-supervise: %(message)s")
    try:
        with open(args.profile, encoding="utf-8") as f:
            profile = rtsprofile.rts_profile.RtsProfile(xml_spec=f)
    except Exception as err:   # OSError, or whatever the XML parser raises
        print("rh-supervise: cannot read %s: %s" % (args.profile, err), file=sys.stderr)
        return EXIT["usage"]
    paths = {c.instance_name: c.path_uri for c in profile.components}
    links = links_of(profile)
    naming = next(iter(paths.values())).partition("/")[0] if paths else DEFAULT_NAMING
    orb = get_orb(["-ORBclientCallTimeOutPeriod", str(CALL_TIMEOUT_MS),
                   "-ORBclientConnectTimeOutPeriod", str(CALL_TIMEOUT_MS)],
                  endpoint=endpoint_for(naming))
    supervisor = Supervisor(orb, links, args.interval)
    previous = signal.signal(signal.SIGTERM, lambda *a: supervisor.stop.set())
    status = EXIT["ok"]
    try:
        if not args.no_start and supervisor.wait_for_components(paths.values(),
                                                                STARTUP_TIMEOUT):
            rtshell("rtresurrect", args.profile)
            rtshell("rtstart", args.profile)
        log.info("keeping %d connectors of %s wired", len(links), args.profile)
        supervisor.run()
    except KeyboardInterrupt:
        pass
    except RuntimeError as err:   # a failed start (ProcessError is one)
        log.error("%s", err)
        status = EXIT["start_failed"]
    finally:
        signal.signal(signal.SIGTERM, previous)
        shutdown_orb()
    return status


if __name__ == "__main__":
    main()
