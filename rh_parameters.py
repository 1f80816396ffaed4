"""RH_HandCtrlWrapper's configuration: one table, :data:`PARAMETERS`, and what is derived
from it.

The OpenRTM spec list (:func:`spec_list`), the committed ``RH_HandCtrlWrapper.conf``
(:func:`conf_text`) and the README's table (:func:`markdown_table`) are generated from the
table (``python docs/gen_params.py``). Every parameter is bound as a string and parsed
here, so that a value that does not parse or check is refused with the reason and the
previous valid value stays in force, on OpenRTM as on rtmlite. No CORBA here.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import gripper_logic as gl
import rh_hardware as rh

MAX_SECONDS = 3600.0
"""The longest time any time parameter may give: an hour. Beyond it a value is a typo, and
a time that large would keep a motion or a stale RMRC going for good."""
EC_RATE_HZ = 1000.0
"""The execution context rate the component is run at: ``exec_cxt.periodic.rate`` of the
committed rtc.conf (a test keeps the two equal). GripperStatus is written at most once a
cycle, so a ``status_rate`` above it would mean nothing."""
SPEED_LIMIT_CEILING_M_S = 1.0
"""The highest gripper speed limit a configuration may give another unit: 20 times the RH
unit's. Beyond it a value is a mistake (e.g. a length in mm with ``length_unit`` m)."""


