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

The gripper itself is :mod:`gripper_logic`; the port layouts and units come from
:mod:`rh_hardware`; this file is the glue between them and OpenRTM. It runs unchanged on
OpenRTM-aist-Python when that is importable and on the project's runtime (rtmlite)
otherwise (see :mod:`rtmlite.runtime`).

Configuration comes from one table, :data:`PARAMETERS`: the OpenRTM spec list, the
committed ``RH_HandCtrlWrapper.conf`` and the README's table are generated from it
(``python docs/gen_params.py``). Every parameter is bound as a string and parsed here,
so that a value that does not parse or check is refused with a log message and the
previous valid value stays in force, on OpenRTM as on rtmlite.
"""
from __future__ import annotations

import dataclasses
import logging
import math
import sys
import time
from typing import Callable

import gripper_logic as gl
import rh_hardware as rh
from rh_idl import _GlobalIDL__POA
from rtmlite.runtime import RTC, OpenRTM_aist

log = logging.getLogger("RH_HandCtrlWrapper")

TYPE_NAME = "RH_HandCtrlWrapper"
CATEGORY = "Manipulator"
SERVICE_PORT = "ComRHHandWrap"
SERVICE_TYPE = "com_tool_ctrl"
SERVICE_INSTANCE = "com_tool_ctrl"
"""The provider's interface instance name. rtcon pairs service ports by instance name, so
an RMRC-side consumer must use the same one (or an explicit mapping, README)."""

STATUS_FIELDS = ("mode", "condition", "width", "held_width", "reason")
UNKNOWN_WIDTH = -1.0
MAX_READS_PER_CYCLE = 64
"""Bound on samples taken from one InPort per cycle, so a flooding peer cannot stall the
execution context; the rest wait for the next cycle."""
WARNING_INTERVAL = 5.0
"""Seconds between two warnings about the same kind of bad input."""


# --- the configuration table -----------------------------------------------------------

def _real(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError("must be finite")
    return value


def _positive(text: str) -> float:
    value = _real(text)
    if value <= 0.0:
        raise ValueError("must be > 0")
    return value


def _non_negative(text: str) -> float:
    value = _real(text)
    if value < 0.0:
        raise ValueError("must be >= 0")
    return value


def _jointnum(text: str) -> int:
    value = int(text)
    if value < 1:
        raise ValueError("must be >= 1")
    if value > rh.MAX_JOINTNUM:
        raise ValueError("must be <= %d" % rh.MAX_JOINTNUM)
    return value


def _unit(text: str) -> rh.LengthUnit:
    return rh.LengthUnit.parse(text)


@dataclasses.dataclass(frozen=True)
class Param:
    """One configuration parameter: how it is named, typed, defaulted, checked, documented.

    ``parse`` turns the configuration string into the value or raises ValueError; checks
    between parameters (e.g. max_width against the stroke) are the gripper logic's
    (:meth:`gripper_logic.GripperConfig.validated`). ``applies`` is "live" (taken at the
    end of the cycle in which it is set) or "activation" (taken at the next activation).
    """

    name: str
    type: str            # the OpenRTM __type__: double, int, string
    default: str
    unit: str
    check: str           # RTSystemEditor's __constraints__ syntax; cross checks in doc
    applies: str
    parse: Callable[[str], object]
    doc: str
    field: str | None = None  # the GripperConfig field it sets, if any
    widget: str = "text"


def _logic_default(field: str) -> str:
    """The gripper logic's own default, so no default is written twice."""
    return repr(getattr(gl.GripperConfig(), field))


