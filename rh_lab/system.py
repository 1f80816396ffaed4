"""The demo system on one machine: a naming service, RH_HandCtrlWrapper, the simulated RH
unit and the RMRC stand-in, each in a process of its own as rtcd would run them, wired
and configured from an RTSProfile.

    RMRCStandIn0.JointVel    -> RH_HandCtrlWrapper0.JointVel
    RH_HandCtrlWrapper0.Th   -> RMRCStandIn0.Th
    RHUnitSim0.ThPos         -> RH_HandCtrlWrapper0.ThPos
    RH_HandCtrlWrapper0.JointGripVel -> RHUnitSim0.JointGripVel

:func:`system_profile` builds that RTSProfile (``docs/system.xml`` is its output for a
naming service at 127.0.0.1:2809: ``python -m rh_lab.system > docs/system.xml``);
:class:`System` starts, wires (``rtresurrect``), activates (``rtstart``) and stops it.
Processes are ended by the PIDs started here, never by name.
"""
from __future__ import annotations

import importlib.util
import os
import sys
import tempfile

import rtsprofile.component
import rtsprofile.composite_type
import rtsprofile.config_set
import rtsprofile.exec_context
import rtsprofile.location
import rtsprofile.port_connectors
import rtsprofile.ports
import rtsprofile.rts_profile
import rtsprofile.targets

from rh_client.errors import RTCError
from rh_client.naming import DEFAULT_NAMING, Naming, naming_answers
from rh_client.orb import LOOPBACK, get_orb
from rh_client.ports import DATA_TYPE
from rh_hardware import GRIPPER_PORT, MCI_COMMON_PORT, MCI_PORT, SERVICE_PORT
from rh_lab import rtcconf
from rh_lab.processes import NamingService, Process, child_env, rtshell, wait_until

WRAPPER, UNIT, RMRC = "RH_HandCtrlWrapper0", "RHUnitSim0", "RMRCStandIn0"
PROFILE_DATE = "2026-01-01T00:00:00"


class Member:
    """One component of the system: where its module is, its profile and configuration."""

    def __init__(self, module, type_name, category, instance, inports, outports,
                 svcports=(), config=None, conf_file=None, rate=None):
        self.module, self.type_name, self.category = module, type_name, category
        self.rate = rate
        self.instance = instance
        self.inports, self.outports, self.svcports = list(inports), list(outports), list(svcports)
        self.config = dict(config or {})
        self.conf_file = conf_file

    @property
    def id(self):
        return "RTC:rh-handctrlwrapper:%s:%s:1.0.0" % (self.category, self.type_name)

    def path(self):
        """The module file (rtcd loads it by file name from manager.modules.load_path)."""
        spec = importlib.util.find_spec(self.module)
        if spec is None or not spec.origin:
            raise RuntimeError("cannot find the module %s" % self.module)
        return spec.origin


TOLERANT = {WRAPPER: {"width_timeout": "0.5", "jointvel_timeout": "0.5"},
            UNIT: {"command_timeout": "0.5"}}
"""Timeouts of the demo system, wider than the defaults (0.1 s): three Python processes
at 1 kHz on a busy desktop can be descheduled for a few hundred ms, which the defaults,
meant for the robot, would rightly take for a dead peer."""


def members(object_width=0.03, pattern="sine", overrides=None):
    """The three components with the demo's configuration (the rest: their defaults);
    ``overrides``: {instance: {parameter: value}} on top."""
    group = [
        Member("RH_HandCtrlWrapper", "RH_HandCtrlWrapper", "Manipulator", WRAPPER,
               ["JointVel", "ThPos"], ["Th", "JointGripVel", "GripperStatus", "GripperState"],
               [SERVICE_PORT, GRIPPER_PORT, MCI_PORT, MCI_COMMON_PORT],
               conf_file="RH_HandCtrlWrapper.conf",
               config=TOLERANT[WRAPPER]),
        Member("rh_sim.RHUnitSim", "RHUnitSim", "Simulator", UNIT, ["JointGripVel"], ["ThPos"],
               config=dict(TOLERANT[UNIT], object_width=repr(object_width), width="0.07")),
        Member("rh_sim.RMRCStandIn", "RMRCStandIn", "Simulator", RMRC, ["Th"], ["JointVel"],
               config={"pattern": pattern}, rate=100.0),
    ]
    for m in group:
        m.config.update((k, str(v)) for k, v in (overrides or {}).get(m.instance, {}).items())
    return group


# (source instance, port, target instance, port)
LINKS = [
    (RMRC, "JointVel", WRAPPER, "JointVel"),
    (WRAPPER, "Th", RMRC, "Th"),
    (UNIT, "ThPos", WRAPPER, "ThPos"),
    (WRAPPER, "JointGripVel", UNIT, "JointGripVel"),
]
SUBSCRIPTION = "new"
"""Each writer hands its newest sample to a sender thread of the connector and goes on:
a slow peer can neither block the 1 kHz cycle nor receive stale samples (rtcon's
default too; OpenRTM's own default, flush, sends in the writer's cycle)."""