def _real(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError("must be finite")
    return value


def _ranged(zero_allowed: bool, upper: float | None = None,
            why: str = "") -> Callable[[str], float]:
    """A parser of a finite number > 0 (>= 0 when ``zero_allowed``), at most ``upper``."""
    def parse(text: str) -> float:
        value = _real(text)
        if zero_allowed and value < 0.0:
            raise ValueError("must be >= 0")
        if not zero_allowed and value <= 0.0:
            raise ValueError("must be > 0")
        if upper is not None and value > upper:
            raise ValueError("must be <= %g %s" % (upper, why))
        return value
    return parse


_positive = _ranged(False)
_non_negative = _ranged(True)
_seconds = _ranged(False, MAX_SECONDS, "s (an hour)")
_seconds_or_zero = _ranged(True, MAX_SECONDS, "s (an hour)")
_status_rate = _ranged(False, EC_RATE_HZ, "Hz (the execution context's rate)")


def _jointnum(text: str) -> int:
    value = int(text)
    if value < 1:
        raise ValueError("must be >= 1")
    if value > rh.MAX_JOINTNUM:
        raise ValueError("must be <= %d" % rh.MAX_JOINTNUM)
    return value


def _unit(text: str) -> rh.LengthUnit:
    return rh.LengthUnit.parse(text)


OPTIONAL_INTERFACES = ("gripper", "mci")
"""What ``interfaces`` may list: RTC::Gripper (+ GripperState), JARA's MCI (Middle and
Common)."""


def _interfaces(text: str) -> frozenset[str]:
    """A comma list of OPTIONAL_INTERFACES; "none" (or nothing) for the spec's ports only."""
    names = [name.strip() for name in text.split(",") if name.strip()]
    if names == ["none"]:
        return frozenset()
    unknown = [name for name in names if name not in OPTIONAL_INTERFACES]
    if unknown:
        raise ValueError("unknown interface %s; expected a comma list of %s, or none"
                         % (", ".join(unknown), ", ".join(OPTIONAL_INTERFACES)))
    return frozenset(names)


@dataclasses.dataclass(frozen=True)
class Param:
    """One configuration parameter: how it is named, typed, defaulted, checked, documented.

    ``parse`` turns the configuration string into the value or raises ValueError (the
    bounds of ``check``); the bounds that depend on other parameters or on the unit
    (``limits``) are checked by :func:`parse_settings` and the gripper logic
    (:meth:`gripper_logic.GripperConfig.validated`). ``applies`` is "live" (taken at the
    end of the cycle in which it is set), "activation" (taken at the next activation) or
    "init" (taken once, when the component is created: it decides the ports).
    """

    name: str
    type: str            # the OpenRTM __type__: double, int, string
    default: str
    unit: str
    check: str           # RTSystemEditor's __constraints__ syntax
    limits: str          # bounds that depend on other parameters or the unit
    applies: str
    parse: Callable[[str], object]
    doc: str
    field: str | None = None  # the GripperConfig field it sets, if any
    widget: str = "text"


def _logic_default(field: str) -> str:
    """The gripper logic's own default, so no default is written twice."""
    return repr(getattr(gl.GripperConfig(), field))


_STROKE = "<= the stroke (%g m)" % rh.GRIPPER_MAX_WIDTH_M
_WITHIN_AN_HOUR = "0<x<=%g" % MAX_SECONDS
_ZERO_OR_WITHIN_AN_HOUR = "0<=x<=%g" % MAX_SECONDS
PARAMETERS: tuple[Param, ...] = (
    Param("max_width", "double", _logic_default("max_width"), "length", "0<x", _STROKE,
          "live", _positive, "maximum opening width", "max_width"),
    Param("grip_vel", "double", _logic_default("grip_vel"), "length/s", "0<x",
          "<= speed_limit; >= 2 * stall_distance / stall_time", "live", _positive,
          "open/close velocity", "grip_vel"),
    Param("jointnum", "int", "6", "-", "1<=x<=%d" % rh.MAX_JOINTNUM, "-", "activation",
          _jointnum, "number of arm joints; sets the port lengths", widget="spin"),
    Param("length_unit", "string", "m", "-", "(m,mm)", "-", "activation", _unit,
          "unit of the width on ThPos, the gripper velocity on JointGripVel, GripperStatus "
          "and every length parameter here", widget="radio"),
    Param("tolerance", "double", _logic_default("tolerance"), "length", "0<x",
          "< max_width / 2; " + _STROKE, "live", _positive,
          "band around 0 and max_width taken as closed / open", "tolerance"),
    Param("stall_distance", "double", _logic_default("stall_distance"), "length", "0<x",
          _STROKE + "; <= grip_vel * stall_time / 2", "live", _positive,
          "less progress than this within stall_time is a stall (closing: object grasped; "
          "opening: obstruction)", "stall_distance"),
    Param("stall_time", "double", _logic_default("stall_time"), "s", _WITHIN_AN_HOUR,
          "-", "live", _seconds, "window of the stall detection", "stall_time"),
    Param("motion_timeout", "double", _logic_default("motion_timeout"), "s",
          _ZERO_OR_WITHIN_AN_HOUR,
          "0 or >= a full stroke's time (max_width / grip_vel)", "live", _seconds_or_zero,
          "longest motion; 0 = a full stroke's time * 1.5 + 1 s", "motion_timeout"),
    Param("hold_vel", "double", _logic_default("hold_vel"), "length/s", "0<=x",
          "<= grip_vel; <= speed_limit", "live", _non_negative,
          "closing velocity kept after a grasp (0 = none)", "hold_vel"),
    Param("width_timeout", "double", _logic_default("width_timeout"), "s", _WITHIN_AN_HOUR,
          "-", "live", _seconds, "a motion stops when no valid ThPos came for this long",
          "width_timeout"),
    Param("jointvel_timeout", "double", "0.1", "s", _WITHIN_AN_HOUR, "-", "live", _seconds,
          "joint velocities older than this (a stale RMRC) are sent as zeros"),
    Param("status_rate", "double", "10.0", "Hz", "0<x<=%g" % EC_RATE_HZ, "-", "live",
          _status_rate, "rate of the periodic GripperStatus write (changes are written at "
          "once); at most the execution context's rate"),
    Param("speed_limit", "double", "0", "length/s", "0<=x",
          "<= %g m/s" % SPEED_LIMIT_CEILING_M_S, "activation", _non_negative,
          "the gripper's speed limit, which grip_vel and hold_vel may not exceed (a "
          "description of the unit); 0 = the RH unit's, %g m/s (an assumption: the spec "
          "gives none)" % rh.GRIPPER_SPEED_LIMIT_M_S),
    Param("interfaces", "string", ",".join(OPTIONAL_INTERFACES), "-",
          "(%s)" % ",".join(OPTIONAL_INTERFACES), "-", "init", _interfaces,
          "interfaces offered beside the spec's: gripper (RTC::Gripper port Gripper, "
          "OutPort GripperState), mci (JARA MCI ports ManipulatorCommonInterface_Middle and "
          "_Common); "
          "none for neither", widget="checkbox"),
)
PARAMETER_NAMES = tuple(p.name for p in PARAMETERS)
_BY_NAME = {p.name: p for p in PARAMETERS}
LENGTH_UNIT_PARAMS = tuple(p.name for p in PARAMETERS if p.unit.startswith("length"))
ACTIVATION_PARAMS = tuple(p.name for p in PARAMETERS if p.applies == "activation")
INIT_PARAMS = tuple(p.name for p in PARAMETERS if p.applies == "init")


def spec_list(profile: list[str]) -> list[str]:
    """The OpenRTM component spec: the component's profile keys (``profile``), then the
    defaults and RTSystemEditor's metadata of every parameter."""
    spec = list(profile)
    for p in PARAMETERS:
        spec += ["conf.default." + p.name, p.default]
    for p in PARAMETERS:
        spec += ["conf.__widget__." + p.name, p.widget,
                 "conf.__type__." + p.name, p.type,
                 "conf.__constraints__." + p.name, p.check]
    spec.append("")
    return spec



def conf_text() -> str:
    """The committed RH_HandCtrlWrapper.conf: every parameter with its default."""
    lines = ["# RH_HandCtrlWrapper.conf -- generated from PARAMETERS in rh_parameters.py",
             "# by `python docs/gen_params.py`; OpenRTM keys, read by rtcd and rtmlite alike.",
             "configuration.active_config: default"]
    for p in PARAMETERS:
        lines.append("# %s [%s] %s%s; %s; applies: %s" % (
            p.name, p.unit, p.check, "" if p.limits == "-" else "; " + p.limits, p.doc,
            p.applies))
        lines.append("conf.default.%s: %s" % (p.name, p.default))
    return "\n".join(lines) + "\n"


def markdown_table() -> str:
    """The README's configuration table."""
    rows = ["| name | type | default | unit | check | also bounded by | applies | meaning |",
            "|---|---|---|---|---|---|---|---|"]
    for p in PARAMETERS:
        rows.append("| `%s` | %s | `%s` | %s | `%s` | %s | %s | %s |" % (
            p.name, p.type, p.default, p.unit, p.check, p.limits, p.applies, p.doc))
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
    speed_limit: float
    """The gripper's speed limit in force [m/s]: grip_vel and hold_vel are at most this."""
    interfaces: frozenset[str] = frozenset(OPTIONAL_INTERFACES)
    """The optional interfaces offered (OPTIONAL_INTERFACES); taken at creation only."""


def _number(values: dict[str, object], name: str) -> float:
    """A parsed numeric parameter (the table's parsers give int or float for these)."""
    value = values[name]
    assert isinstance(value, (int, float)), (name, value)
    return value


def _length_unit(value: object) -> rh.LengthUnit:
    """A parsed length_unit (the table parses it with LengthUnit.parse)."""
    assert isinstance(value, rh.LengthUnit), value
    return value


def _speed_limit(values: dict[str, object], unit: rh.LengthUnit) -> float:
    """The speed limit [m/s] the values give, or SettingsError naming the parameter over
    it (speed_limit over its ceiling; grip_vel, hold_vel over the limit)."""
    given = unit.to_metres(_number(values, "speed_limit"))
    if given > SPEED_LIMIT_CEILING_M_S:
        raise SettingsError("speed_limit", "%s is above the ceiling of %s" % (
            _speed(given, unit), _speed(SPEED_LIMIT_CEILING_M_S, unit)))
    limit = given or rh.GRIPPER_SPEED_LIMIT_M_S
    for name in ("grip_vel", "hold_vel"):
        if unit.to_metres(_number(values, name)) > limit:
            raise SettingsError(name, "%s is above the gripper speed limit of %s "
                                      "(speed_limit%s)" % (
                                          _speed(unit.to_metres(_number(values, name)), unit),
                                          _speed(limit, unit),
                                          "" if given else ": 0, the RH unit's"))
    return limit


def _check_within_stroke(values: dict[str, object], unit: rh.LengthUnit) -> None:
    for name in ("tolerance", "stall_distance"):
        if unit.to_metres(_number(values, name)) > rh.GRIPPER_MAX_WIDTH_M:
            raise SettingsError(name, "%g %s is beyond the stroke of %g %s" % (
                _number(values, name), unit.value, unit.from_metres(rh.GRIPPER_MAX_WIDTH_M),
                unit.value))


def _speed(metres_per_second: float, unit: rh.LengthUnit) -> str:
    return "%g %s/s" % (unit.from_metres(metres_per_second), unit.value)


def parse_settings(raw: dict[str, str]) -> Settings:
    """Configuration strings -> Settings, or SettingsError naming the first bad parameter
    (for a bound set by the unit, the parameter over it; for a conflict between
    parameters, the one the gripper logic names)."""
    values = {name: parse_value(name, raw[name]) for name in PARAMETER_NAMES}
    unit = _length_unit(values["length_unit"])
    speed_limit = _speed_limit(values, unit)
    _check_within_stroke(values, unit)
    fields: dict[str, float] = {}
    for p in PARAMETERS:
        if p.field:
            value = _number(values, p.name)
            fields[p.field] = unit.to_metres(value) if p.name in LENGTH_UNIT_PARAMS else value
    try:
        gripper = gl.GripperConfig(max_width_limit=rh.GRIPPER_MAX_WIDTH_M, **fields).validated()
    except gl.ConfigError as err:
        name = next((p.name for p in PARAMETERS if p.field == err.field), err.field)
        problem = str(err)
        if problem.startswith(err.field + ": "):     # ConfigError names its field first
            problem = problem[len(err.field) + 2:]
        raise SettingsError(name, problem) from None
    jointnum, interfaces = values["jointnum"], values["interfaces"]
    assert isinstance(jointnum, int) and isinstance(interfaces, frozenset), values
    return Settings(jointnum, unit, gripper, _number(values, "jointvel_timeout"),
                    1.0 / _number(values, "status_rate"), speed_limit, interfaces)


def in_unit(raw: dict[str, str], unit: rh.LengthUnit) -> dict[str, str]:
    """``raw`` (valid strings) with ``length_unit`` = ``unit`` and every length converted
    to it: the same configuration, as a set that changes the unit would give it."""
    current = _length_unit(parse_value("length_unit", raw["length_unit"]))
    factor = unit.per_metre / current.per_metre
    converted = dict(raw, length_unit=unit.value)
    for name in LENGTH_UNIT_PARAMS:
        converted[name] = repr(float(raw[name]) * factor)
    return converted


def refusal(name: str, text: str, context: dict[str, str]) -> str | None:
    """Why ``name`` = ``text`` is refused among the other values of ``context`` (the
    configuration it would join), or None: a value that does not parse, or one that a
    bound or conflict of :func:`parse_settings` names. A conflict that names another
    parameter is left to the point where the whole configuration is taken."""
    try:
        parse_value(name, text)
        parse_settings(dict(context, **{name: text}))
    except SettingsError as err:
        if err.name == name:
            return str(err)
    return None


DEFAULT_RAW = {p.name: p.default for p in PARAMETERS}
