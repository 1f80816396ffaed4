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
from collections.abc import Callable, Mapping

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


@dataclasses.dataclass(frozen=True)
class Range:
    """The rule of a number: finite, above ``lower`` (or at it, when ``lower_included``),
    at most ``upper`` when given (``why`` follows its value in a refusal: what it is), a
    whole number when ``integer``. Called with the configuration string: the value, or
    ValueError naming the bound it breaks."""

    lower: float = 0.0
    lower_included: bool = False
    upper: float | None = None
    why: str = ""
    integer: bool = False

    @property
    def constraint(self) -> str:
        """The bounds in RTSystemEditor's ``__constraints__`` syntax, e.g. ``0<x<=3600``."""
        text = "%g%sx" % (self.lower, "<=" if self.lower_included else "<")
        return text if self.upper is None else "%s<=%g" % (text, self.upper)

    def __call__(self, text: str) -> float:
        value = int(text) if self.integer else _real(text)
        if self.lower_included and value < self.lower:
            raise ValueError("must be >= %g" % self.lower)
        if not self.lower_included and value <= self.lower:
            raise ValueError("must be > %g" % self.lower)
        if self.upper is not None and value > self.upper:
            raise ValueError(("must be <= %g " % self.upper + self.why).rstrip())
        return value


@dataclasses.dataclass(frozen=True)
class Choice:
    """The rule of a word: one of ``options``, made into the value by ``convert``; or, when
    ``many``, a comma list of them (a frozenset; "none" or nothing for none). A refusal
    calls the word ``what``."""

    what: str
    options: tuple[str, ...]
    many: bool = False
    convert: Callable[[str], object] = str

    @property
    def constraint(self) -> str:
        """The options in RTSystemEditor's ``__constraints__`` syntax, e.g. ``(m,mm)``."""
        return "(%s)" % ",".join(self.options)

    def __call__(self, text: str) -> object:
        if not self.many:
            if text not in self.options:
                raise ValueError("unknown %s %r; expected %s" % (
                    self.what, text, " or ".join(repr(o) for o in self.options)))
            return self.convert(text)
        names = [name.strip() for name in text.split(",") if name.strip()]
        if names == ["none"]:
            return frozenset()
        unknown = [name for name in names if name not in self.options]
        if unknown:
            raise ValueError("unknown %s %s; expected a comma list of %s, or none" % (
                self.what, ", ".join(unknown), ", ".join(self.options)))
        return frozenset(names)


_positive = Range()
_non_negative = Range(lower_included=True)
_seconds = Range(upper=MAX_SECONDS, why="s (an hour)")
_seconds_or_zero = Range(lower_included=True, upper=MAX_SECONDS, why="s (an hour)")
_status_rate = Range(upper=EC_RATE_HZ, why="Hz (the execution context's rate)")
_jointnum = Range(lower=1, lower_included=True, upper=rh.MAX_JOINTNUM, integer=True)
_unit = Choice("length unit", tuple(u.value for u in rh.LengthUnit), convert=rh.LengthUnit)

OPTIONAL_INTERFACES = ("gripper", "mci")
"""What ``interfaces`` may list: RTC::Gripper (+ GripperState), JARA's MCI (Middle and
Common)."""
_interfaces = Choice("interface", OPTIONAL_INTERFACES, many=True)


@dataclasses.dataclass(frozen=True)
class Given:
    """What the bounds between parameters (:data:`RULES`) read: the parsed values of a
    configuration and its length unit."""

    values: Mapping[str, object]
    unit: rh.LengthUnit

    def number(self, name: str) -> float:
        """A parsed numeric parameter (the table's parsers give int or float for these)."""
        value = self.values[name]
        assert isinstance(value, (int, float)), (name, value)
        return value

    def metres(self, name: str) -> float:
        """A length or speed parameter in metres (per second)."""
        return self.unit.to_metres(self.number(name))

    @property
    def speed_limit(self) -> float:
        """The speed limit in force [m/s]: speed_limit's, or the RH unit's for 0."""
        return self.metres("speed_limit") or rh.GRIPPER_SPEED_LIMIT_M_S

    def speed(self, metres_per_second: float) -> str:
        return "%g %s/s" % (self.unit.from_metres(metres_per_second), self.unit.value)


_STROKE = "the stroke (%g m)" % rh.GRIPPER_MAX_WIDTH_M
_LOGIC_TERMS = {"max_width_limit": _STROKE}
"""How the gripper logic's rules read in parameter terms: its max_width_limit is the
stroke (what :func:`parse_settings` gives it)."""


def _within_speed_limit(name: str) -> gl.Rule[Given]:
    return gl.Rule(
        name, {name: "<= speed_limit"},
        lambda g: g.metres(name) <= g.speed_limit,
        lambda g: "%s is above the gripper speed limit of %s (speed_limit%s)" % (
            g.speed(g.metres(name)), g.speed(g.speed_limit),
            "" if g.number("speed_limit") else ": 0, the RH unit's"))


def _within_stroke(name: str) -> gl.Rule[Given]:
    return gl.Rule(
        name, {name: "<= " + _STROKE},
        lambda g: g.metres(name) <= rh.GRIPPER_MAX_WIDTH_M,
        lambda g: "%g %s is beyond the stroke of %g %s" % (
            g.number(name), g.unit.value, g.unit.from_metres(rh.GRIPPER_MAX_WIDTH_M),
            g.unit.value))


