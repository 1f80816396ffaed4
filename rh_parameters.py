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
from typing import Callable

import gripper_logic as gl
import rh_hardware as rh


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


OPTIONAL_INTERFACES = ("gripper", "mci")
"""What ``interfaces`` may list: RTC::Gripper (+ GripperState), JARA's MCI (Middle)."""


def _interfaces(text: str) -> frozenset:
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

    ``parse`` turns the configuration string into the value or raises ValueError; checks
    between parameters (e.g. max_width against the stroke) are the gripper logic's
    (:meth:`gripper_logic.GripperConfig.validated`). ``applies`` is "live" (taken at the
    end of the cycle in which it is set), "activation" (taken at the next activation) or
    "init" (taken once, when the component is created: it decides the ports).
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
    Param("motion_timeout", "double", _logic_default("motion_timeout"), "s", "0<=x", "live",
          _non_negative, "longest motion; 0 = a full stroke's time * 1.5 + 1 s",
          "motion_timeout"),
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
    Param("interfaces", "string", ",".join(OPTIONAL_INTERFACES), "-",
          "(%s)" % ",".join(OPTIONAL_INTERFACES), "init", _interfaces,
          "interfaces offered beside the spec's: gripper (RTC::Gripper port Gripper, "
          "OutPort GripperState), mci (JARA MCI port ManipulatorCommonInterface_Middle); "
          "none for neither", widget="checkbox"),
)
PARAMETER_NAMES = tuple(p.name for p in PARAMETERS)
_BY_NAME = {p.name: p for p in PARAMETERS}
LENGTH_UNIT_PARAMS = tuple(p.name for p in PARAMETERS if p.unit.startswith("length"))
LAYOUT_PARAMS = tuple(p.name for p in PARAMETERS if p.applies == "activation")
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
    interfaces: frozenset = frozenset(OPTIONAL_INTERFACES)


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
                    1.0 / values["status_rate"], values["interfaces"])


DEFAULT_RAW = {p.name: p.default for p in PARAMETERS}