PARAMETERS: tuple[Param, ...] = (
    Param("max_width", "double", _logic_default("max_width"), "length", "0<x", "live",
          _positive, "maximum opening width; at most the stroke, 0.07 m", "max_width"),
    Param("grip_vel", "double", _logic_default("grip_vel"), "length/s", "0<x", "live",
          _positive, "open/close velocity", "grip_vel"),
    Param("jointnum", "int", "6", "-", "1<=x<=%d" % rh.MAX_JOINTNUM, "activation", _jointnum,
          "number of arm joints; sets the port lengths", widget="spin"),
    Param("length_unit", "string", "m", "-", "(m,mm)", "activation", _unit,
          "unit of the width on ThPos, the gripper velocity on JointGripVel, GripperStatus "
          "and every length parameter here", widget="radio"),
    Param("tolerance", "double", _logic_default("tolerance"), "length", "0<x", "live",
          _positive, "band around 0 and max_width taken as closed / open; below "
          "max_width/2", "tolerance"),
    Param("stall_distance", "double", _logic_default("stall_distance"), "length", "0<x",
          "live", _positive, "less progress than this within stall_time is a stall "
          "(closing: object grasped; opening: obstruction)", "stall_distance"),
    Param("stall_time", "double", _logic_default("stall_time"), "s", "0<x", "live",
          _positive, "window of the stall detection", "stall_time"),
    Param("motion_timeout", "double", _logic_default("timeout"), "s", "0<=x", "live",
          _non_negative, "longest motion; 0 = a full stroke's time * 1.5 + 1 s", "timeout"),
    Param("hold_vel", "double", _logic_default("hold_vel"), "length/s", "0<=x", "live",
          _non_negative, "closing velocity kept after a grasp (0 = none); at most grip_vel",
          "hold_vel"),
    Param("width_timeout", "double", _logic_default("width_timeout"), "s", "0<x", "live",
          _positive, "a motion stops when no valid ThPos came for this long",
          "width_timeout"),
    Param("jointvel_timeout", "double", "0.1", "s", "0<x", "live", _positive,
          "joint velocities older than this (a stale RMRC) are sent as zeros"),
    Param("status_rate", "double", "10.0", "Hz", "0<x", "live", _positive,
          "rate of the periodic GripperStatus write (changes are written at once)"),
)
PARAMETER_NAMES = tuple(p.name for p in PARAMETERS)
_BY_NAME = {p.name: p for p in PARAMETERS}
LENGTH_UNIT_PARAMS = tuple(p.name for p in PARAMETERS if p.unit.startswith("length"))
LAYOUT_PARAMS = tuple(p.name for p in PARAMETERS if p.applies == "activation")


def spec_list() -> list[str]:
    """The OpenRTM component spec: profile keys, then defaults and RTSE's metadata sets."""
    spec = ["implementation_id", TYPE_NAME,
            "type_name", TYPE_NAME,
            "description", "RH gripper open/close velocity wrapper (used with RMRC)",
            "version", "1.0.0",
            "vendor", "rh-handctrlwrapper",
            "category", CATEGORY,
            "activity_type", "PERIODIC",
            "kind", "DataFlowComponent",
            "max_instance", "1",
            "language", "Python",
            "lang_type", "SCRIPT"]
    for p in PARAMETERS:
        spec += ["conf.default." + p.name, p.default]
    for p in PARAMETERS:
        spec += ["conf.__widget__." + p.name, p.widget,
                 "conf.__type__." + p.name, p.type,
                 "conf.__constraints__." + p.name, p.check]
    spec.append("")
    return spec


rh_handctrlwrapper_spec = spec_list()


def conf_text() -> str:
    """The committed RH_HandCtrlWrapper.conf: every parameter with its default."""
    lines = ["# RH_HandCtrlWrapper.conf -- generated from PARAMETERS in RH_HandCtrlWrapper.py",
             "# by `python docs/gen_params.py`; OpenRTM keys, read by rtcd and rtmlite alike.",
             "configuration.active_config: default"]
    for p in PARAMETERS:
        lines.append("# %s [%s] %s; %s; applies: %s" % (p.name, p.unit, p.check, p.doc, p.applies))
        lines.append("conf.default.%s: %s" % (p.name, p.default))
    return "\n".join(lines) + "\n"


def markdown_table() -> str:
    """The README's configuration table."""
    rows = ["| name | type | default | unit | check | applies | meaning |",
            "|---|---|---|---|---|---|---|"]
    for p in PARAMETERS:
        rows.append("| `%s` | %s | `%s` | %s | `%s` | %s | %s |" % (
            p.name, p.type, p.default, p.unit, p.check, p.applies, p.doc))
    return "\n".join(rows) + "\n"


class SettingsError(ValueError):
    """A configuration value is refused; ``name`` is the parameter."""

    def __init__(self, name: str, problem: str):
        super().__init__("%s: %s" % (name, problem))
        self.name = name