def system_profile(naming=DEFAULT_NAMING, group=None, rate=1000.0):
    """The RTSProfile (rtsprofile object) of the system with components bound at
    ``naming`` as ``%n.rtc`` (the demo's naming.formats)."""
    group = group or members()
    by_instance = {m.instance: m for m in group}
    profile = rtsprofile.rts_profile.RtsProfile()
    profile.id = "RTSystem:rh-handctrlwrapper:RHGripperDemo:1.0"
    profile.abstract = ("RH_HandCtrlWrapper with the simulated RH unit and the RMRC stand-in "
                        "(rh-demo / make demo runs it)")
    profile.creation_date = profile.update_date = PROFILE_DATE
    profile.version = rtsprofile.RTSPROFILE_SPEC_VERSION
    for m in group:
        comp = rtsprofile.component.Component(
            id=m.id, path_uri="%s/%s.rtc" % (naming, m.instance), active_configuration_set="default",
            instance_name=m.instance, composite_type=rtsprofile.composite_type.NONE,
            is_required=True, location=rtsprofile.location.Location())
        for name in m.inports + m.outports:
            comp.data_ports.append(rtsprofile.ports.DataPort(name))
        for name in m.svcports:
            comp.service_ports.append(rtsprofile.ports.ServicePort(name))
        if m.config:
            conf = rtsprofile.config_set.ConfigurationSet(id="default")
            for name in sorted(m.config):
                conf.configuration_data.append(
                    rtsprofile.config_set.ConfigurationData(name=name, data=m.config[name]))
            comp.configuration_sets.append(conf)
        comp.execution_contexts.append(rtsprofile.exec_context.ExecutionContext(
            id="0", kind="PERIODIC", rate=m.rate or rate))
        profile.components.append(comp)
    for src, sport, dst, dport in LINKS:
        if src not in by_instance or dst not in by_instance:
            continue
        source = rtsprofile.targets.TargetPort(by_instance[src].id, src, "%s.%s" % (src, sport))
        target = rtsprofile.targets.TargetPort(by_instance[dst].id, dst, "%s.%s" % (dst, dport))
        source.properties["COMPONENT_PATH_ID"] = "%s/%s.rtc" % (naming, src)
        target.properties["COMPONENT_PATH_ID"] = "%s/%s.rtc" % (naming, dst)
        conn = rtsprofile.port_connectors.DataPortConnector(
            connector_id="%s_%s" % (sport, dport), name="%s%s" % (sport, dport),
            data_type=DATA_TYPE, interface_type="corba_cdr", data_flow_type="push",
            subscription_type=SUBSCRIPTION, source_data_port=source, target_data_port=target)
        conn.properties = {"dataport.data_type": DATA_TYPE,
                           "dataport.dataflow_type": "push",
                           "dataport.interface_type": "corba_cdr",
                           "dataport.subscription_type": SUBSCRIPTION}
        profile.data_port_connectors.append(conn)
    return profile


def profile_xml(naming=DEFAULT_NAMING, **kwargs):
    return system_profile(naming, **kwargs).save_to_xml()