RULES: tuple[gl.Rule[Given], ...] = (
    gl.Rule("speed_limit", {"speed_limit": "<= %g m/s" % SPEED_LIMIT_CEILING_M_S},
            lambda g: g.metres("speed_limit") <= SPEED_LIMIT_CEILING_M_S,
            lambda g: "%s is above the ceiling of %s" % (
                g.speed(g.metres("speed_limit")), g.speed(SPEED_LIMIT_CEILING_M_S))),
    _within_speed_limit("grip_vel"),
    _within_speed_limit("hold_vel"),
    _within_stroke("tolerance"),
    _within_stroke("stall_distance"),
)
"""The bounds that depend on the unit, checked in this order before the gripper logic's
own (:data:`gripper_logic.RULES`): the first one broken is the one named."""


@dataclasses.dataclass(frozen=True)
class Param:
    """One configuration parameter: how it is named, typed, defaulted, checked, documented.

    ``rule`` (a :class:`Range` or :class:`Choice`) turns the configuration string into the
    value or raises ValueError, and describes itself as ``check``; the bounds that depend
    on other parameters or on the unit (:data:`RULES`, :data:`gripper_logic.RULES`) are
    checked by :func:`parse_settings` and describe themselves as ``limits``. ``applies`` is
    "live" (taken at the end of the cycle in which it is set), "activation" (taken at the
    next activation) or "init" (taken once, when the component is created: it decides the
    ports).
    """

    name: str
    type: str            # the OpenRTM __type__: double, int, string
    default: str
    unit: str
    applies: str
    rule: Range | Choice
    doc: str
    field: str | None = None  # the GripperConfig field it sets, if any
    widget: str = "text"

    def parse(self, text: str) -> object:
        """The configuration string -> the value, or ValueError (the bounds of ``check``)."""
        return self.rule(text)

    @property
    def check(self) -> str:
        """The rule's bounds in RTSystemEditor's ``__constraints__`` syntax."""
        return self.rule.constraint

    @property
    def limits(self) -> str:
        """The bounds that depend on other parameters or on the unit, as the rules that
        check them read them; "-" for none."""
        texts = [rule.reads[self.name] for rule in RULES if self.name in rule.reads]
        field = self.field or ""
        for rule in gl.RULES:
            if field in rule.reads:
                text = rule.reads[field]
                for term, meaning in _LOGIC_TERMS.items():
                    text = text.replace(term, meaning)
                texts.append(text)
        return "; ".join(texts) or "-"


def _logic_default(field: str) -> str:
    """The gripper logic's own default, so no default is written twice."""
    return repr(getattr(gl.GripperConfig(), field))


PARAMETERS: tuple[Param, ...] = (
    Param("max_width", "double", _logic_default("max_width"), "length", "live", _positive,
          "maximum opening width", "max_width"),
    Param("grip_vel", "double", _logic_default("grip_vel"), "length/s", "live", _positive,
          "open/close velocity", "grip_vel"),
    Param("jointnum", "int", "6", "-", "activation", _jointnum,
          "number of arm joints; sets the port lengths", widget="spin"),
    Param("length_unit", "string", "m", "-", "activation", _unit,
          "unit of the width on ThPos, the gripper velocity on JointGripVel, GripperStatus "
          "and every length parameter here", widget="radio"),
    Param("tolerance", "double", _logic_default("tolerance"), "length", "live", _positive,
          "band around 0 and max_width taken as closed / open", "tolerance"),
    Param("stall_distance", "double", _logic_default("stall_distance"), "length", "live",
          _positive, "less progress than this within stall_time is a stall (closing: object "
          "grasped; opening: obstruction)", "stall_distance"),
    Param("stall_time", "double", _logic_default("stall_time"), "s", "live", _seconds,
          "window of the stall detection", "stall_time"),
    Param("motion_timeout", "double", _logic_default("motion_timeout"), "s", "live",
          _seconds_or_zero, "longest motion; 0 = a full stroke's time * 1.5 + 1 s",
          "motion_timeout"),
    Param("hold_vel", "double", _logic_default("hold_vel"), "length/s", "live", _non_negative,
          "closing velocity kept after a grasp (0 = none)", "hold_vel"),
    Param("width_timeout", "double", _logic_default("width_timeout"), "s", "live", _seconds,
          "a motion stops when no valid ThPos came for this long", "width_timeout"),
    Param("jointvel_timeout", "double", "0.1", "s", "live", _seconds,
          "joint velocities older than this (a stale RMRC) are sent as zeros"),
    Param("status_rate", "double", "10.0", "Hz", "live", _status_rate,
          "rate of the periodic GripperStatus write (changes are written at once); at most "
          "the execution context's rate"),
    Param("speed_limit", "double", "0", "length/s", "activation", _non_negative,
          "the gripper's speed limit, which grip_vel and hold_vel may not exceed (a "
          "description of the unit); 0 = the RH unit's, %g m/s (an assumption: the spec "
          "gives none)" % rh.GRIPPER_SPEED_LIMIT_M_S),
    Param("interfaces", "string", ",".join(OPTIONAL_INTERFACES), "-", "init", _interfaces,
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


def _length_unit(value: object) -> rh.LengthUnit:
    """A parsed length_unit (the table parses it into a LengthUnit)."""
    assert isinstance(value, rh.LengthUnit), value
    return value


def parse_settings(raw: dict[str, str]) -> Settings:
    """Configuration strings -> Settings, or SettingsError naming the first bad parameter
    (for a bound set by the unit, the parameter over it; for a conflict between
    parameters, the one the gripper logic names)."""
    values = {name: parse_value(name, raw[name]) for name in PARAMETER_NAMES}
    unit = _length_unit(values["length_unit"])
    given = Given(values, unit)
    for rule in RULES:
        if not rule.holds(given):
            raise SettingsError(rule.names, rule.problem(given))
    fields: dict[str, float] = {}
    for p in PARAMETERS:
        if p.field:
            value = given.number(p.name)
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
    return Settings(jointnum, unit, gripper, given.number("jointvel_timeout"),
                    1.0 / given.number("status_rate"), given.speed_limit, interfaces)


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