def parse_value(name: str, text: str) -> object:
    """One parameter's string -> value; SettingsError naming it when refused."""
    try:
        return _BY_NAME[name].parse(str(text).strip())
    except (TypeError, ValueError) as err:
        raise SettingsError(name, "%r refused: %s" % (text, err)) from None


@dataclasses.dataclass(frozen=True)
class Settings:
    """A complete, checked configuration; lengths of ``gripper`` in metres."""

    jointnum: int
    unit: rh.LengthUnit
    gripper: gl.GripperConfig
    jointvel_timeout: float
    status_period: float


def parse_settings(raw: dict[str, str]) -> Settings:
    """Configuration strings -> Settings, or SettingsError naming the first bad parameter
    (for a conflict between parameters, the one the gripper logic names)."""
    values = {name: parse_value(name, raw[name]) for name in PARAMETER_NAMES}
    unit = values["length_unit"]
    fields = {}
    for p in PARAMETERS:
        if p.field:
            value = values[p.name]
            fields[p.field] = unit.to_metres(value) if p.name in LENGTH_UNIT_PARAMS else value
    try:
        gripper = gl.GripperConfig(max_width_limit=rh.GRIPPER_MAX_WIDTH_M, **fields).validated()
    except gl.ConfigError as err:
        name = next((p.name for p in PARAMETERS if p.field == err.field), err.field)
        problem = str(err)
        if problem.startswith(err.field + ": "):     # ConfigError names its field first
            problem = problem[len(err.field) + 2:]
        raise SettingsError(name, problem) from None
    return Settings(values["jointnum"], unit, gripper, values["jointvel_timeout"],
                    1.0 / values["status_rate"])


DEFAULT_RAW = {p.name: p.default for p in PARAMETERS}


# --- the per-cycle data path (no CORBA, no clock) --------------------------------------

class RateLimitedWarning:
    """Warn at once the first time, then at most every ``interval`` s with a count."""

    def __init__(self, logger: logging.Logger, interval: float = WARNING_INTERVAL):
        self._log = logger
        self._interval = interval
        self._next = -math.inf
        self._suppressed = 0

    def __call__(self, now: float, msg: str, *args) -> None:
        if now < self._next:
            self._suppressed += 1
            return
        if self._suppressed:
            msg += " (%d similar not logged in the last %.0f s)"
            args += (self._suppressed, self._interval)
        self._log.warning(msg, *args)
        self._suppressed = 0
        self._next = now + self._interval