class System:
    """Start, wire, activate and stop the system (use as a context manager).

    ``naming``: use the naming service answering there, else (``start_naming``) start
    omniNames on a free loopback port. ``endpoint``: the address the components listen on
    and publish (loopback: also the Unix-domain endpoint). ``extra_conf``: {instance: {key: value}} lines added
    to that component's rtc.conf (e.g. ``{"RHUnitSim0": {"Simulator.RHUnitSim.conf.default.
    object_width": "0"}}``). ``naming_format``: OpenRTM's naming.formats for the components.
    """

    def __init__(self, workdir=None, naming=DEFAULT_NAMING, start_naming=True, rate=1000.0,
                 extra_conf=None, naming_format="%n.rtc", group=None, say=None,
                 endpoint=LOOPBACK):
        self.workdir = os.path.abspath(workdir or tempfile.mkdtemp(prefix="rh-system-"))
        os.makedirs(self.workdir, exist_ok=True)
        self.naming = naming
        self.endpoint = endpoint
        self._start_naming = start_naming
        self.rate = rate
        self.extra_conf = extra_conf or {}
        self.naming_format = naming_format
        self.group = group or members()
        self.say = say or (lambda text: None)
        self.naming_process = None
        self.children = {}
        self.profile_path = os.path.join(self.workdir, "system.xml")

    # -- naming ------------------------------------------------------------------------
    def ensure_naming(self):
        """Use the naming service at self.naming, or start one; its address."""
        if naming_answers(self.naming):
            self.say("naming service: using the one at %s" % self.naming)
            return self.naming
        if not self._start_naming:
            raise RuntimeError("no naming service answers at %s" % self.naming)
        self.naming_process = NamingService(
            workdir=self.workdir, log_path=os.path.join(self.workdir, "omniNames.log")).start()
        address = self.naming_process.address
        self.say("naming service: none at %s, started omniNames at %s (pid %d)"
                 % (self.naming, address, self.naming_process.pid))
        self.naming = address
        return address

    # -- components --------------------------------------------------------------------
    def conf_keys(self, member, endpoint=None):
        """The rtc.conf keys of one component's process (dicts, later ones win);
        ``endpoint``: its address when not the system's. On loopback it serves as the
        project's rtc.conf does (TCP and omniORB's Unix-domain transport)."""
        path = member.path()
        conf_file = member.conf_file and os.path.join(os.path.dirname(path), member.conf_file)
        endpoint = endpoint or self.endpoint
        return (rtcconf.loopback_keys(self.naming, self.naming_format, member.rate or self.rate,
                                      endpoints=endpoint + ":", unix=endpoint == LOOPBACK),
                rtcconf.component_keys(path, member.type_name, member.category, conf_file),
                self.extra_conf.get(member.instance, {}))

    def launch(self):
        """Start each component with ``python -m rtmlite.rtcd -f <its rtc.conf>``."""
        root = os.path.dirname(self.group[0].path())
        env = child_env([root])
        for m in self.group:
            conf = rtcconf.write(os.path.join(self.workdir, "rtc-%s.conf" % m.instance),
                                 *self.conf_keys(m))
            child = Process([sys.executable, "-m", "rtmlite.rtcd", "-f", conf], env=env, cwd=root,
                            log_path=os.path.join(self.workdir, "%s.log" % m.instance))
            self.children[m.instance] = child
            self.say("started %s: rtcd -f %s (pid %d)" % (m.instance, conf, child.pid))

    def path_of(self, instance):
        """The rtshell path of a component, e.g. /127.0.0.1:2809/RHUnitSim0.rtc."""
        return Naming(get_orb(), self.naming).rtshell_path(instance)

    def wait_registered(self, timeout=20.0):
        naming = Naming(get_orb(), self.naming)

        def registered():
            for instance, child in self.children.items():
                if not child.alive():
                    raise RuntimeError("%s exited:\n%s" % (instance, child.output()))
                try:
                    naming.find_component(instance)[1].get_component_profile()
                except (RTCError, Exception):
                    return False
            return True
        wait_until(registered, timeout, interval=0.05, what="the components in the naming service")

    def rtshell(self, *args, timeout=30, check=True):
        return rtshell(*args, timeout=timeout, check=check)

    def restore(self):
        """Connect and configure from the RTSProfile (rtresurrect)."""
        if self.naming_format != "%n.rtc":
            raise RuntimeError("the RTSProfile names components as %n.rtc")
        with open(self.profile_path, "w", encoding="utf-8") as f:
            f.write(profile_xml(self.naming, group=self.group, rate=self.rate))
        self.rtshell("rtresurrect", self.profile_path)
        self.say("wired and configured: rtresurrect %s" % self.profile_path)

    def activate(self):
        self.rtshell("rtstart", self.profile_path)
        self.say("activated: rtstart %s" % self.profile_path)

    def start(self):
        self.ensure_naming()
        self.launch()
        self.wait_registered()
        self.restore()
        self.activate()
        return self

    def stop(self):
        """Deactivate all (rtstop: nothing is written any more), rtexit every component,
        then end what is left by PID."""
        if os.path.exists(self.profile_path) and any(c.alive() for c in self.children.values()):
            try:
                self.rtshell("rtstop", self.profile_path, timeout=10, check=False)
            except Exception:   # naming gone or a component stuck: rtexit / SIGTERM below
                pass
        for instance, child in self.children.items():
            if child.alive():
                try:
                    self.rtshell("rtexit", self.path_of(instance), timeout=10, check=False)
                except Exception:   # naming gone, component stuck: SIGTERM below
                    pass
        for instance, child in self.children.items():
            child.wait(5.0)
            status = child.stop(timeout=5.0)
            self.say("%s ended (exit status %s)" % (instance, status))
        if self.naming_process is not None:
            self.naming_process.stop()
            self.say("omniNames stopped")

    def __enter__(self):
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc):
        self.stop()


def main(argv=None):
    """Print the RTSProfile: ``python -m rh_lab.system [HOST:PORT] > docs/system.xml``."""
    argv = sys.argv[1:] if argv is None else argv
    sys.stdout.write(profile_xml(argv[0] if argv else DEFAULT_NAMING))
    return 0


if __name__ == "__main__":
    sys.exit(main())
