#!/usr/bin/env python3
"""RH_HandCtrlWrapper: the RT-Component that controls the open/close velocity of the
gripper of the NEDO Reference Hardware (RH) arm, used together with an RMRC component.

Ports (docs/spec.md §3.1, all ``RTC::TimedDoubleSeq``; n = ``jointnum``):

    InPort  JointVel      n    joint velocities [rad/s] from RMRC
    InPort  ThPos         n+1  joint angles [rad], then the gripper width [length_unit]
    OutPort Th            n    joint angles [rad] to RMRC (ThPos's angles and timestamp)
    OutPort JointGripVel  n+1  joint velocities, then the gripper velocity [length_unit/s]
    OutPort GripperStatus 5    mode, condition, width (-1 unknown), held width (0 none),
                               reason code; on every change and at ``status_rate``
    Service ComRHHandWrap      provider ``com_tool_ctrl`` (instance name ``com_tool_ctrl``)

Beyond the spec, offered as the ``interfaces`` parameter says when the component is created
(both by default): OpenRTM's ``RTC::Gripper`` on the service port ``Gripper`` with the
OutPort ``GripperState`` (``RTC::GripperState``, written with GripperStatus), and JARA's
``ManipulatorCommonInterface_Middle`` and ``_Common`` on the ports of those names (see
:mod:`rh_services`).

The gripper itself is :mod:`gripper_logic`; the configuration table is
:mod:`rh_parameters`; the per-cycle data path is :mod:`rh_data_path`; the service
servants are :mod:`rh_services`; this file is the glue between them and OpenRTM: ports,
the callbacks, the entry points. It runs unchanged on OpenRTM-aist-Python when that is
importable and on the project's runtime (rtmlite) otherwise (see :mod:`rtmlite.runtime`).

Every parameter is bound as a string and parsed by :mod:`rh_parameters`, so that a value
that does not parse or check is refused with a log message and the previous valid value
stays in force, on OpenRTM as on rtmlite; what is refused, and when a value applies, is
:mod:`rh_config_policy`.
"""
from __future__ import annotations

import logging
import operator
import sys
import time

import gripper_logic as gl
import rh_hardware as rh
import rh_services as services
from rh_config_policy import ConfigPolicy
from rh_data_path import STATUS_FIELDS, WARNING_INTERVAL, DataPath
from rh_parameters import PARAMETER_NAMES, PARAMETERS, Settings, SettingsError, spec_list
from rtmlite.ratelimit import RateLimitedLog
from rtmlite.runtime import RTC, OpenRTM_aist, run_standalone

log = logging.getLogger("RH_HandCtrlWrapper")

TYPE_NAME = "RH_HandCtrlWrapper"
CATEGORY = "Manipulator"

MAX_READS_PER_CYCLE = 64
"""Bound on samples taken from one InPort per cycle, so a flooding peer cannot stall the
execution context; the rest wait for the next cycle."""

_VALUE = operator.itemgetter(0)
"""A bound variable's value: OpenRTM binds each parameter to a one-element list."""

MAX_FAILING_WRITE_CYCLES = 100
"""Successive cycles (0.1 s at 1000 Hz) in which a port write may raise before the cycle
counts as failed (zero velocity, ERROR): a connector released during a write is a passing
fault of that connection; a write that keeps raising is not."""

rh_handctrlwrapper_spec = spec_list([
    "implementation_id", TYPE_NAME,
    "type_name", TYPE_NAME,
    "description", "RH gripper open/close velocity wrapper (used with RMRC)",
    "version", "1.0.0",
    "vendor", "rh-handctrlwrapper",
    "category", CATEGORY,
    "activity_type", "PERIODIC",
    "kind", "DataFlowComponent",
    "max_instance", "1",
    "language", "Python",
    "lang_type", "SCRIPT"])