class DataPath:
    """ThPos/JointVel samples -> Th, JointGripVel, GripperStatus, around the gripper logic.

    The buffers (``th``, ``joint_grip_vel``, ``status``) are allocated once per layout
    and updated in place each cycle; the component's port data objects hold the same
    lists. Times are seconds on one monotonic clock, passed in by the caller.
    """

    def __init__(self, logic: gl.GripperLogic, settings: Settings):
        self.logic = logic
        self.dropped = {"ThPos": 0, "JointVel": 0}
        self._warn = {"ThPos": RateLimitedWarning(log), "JointVel": RateLimitedWarning(log)}
        self.settings = settings
        self.layout(settings.jointnum, settings.unit)
        self.reset(0.0)

    def layout(self, jointnum: int, unit: rh.LengthUnit) -> None:
        """(Re)allocate the buffers for ``jointnum`` joints; lengths in ``unit`` on the ports."""
        self.jointnum = jointnum
        self.unit = unit
        self._per_metre = unit.per_metre
        self.th = [0.0] * jointnum
        self.joint_grip_vel = [0.0] * (jointnum + 1)
        self.status = [float(gl.ERROR), float(gl.Condition.UNKNOWN), UNKNOWN_WIDTH, 0.0, 0.0]
        self._jointvel = [0.0] * jointnum

    def reset(self, now: float) -> None:
        """Forget the inputs (at activation): no width yet, joint velocities stale, zeros out."""
        self.width = None
        self._jointvel_time = -math.inf
        self._jointvel_fresh = False
        self._mode_seen = self._cond_seen = None
        self._next_status = now
        self.stop_output()

    def take_thpos(self, values, now: float) -> bool:
        """A ThPos sample: copy its angles to ``th`` and its width (m) to ``width``.

        Returns False, counting and (rate-limited) warning, for a wrong length, a value
        that is not finite or one beyond rh_hardware's plausible bounds (an angle, the
        width); nothing of a dropped sample is used.
        """
        n = self.jointnum
        if not self._valid("ThPos", values, n + 1, now, "%d joint angles + width" % n):
            return False
        th = self.th
        for i in range(n):
            th[i] = values[i]
        self.width = values[n] / self._per_metre
        return True

    def take_jointvel(self, values, now: float) -> bool:
        """A JointVel sample; it stays in use until ``jointvel_timeout`` after ``now``."""
        n = self.jointnum
        if not self._valid("JointVel", values, n, now, "%d joint velocities" % n):
            return False
        self._jointvel[:] = values
        self._jointvel_time = now
        return True

    def _valid(self, port: str, values, length: int, now: float, what: str) -> bool:
        if len(values) == length and self._within_bounds(port, values):
            return True
        if len(values) != length:
            problem = "%d values, expected %d (%s)" % (len(values), length, what)
        else:
            try:
                rh.check_finite(values, port)
                self._check_plausible(port, values)
                problem = "a value outside the plausible bounds"  # the same bounds as above
            except rh.PortDataError as err:
                problem = str(err)
        self.dropped[port] += 1
        self._warn[port](now, "%s: dropped a sample: %s; %d dropped since start",
                         port, problem, self.dropped[port])
        return False

    def _within_bounds(self, port: str, values) -> bool:
        """The 1 kHz path: one comparison per value, no exception. NaN and infinities fail
        the comparisons, so this accepts exactly what check_finite and _check_plausible
        accept; they run only for a sample that fails, to say what is wrong."""
        try:
            if port == "ThPos":
                n = self.jointnum
                margin = rh.PLAUSIBLE_WIDTH_MARGIN_M
                if not -margin <= values[n] / self._per_metre <= rh.GRIPPER_MAX_WIDTH_M + margin:
                    return False
                bound = rh.PLAUSIBLE_ANGLE_RAD
                values = values[:n]
            else:
                bound = rh.PLAUSIBLE_JOINT_SPEED_RAD_S
            for value in values:
                if not -bound <= value <= bound:
                    return False
            return True
        except TypeError:           # not a number: the detailed check names it
            return False

    def _check_plausible(self, port: str, values) -> None:
        """PortDataError for finite values that no working unit or RMRC sends."""
        n = self.jointnum
        if port == "ThPos":
            rh.check_magnitude(values, port, rh.PLAUSIBLE_ANGLE_RAD, n)
            rh.check_width(values[n] / self._per_metre, port, n)
        else:
            rh.check_magnitude(values, port, rh.PLAUSIBLE_JOINT_SPEED_RAD_S)

    def step(self, now: float, dt: float, width: float | None) -> None:
        """One cycle: run the logic on ``width`` (None: no new one) and fill joint_grip_vel."""
        n = self.jointnum
        out = self.joint_grip_vel
        fresh = now - self._jointvel_time <= self.settings.jointvel_timeout
        if fresh:
            out[:n] = self._jointvel
        if fresh != self._jointvel_fresh:
            self._jointvel_fresh = fresh
            if fresh:
                log.info("JointVel: receiving joint velocities")
            else:
                for i in range(n):
                    out[i] = 0.0
                log.warning("JointVel: none for %.3f s (stale RMRC?): joint velocities are "
                            "sent as 0 until new ones arrive", self.settings.jointvel_timeout)
        out[n] = self.logic.step(width, dt) * self._per_metre

    def stop_output(self) -> None:
        """All-zero JointGripVel (activation, deactivation, abort, error)."""
        out = self.joint_grip_vel
        for i in range(len(out)):
            out[i] = 0.0

    def status_due(self, now: float) -> bool:
        """Whether GripperStatus is to be written now (a change of mode or condition, or
        the periodic tick); if so ``status`` holds the new values."""
        logic = self.logic
        mode = logic.get_mode()
        cond = logic.get_cond()
        changed = mode != self._mode_seen or cond != self._cond_seen
        if not changed and now < self._next_status:
            return False
        self._mode_seen, self._cond_seen = mode, cond
        self._next_status = now + self.settings.status_period
        self.fill_status()
        if changed:
            self._log_change()
        return True

    def fill_status(self) -> None:
        """Status values as the service would answer (mode/condition -1 while not active)."""
        s = self.logic.status()
        per_metre = self._per_metre
        enabled = self.logic.enabled
        self.status[0] = float(s.mode) if enabled else float(gl.ERROR)
        self.status[1] = float(s.condition) if enabled else float(gl.ERROR)
        self.status[2] = s.width * per_metre if math.isfinite(s.width) else UNKNOWN_WIDTH
        self.status[3] = s.held_width * per_metre
        self.status[4] = float(s.reason)

    def _log_change(self) -> None:
        mode, cond, width, held, reason = self.status
        log.info("gripper: mode %s, condition %s, width %s, reason %s%s",
                 _name(gl.Mode, mode), _name(gl.Condition, cond),
                 "unknown" if width == UNKNOWN_WIDTH else "%.4g %s" % (width, self.unit.value),
                 _name(gl.Reason, reason),
                 ", holding an object at %.4g %s" % (held, self.unit.value) if held else "")


def _name(enum_type, value: float) -> str:
    """A code's name for log lines; -1 where the enum has none means "not active"."""
    try:
        return enum_type(int(value)).name
    except ValueError:
        return "NOT_ACTIVE" if int(value) == gl.ERROR else str(value)


# --- the service -----------------------------------------------------------------------

class ComToolCtrl(_GlobalIDL__POA.com_tool_ctrl):
    """The com_tool_ctrl servant: each operation asks the component and returns its code.

    Exceptions stop here (logged once with their traceback): commands answer
    INTERNAL_ERROR (4), queries -1, as the spec's "abnormal end".
    """

    def __init__(self, component: "RH_HandCtrlWrapper"):
        self._component = component

    def _call(self, what: str, failure: int) -> int:
        try:
            return int(self._component.service(what))
        except Exception:
            log.exception("com_tool_ctrl.%s failed", what)
            return failure

    def gripper_open(self):
        return self._call("open", gl.Result.INTERNAL_ERROR)

    def gripper_close(self):
        return self._call("close", gl.Result.INTERNAL_ERROR)

    def gripper_stop(self):
        return self._call("stop", gl.Result.INTERNAL_ERROR)

    def get_cond(self):
        return self._call("cond", gl.ERROR)

    def get_mode(self):
        return self._call("mode", gl.ERROR)


# --- the component ---------------------------------------------------------------------

def _timed(length: int):
    return RTC.TimedDoubleSeq(RTC.Time(0, 0), [0.0] * length)