class PullConnectionWarning(OpenRTM_aist.ConnectorListener):
    """Warns, naming the InPort, of a connector made with ``dataport.dataflow_type: pull``.
    The component takes its inputs as they are pushed (``isNew``, as OpenRTM components
    commonly do), and a pull connector never reports a sample to ``isNew``: nothing it
    could deliver would be read, and the gripper would run on stale inputs in silence."""

    # OpenRTM 2.x and rtmlite combine their listeners' statuses; 1.2 has none and ignores it
    _NO_CHANGE = getattr(getattr(OpenRTM_aist, "ConnectorListenerStatus", None), "NO_CHANGE", None)

    def __init__(self, port_name: str):
        self._port_name = port_name

    def __call__(self, info):
        if info.properties.getProperty("dataflow_type").strip().lower() == "pull":
            log.warning("%s: connector %s uses dataflow_type pull, which this component does "
                        "not read: nothing will arrive through it (connect with push)",
                        self._port_name, info.name)
        return self._NO_CHANGE


# --- the component ---------------------------------------------------------------------

def _timed(length: int):
    return RTC.TimedDoubleSeq(RTC.Time(0, 0), [0.0] * length)


class RH_HandCtrlWrapper(OpenRTM_aist.DataFlowComponentBase):
    """The component: ports, service and configuration around DataPath; glue only."""

    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        self._holders = [[p.default] for p in PARAMETERS]  # bound variables, as strings
        self._seen = [p.default for p in PARAMETERS]        # their values last looked at
        self._config = ConfigPolicy()        # what is in force, refused, waiting
        self._logic = gl.GripperLogic(self._config.settings.gripper)
        self._path = DataPath(self._logic, self._config.settings)
        self._d_jointvel = _timed(0)
        self._d_thpos = _timed(0)
        self._d_th = _timed(0)
        self._d_jgv = _timed(0)
        self._d_status = _timed(len(STATUS_FIELDS))
        self._jointvel_in = OpenRTM_aist.InPort("JointVel", self._d_jointvel)
        self._thpos_in = OpenRTM_aist.InPort("ThPos", self._d_thpos)
        self._th_out = OpenRTM_aist.OutPort("Th", self._d_th)
        self._jgv_out = OpenRTM_aist.OutPort("JointGripVel", self._d_jgv)
        self._status_out = OpenRTM_aist.OutPort("GripperStatus", self._d_status)
        self._service_port = OpenRTM_aist.CorbaPort(rh.SERVICE_PORT)
        self._commands = commands = services.Commands(self._logic)
        self._service = services.ComToolCtrl(commands)
        self._d_state = RTC.GripperState(RTC.Time(0, 0), RTC.GRIPPER_STATE_UNKNOWN)
        self._state_out = OpenRTM_aist.OutPort(rh.STATE_PORT, self._d_state)
        self._gripper_port = OpenRTM_aist.CorbaPort(rh.GRIPPER_PORT)
        self._gripper_service = services.GripperService(commands, RTC)
        self._mci_ports = {name: OpenRTM_aist.CorbaPort(name)
                           for name in (rh.MCI_PORT, rh.MCI_COMMON_PORT)}
        self._offered = frozenset()          # the optional interfaces, fixed at creation
        self._outputs_live = False
        self._last_time = 0.0
        self.write_faults = 0
        """Port writes that raised (each logged, rate-limited; see :meth:`_write`)."""
        self._failing_write_cycles = 0
        self._write_fault_log = RateLimitedLog(log, WARNING_INTERVAL)

    # lifecycle ------------------------------------------------------------------------

    def onInitialize(self):
        for p, holder in zip(PARAMETERS, self._holders, strict=True):
            self.bindParameter(p.name, holder, p.default)
        self.addInPort("JointVel", self._jointvel_in)
        self.addInPort("ThPos", self._thpos_in)
        for name, port in (("JointVel", self._jointvel_in), ("ThPos", self._thpos_in)):
            port.addConnectorListener(OpenRTM_aist.ConnectorListenerType.ON_CONNECT,
                                      PullConnectionWarning(name))
        self.addOutPort("Th", self._th_out)
        self.addOutPort("JointGripVel", self._jgv_out)
        self.addOutPort("GripperStatus", self._status_out)
        self._service_port.registerProvider(rh.SERVICE_INSTANCE, rh.SERVICE_TYPE, self._service)
        self.addPort(self._service_port)
        self._offered = self._take_init_parameters().interfaces
        if "gripper" in self._offered:
            self.addOutPort(rh.STATE_PORT, self._state_out)
            self._gripper_port.registerProvider(rh.GRIPPER_INSTANCE, rh.GRIPPER_TYPE,
                                                self._gripper_service)
            self.addPort(self._gripper_port)
        if "mci" in self._offered:
            path = self._path
            for name, providers in services.mci_providers(
                    self._commands, path.joint_angles, lambda: path.jointnum,
                    lambda: self.getExecutionRate(0)).items():
                for instance, type_name, servant in providers:
                    self._mci_ports[name].registerProvider(instance, type_name, servant)
                self.addPort(self._mci_ports[name])
        log.info("interfaces beside the spec's: %s", ", ".join(sorted(self._offered)) or "none")
        return RTC.RTC_OK

    def onActivated(self, ec_id):
        if not self._take_configuration(activation=True):
            return RTC.RTC_ERROR
        s = self._settings
        if (s.jointnum, s.unit) != (self._path.jointnum, self._path.unit):
            self._path.layout(s.jointnum, s.unit)
        self._d_th.data = self._path.th
        self._d_jgv.data = self._path.joint_grip_vel
        self._d_status.data = self._path.status
        now = time.monotonic()
        self._path.reset(now)
        self._last_time = now - 1e-3
        self._drain(self._thpos_in)
        self._drain(self._jointvel_in)
        self._logic.enable()
        self._outputs_live = True
        log.info("activated: jointnum %d, lengths in %s", s.jointnum, s.unit.value)
        return RTC.RTC_OK

    def onDeactivated(self, ec_id):
        self._stop_outputs("deactivated")
        return RTC.RTC_OK

    def onAborting(self, ec_id):
        self._stop_outputs("aborting (entering the error state)")
        return RTC.RTC_OK

    def onError(self, ec_id):
        self._stop_outputs("error")
        return RTC.RTC_OK

    def onFinalize(self):
        self._stop_outputs("finalized")
        return RTC.RTC_OK

    def onExecute(self, ec_id):
        """Read both inputs, run the logic, then write Th and JointGripVel back to back:
        with flush connections each write is a round trip to the peer, and Python run
        between two of them runs on caches the peer's and the ORB's threads have used
        meanwhile (docs/benchmarks.md, *The C++ OpenRTM-aist peer*)."""
        now = time.monotonic()
        dt = now - self._last_time
        if dt <= 0.0:
            dt = 1e-6
        self._last_time = now
        try:
            self._update_live_configuration()
            path = self._path
            width = None
            port = self._thpos_in
            reads = 0
            while reads < MAX_READS_PER_CYCLE and port.isNew():
                reads += 1
                sample = port.read()
                if path.take_thpos(sample.data, now):
                    width = path.width
                    self._d_th.tm.sec = sample.tm.sec
                    self._d_th.tm.nsec = sample.tm.nsec
            port = self._jointvel_in
            reads = 0
            while reads < MAX_READS_PER_CYCLE and port.isNew():
                reads += 1
                path.take_jointvel(port.read().data, now)
            path.step(now, dt, width)
            OpenRTM_aist.setTimestamp(self._d_jgv)
            written = True
            if width is not None:
                written = self._write(self._th_out, "Th")
            written &= self._write(self._jgv_out, "JointGripVel")
            if path.status_due(now):
                written &= self._write_status()
            self._failing_write_cycles = 0 if written else self._failing_write_cycles + 1
            if self._failing_write_cycles >= MAX_FAILING_WRITE_CYCLES:
                raise RuntimeError("port writes failed in %d successive cycles"
                                   % self._failing_write_cycles)
        except Exception:
            log.exception("execution cycle failed; stopping the outputs")
            self._stop_outputs("internal error")
            return RTC.RTC_ERROR
        return RTC.RTC_OK

    def onConfigurationValue(self, name, value_str):
        """rtmlite's validator hook: refuse at once a value that does not parse, or that a
        bound or conflict names among the configuration it joins
        (:meth:`rh_config_policy.ConfigPolicy.judge`), so that rtconf reports it. OpenRTM
        never calls it; there the same checks refuse the value where it applies."""
        stored = self.getConfigService().getActiveConfigurationSet()
        return self._config.judge(name, value_str, stored.getProperty, self._outputs_live)

    # helpers --------------------------------------------------------------------------

    @staticmethod
    def _drain(port) -> None:
        """Discard samples that arrived while inactive: they are not current."""
        for _ in range(MAX_READS_PER_CYCLE):
            if not port.isNew():
                return
            port.read()

    def _stop_outputs(self, why: str) -> None:
        """Once per leaving ACTIVE: stop the gripper, send one all-zero JointGripVel."""
        if not self._outputs_live:
            return
        self._outputs_live = False
        self._logic.disable(gl.Reason.DEACTIVATED)
        self._path.stop_output()
        try:
            OpenRTM_aist.setTimestamp(self._d_jgv)
            self._write(self._jgv_out, "JointGripVel")
            self._path.fill_status()
            self._write_status()
        except Exception:
            log.exception("could not write the stop outputs")
        log.info("%s: gripper stopped, zero velocity sent", why)

    def _write_status(self) -> bool:
        """GripperStatus as the data path filled it, and GripperState beside it if offered;
        whether every write went through."""
        OpenRTM_aist.setTimestamp(self._d_status)
        written = self._write(self._status_out, "GripperStatus")
        if "gripper" in self._offered:
            self._d_state.status = services.gripper_state(RTC, self._logic.get_cond())
            OpenRTM_aist.setTimestamp(self._d_state)
            written &= self._write(self._state_out, rh.STATE_PORT)
        return written

    def _write(self, port, name: str) -> bool:
        """``port.write()``; whether it returned. An exception out of the runtime's write is
        a fault of one connection, not of the gripper: OpenRTM-aist-Python 2.1.0 raises
        AttributeError when a connector is released while its write runs (see
        docs/compatibility.md). It is counted and logged (rate-limited), and the next cycle
        writes again; :data:`MAX_FAILING_WRITE_CYCLES` bounds how long that may go on."""
        try:
            port.write()
            return True
        except Exception as err:
            self.write_faults += 1
            self._write_fault_log.log(logging.WARNING, "%s: write raised %r (%d so far); the "
                                      "next cycle writes again", name, err, self.write_faults)
            return False

    @property
    def _settings(self) -> Settings:
        return self._config.settings

    @property
    def _in_force(self) -> dict[str, str]:
        return self._config.in_force

    def _bound(self) -> dict[str, str]:
        """The bound variables' values, as strings."""
        return {name: str(holder[0]) for name, holder in zip(PARAMETER_NAMES, self._holders,
                                                              strict=True)}

    def _take_init_parameters(self) -> Settings:
        """At creation: the init parameters' bound values; the settings they make."""
        return self._config.take_init(self._bound())

    def _take_configuration(self, activation: bool) -> bool:
        """Take the bound configuration (:meth:`rh_config_policy.ConfigPolicy.take`) and
        apply what changed to the data path and the logic; False only when the first
        activation has no valid layout."""
        self._seen = list(map(_VALUE, self._holders))
        try:
            settings = self._config.take(self._bound(), activation)
        except SettingsError as err:
            log.error("cannot activate: %s", err)
            return False
        if settings is not None:
            self._path.settings = settings
            self._logic.configure(settings.gripper)
        return True

    def _update_live_configuration(self) -> None:
        """Each cycle: take configuration changes the runtime applied since the last one."""
        if list(map(_VALUE, self._holders)) != self._seen:     # C loops, no Python frame
            self._take_configuration(activation=False)


# --- OpenRTM entry points --------------------------------------------------------------

def RH_HandCtrlWrapperInit(manager):
    """Register the factory (the name rtcd's manager.modules.preload looks for)."""
    profile = OpenRTM_aist.Properties(defaults_str=rh_handctrlwrapper_spec)
    manager.registerFactory(profile, RH_HandCtrlWrapper, OpenRTM_aist.Delete)


def MyModuleInit(manager):
    """Standalone start: register and create, unless rtc.conf already does it (preload,
    precreate), so that ``python RH_HandCtrlWrapper.py -f rtc.conf`` makes one instance."""
    config = manager.getConfig()
    if not any(p.getProperty("implementation_id") == TYPE_NAME
               for p in manager.getFactoryProfiles()):
        RH_HandCtrlWrapperInit(manager)
    precreate = config.getProperty("manager.components.precreate").split(",")
    if TYPE_NAME not in (name.strip().partition("?")[0] for name in precreate):
        manager.createComponent(TYPE_NAME)


def main(argv=None):
    """Standalone: ``python RH_HandCtrlWrapper.py -f rtc.conf`` (OpenRTM's options)."""
    return run_standalone(MyModuleInit, argv)


if __name__ == "__main__":
    sys.exit(main())