class RH_HandCtrlWrapper(OpenRTM_aist.DataFlowComponentBase):
    """The component: ports, service and configuration around DataPath; glue only."""

    def __init__(self, manager):
        OpenRTM_aist.DataFlowComponentBase.__init__(self, manager)
        self._holders = [[p.default] for p in PARAMETERS]  # bound variables, as strings
        self._seen = [p.default for p in PARAMETERS]        # their values last looked at
        self._in_force = dict(DEFAULT_RAW)   # the strings of the configuration in force
        self._refused = {}                   # name -> string refused (logged once)
        self._pending = {}                   # layout parameter -> string for next activation
        self._activated_once = False
        self._settings = parse_settings(DEFAULT_RAW)
        self._logic = gl.GripperLogic(self._settings.gripper)
        self._path = DataPath(self._logic, self._settings)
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
        self._service_port = OpenRTM_aist.CorbaPort(SERVICE_PORT)
        self._service = ComToolCtrl(self)
        self._outputs_live = False
        self._last_time = 0.0

    # lifecycle ------------------------------------------------------------------------

    def onInitialize(self):
        for p, holder in zip(PARAMETERS, self._holders):
            self.bindParameter(p.name, holder, p.default)
        self.addInPort("JointVel", self._jointvel_in)
        self.addInPort("ThPos", self._thpos_in)
        self.addOutPort("Th", self._th_out)
        self.addOutPort("JointGripVel", self._jgv_out)
        self.addOutPort("GripperStatus", self._status_out)
        self._service_port.registerProvider(SERVICE_INSTANCE, SERVICE_TYPE, self._service)
        self.addPort(self._service_port)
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
        self._pending.clear()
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
            if width is not None:
                self._th_out.write()
            port = self._jointvel_in
            reads = 0
            while reads < MAX_READS_PER_CYCLE and port.isNew():
                reads += 1
                path.take_jointvel(port.read().data, now)
            path.step(now, dt, width)
            OpenRTM_aist.setTimestamp(self._d_jgv)
            self._jgv_out.write()
            if path.status_due(now):
                OpenRTM_aist.setTimestamp(self._d_status)
                self._status_out.write()
        except Exception:
            log.exception("execution cycle failed; stopping the outputs")
            self._stop_outputs("internal error")
            return RTC.RTC_ERROR
        return RTC.RTC_OK

    def onConfigurationValue(self, name, value_str):
        """rtmlite's validator hook (OpenRTM never calls it): refuse a value that does not
        parse or check, so that rtconf reports it at once. Checks between parameters are
        left to the apply point, where the other new values of the same set are known."""
        if name not in _BY_NAME:
            return None
        try:
            parse_value(name, value_str)
        except SettingsError as err:
            return str(err)
        return None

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
            self._jgv_out.write()
            self._path.fill_status()
            OpenRTM_aist.setTimestamp(self._d_status)
            self._status_out.write()
        except Exception:
            log.exception("could not write the stop outputs")
        log.info("%s: gripper stopped, zero velocity sent", why)

    def _take_configuration(self, activation: bool) -> bool:
        """Take the bound configuration: every value that parses and checks, with the
        value in force kept for each one that does not (logged once per refused value).

        The layout parameters (jointnum, length_unit) are taken only at activation; the
        first activation fails without a valid layout. Returns False only then.
        """
        raw = {name: str(holder[0]) for name, holder in zip(PARAMETER_NAMES, self._holders)}
        self._seen = [holder[0] for holder in self._holders]
        in_force = self._in_force
        candidate = dict(raw)
        for name in LAYOUT_PARAMS:
            if not activation:
                if raw[name] != in_force[name] and self._pending.get(name) != raw[name]:
                    log.info("%s=%s will apply at the next activation", name, raw[name])
                self._pending[name] = raw[name]
                candidate[name] = in_force[name]
            elif not self._activated_once:
                try:
                    parse_value(name, raw[name])
                except SettingsError as err:
                    log.error("cannot activate: %s", err)
                    return False
        while True:
            try:
                settings = parse_settings(candidate)
                break
            except SettingsError as err:
                changed = [n for n in PARAMETER_NAMES if candidate[n] != in_force[n]]
                culprits = [err.name] if err.name in changed else changed
                for name in culprits:
                    if self._refused.get(name) != raw[name]:
                        log.error("configuration refused, %s=%s stays in force: %s",
                                  name, in_force[name], err)
                    self._refused[name] = raw[name]
                    candidate[name] = in_force[name]
        for name in PARAMETER_NAMES:
            if candidate[name] == raw[name]:
                self._refused.pop(name, None)
        if candidate != in_force:
            if not activation:
                log.info("configuration applied: %s", ", ".join(
                    "%s=%s" % (n, candidate[n]) for n in PARAMETER_NAMES
                    if candidate[n] != in_force[n]))
            self._in_force = candidate
            self._settings = settings
            self._path.settings = settings
            self._logic.configure(settings.gripper)
        self._activated_once = True
        return True

    def _update_live_configuration(self) -> None:
        """Each cycle: take configuration changes the runtime applied since the last one."""
        seen = self._seen
        for index, holder in enumerate(self._holders):
            if holder[0] != seen[index]:
                self._take_configuration(activation=False)
                return

    def service(self, what: str) -> int:
        """A com_tool_ctrl operation (ORB thread): the logic's code, or the component's."""
        logic = self._logic
        if what == "cond":
            return logic.get_cond()
        if what == "mode":
            return logic.get_mode()
        result = {"open": logic.open, "close": logic.close, "stop": logic.stop}[what]()
        log.info("gripper_%s -> %d (%s)", what, result, gl.Result(result).name)
        return result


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
    manager = OpenRTM_aist.Manager.init(list(sys.argv if argv is None else argv))
    if not logging.getLogger().handlers:   # OpenRTM-aist-Python leaves Python logging alone
        logging.basicConfig(level=logging.INFO,
                            format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    manager.setModuleInitProc(MyModuleInit)
    manager.activateManager()
    manager.runManager()
    return 0


if __name__ == "__main__":
    sys.exit(main())
