"""The RH manipulation unit as data, its port layouts and units, and its hardware backends.

Nothing here knows CORBA or the gripper state machine: the component glues this module to
the ports, so that the simulated unit and (later) the real one over RS-485 are
interchangeable behind :class:`HardwareBackend`, picked by a URL string
(:func:`open_backend`), the way pyserial's ``serial_for_url`` picks a protocol handler.

Internally every length is in metres and every angle in radians; :class:`LengthUnit`
converts at the port boundary, because the spec says the port lengths "will be changed
to mm".

Assumptions (the spec gives none of these): the joint limits in :data:`RH_JOINTS`, the
gripper speed limit :data:`GRIPPER_SPEED_LIMIT_M_S`, the limits of joints beyond J6
(:func:`joints_for`), the largest arm :data:`MAX_JOINTNUM`, and the bounds of plausible
port data (:data:`PLAUSIBLE_ANGLE_RAD`, :data:`PLAUSIBLE_JOINT_SPEED_RAD_S`,
:data:`PLAUSIBLE_WIDTH_MARGIN_M`, see :func:`check_magnitude`, :func:`check_width`).

Adding the real unit later: write a module (say ``rh_rs485.py``) with a
``HardwareBackend`` subclass that implements the ``_..._internal`` methods over
``serial.serial_for_url(location, baudrate=...)`` (so ``loop://``, ``socket://`` and
``spy://`` work for free) and has a ``from_url(location, options)`` classmethod like
:meth:`SimulatedUnit.from_url`; then move ``"rs485"`` from ``_NOT_IMPLEMENTED`` to
``_BACKENDS``. Until then ``rs485://`` is a known scheme that raises
:class:`BackendNotImplementedError`, because the wire protocol is not documented.
"""
from __future__ import annotations

import abc
import enum
import importlib
import logging
import math
import operator
from dataclasses import dataclass
from typing import Mapping, Sequence
from urllib.parse import parse_qsl, urlsplit

logger = logging.getLogger(__name__)

__all__ = [
    "BackendError", "BackendNotImplementedError", "GRIP_FORCE_N", "GRIPPER_MAX_WIDTH_M",
    "GRIPPER_SPEED_LIMIT_M_S", "HardwareBackend", "Joint", "LINK_LENGTHS_MM", "LengthUnit",
    "MAX_JOINTNUM", "PLAUSIBLE_ANGLE_RAD", "PLAUSIBLE_JOINT_SPEED_RAD_S",
    "PLAUSIBLE_WIDTH_MARGIN_M", "PortDataError", "RHHardwareError", "RH_JOINTS",
    "SimulatedUnit", "check_finite", "check_magnitude", "check_width",
    "join_joint_grip_vel", "join_thpos", "joints_for", "open_backend",
    "split_joint_grip_vel", "split_thpos",
]


# --- errors ---------------------------------------------------------------------------

class RHHardwareError(Exception):
    """Base of every error this module raises on purpose."""


class PortDataError(RHHardwareError, ValueError):
    """Port data of the wrong length or with non-finite values."""


class BackendError(RHHardwareError, RuntimeError):
    """A hardware backend cannot do what was asked (closed, failed, unavailable)."""


class BackendNotImplementedError(BackendError, NotImplementedError):
    """A known backend scheme whose implementation does not exist yet."""


# --- the unit as data -----------------------------------------------------------------

@dataclass(frozen=True)
class Joint:
    """One arm joint: ``kind`` is "turn" (about the link axis) or "bend"; limits in rad."""

    name: str
    kind: str
    lower_limit: float
    upper_limit: float

    def __post_init__(self):
        if self.kind not in ("turn", "bend"):
            raise ValueError(f"joint {self.name}: kind must be 'turn' or 'bend', "
                             f"got {self.kind!r}")
        if not (math.isfinite(self.lower_limit) and math.isfinite(self.upper_limit)
                and self.lower_limit < self.upper_limit):
            raise ValueError(f"joint {self.name}: need finite lower_limit < upper_limit, "
                             f"got {self.lower_limit!r}, {self.upper_limit!r}")


# The kinds are the spec's (docs/spec.md §2); the limits are assumptions: turn joints ±π,
# the shoulder bend (J2) ±π/2, the elbow and wrist bends (J3, J5) ±2.0 rad.
RH_JOINTS: tuple[Joint, ...] = (
    Joint("J1", "turn", -math.pi, math.pi),
    Joint("J2", "bend", -math.pi / 2, math.pi / 2),
    Joint("J3", "bend", -2.0, 2.0),
    Joint("J4", "turn", -math.pi, math.pi),
    Joint("J5", "bend", -2.0, 2.0),
    Joint("J6", "turn", -math.pi, math.pi),
)
LINK_LENGTHS_MM: tuple[float, ...] = (250.0, 250.0, 200.0, 55.0)
GRIPPER_MAX_WIDTH_M = 0.07
GRIP_FORCE_N = 10.0
# Assumption (not in the spec): five times the default grip_vel of 0.01 m/s.
GRIPPER_SPEED_LIMIT_M_S = 0.05
# Assumption (not in the spec, which only says jointnum >= 1): no arm this component drives
# has more joints. It bounds what a configuration can make the ports allocate.
MAX_JOINTNUM = 64
# Assumptions (not in the spec): bounds of plausible port data. A finite value beyond them
# cannot come from a working unit (its angles stay within a turn of zero, its width within
# the stroke) or from a sane RMRC, so it is refused as bad data instead of being passed on
# to the arm; they are not tuned motion limits.
PLAUSIBLE_ANGLE_RAD = 2.0 * math.pi
PLAUSIBLE_JOINT_SPEED_RAD_S = 2.0 * math.pi
PLAUSIBLE_WIDTH_MARGIN_M = 0.01


def _check_jointnum(jointnum) -> int:
    """jointnum as an int >= 1; configuration errors are ValueError, not PortDataError."""
    if isinstance(jointnum, bool):
        raise TypeError(f"jointnum must be an integer, got {jointnum!r}")
    jointnum = operator.index(jointnum)
    if jointnum < 1:
        raise ValueError(f"jointnum must be >= 1, got {jointnum}")
    if jointnum > MAX_JOINTNUM:
        raise ValueError(f"jointnum must be <= {MAX_JOINTNUM}, got {jointnum}")
    return jointnum


def joints_for(jointnum: int) -> tuple[Joint, ...]:
    """The first ``jointnum`` joints of the RH arm; joints beyond J6 (an arm the spec allows
    but does not describe) are taken as turn joints limited to ±π."""
    jointnum = _check_jointnum(jointnum)
    extra = tuple(Joint(f"J{number}", "turn", -math.pi, math.pi)
                  for number in range(len(RH_JOINTS) + 1, jointnum + 1))
    return RH_JOINTS[:jointnum] + extra


# --- units ----------------------------------------------------------------------------

class LengthUnit(enum.Enum):
    """The length unit of the port data and of length-valued configuration."""

    METRE = "m"
    MILLIMETRE = "mm"

    @classmethod
    def parse(cls, text: LengthUnit | str) -> LengthUnit:
        """"m" or "mm" (surrounding blanks ignored; case matters: "Mm" is not "mm")."""
        if isinstance(text, cls):
            return text
        try:
            return cls(text.strip())
        except (AttributeError, ValueError):
            raise ValueError(f"unknown length unit {text!r}; expected 'm' or 'mm'") from None

    @property
    def per_metre(self) -> float:
        """How many of this unit make one metre."""
        return _PER_METRE[self.value]

    def to_metres(self, value: float) -> float:
        return value / self.per_metre

    def from_metres(self, value: float) -> float:
        return value * self.per_metre


_PER_METRE = {"m": 1.0, "mm": 1000.0}


# --- port layouts (pure) --------------------------------------------------------------

def check_finite(values: Sequence[float], port_name: str) -> None:
    """PortDataError naming the port and the index of the first value that is not a finite
    number: one NaN from a peer must not reach the hardware."""
    for index, value in enumerate(values):
        try:
            finite = math.isfinite(value)
        except TypeError:
            raise PortDataError(f"{port_name}[{index}] is not a number: {value!r}") from None
        if not finite:
            raise PortDataError(f"{port_name}[{index}] is not finite: {value!r}")


def check_magnitude(values: Sequence[float], port_name: str, bound: float,
                    count: int | None = None) -> None:
    """PortDataError naming the port and the index of the first of the first ``count``
    values (default all; already known to be finite) whose magnitude exceeds ``bound``."""
    for index in range(len(values) if count is None else count):
        value = values[index]
        if not -bound <= value <= bound:
            raise PortDataError(f"{port_name}[{index}] = {value!r} is beyond the plausible "
                                f"+/-{bound:g}")


def check_width(width_m: float, port_name: str, index: int,
                max_width: float = GRIPPER_MAX_WIDTH_M) -> None:
    """PortDataError unless a measured width [m] lies within the stroke, give or take
    :data:`PLAUSIBLE_WIDTH_MARGIN_M`."""
    margin = PLAUSIBLE_WIDTH_MARGIN_M
    if not -margin <= width_m <= max_width + margin:
        raise PortDataError(f"{port_name}[{index}]: width {width_m!r} m is outside the "
                            f"stroke [0, {max_width:g}] m +/- {margin:g} m")


def _check_length(values: Sequence[float], expected: int, port_name: str, what: str) -> None:
    if len(values) != expected:
        raise PortDataError(f"{port_name}: expected {expected} values ({what}), "
                            f"got {len(values)}")


def split_thpos(values: Sequence[float], jointnum: int,
                unit: LengthUnit | str = LengthUnit.METRE) -> tuple[tuple[float, ...], float]:
    """ThPos (J1..Jn angles [rad], then width [unit]) -> (angles, width [m])."""
    jointnum = _check_jointnum(jointnum)
    _check_length(values, jointnum + 1, "ThPos", f"{jointnum} joint angles + width")
    unit = LengthUnit.parse(unit)
    return tuple(float(v) for v in values[:jointnum]), unit.to_metres(float(values[jointnum]))


def join_thpos(joint_angles: Sequence[float], width: float, jointnum: int,
               unit: LengthUnit | str = LengthUnit.METRE) -> list[float]:
    """(angles [rad], width [m]) -> ThPos data, as the simulated unit's component sends it."""
    jointnum = _check_jointnum(jointnum)
    _check_length(joint_angles, jointnum, "joint angles", f"jointnum={jointnum}")
    unit = LengthUnit.parse(unit)
    return [float(v) for v in joint_angles] + [unit.from_metres(float(width))]


def join_joint_grip_vel(joint_velocities: Sequence[float], gripper_velocity: float,
                        jointnum: int, unit: LengthUnit | str = LengthUnit.METRE) -> list[float]:
    """(joint velocities [rad/s], gripper velocity [m/s]) -> JointGripVel data."""
    jointnum = _check_jointnum(jointnum)
    _check_length(joint_velocities, jointnum, "JointVel", f"jointnum={jointnum}")
    unit = LengthUnit.parse(unit)
    return [float(v) for v in joint_velocities] + [unit.from_metres(float(gripper_velocity))]


def split_joint_grip_vel(values: Sequence[float], jointnum: int,
                         unit: LengthUnit | str = LengthUnit.METRE
                         ) -> tuple[tuple[float, ...], float]:
    """JointGripVel data -> (joint velocities [rad/s], gripper velocity [m/s])."""
    jointnum = _check_jointnum(jointnum)
    _check_length(values, jointnum + 1, "JointGripVel",
                  f"{jointnum} joint velocities + gripper velocity")
    unit = LengthUnit.parse(unit)
    return tuple(float(v) for v in values[:jointnum]), unit.to_metres(float(values[jointnum]))


# --- backends -------------------------------------------------------------------------

def _positive_finite(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


class HardwareBackend(abc.ABC):
    """One RH unit. The public methods validate, clamp and log, then call the one
    ``_..._internal`` method a backend overrides, so every backend behaves the same at its
    edges. Not thread-safe: one owner (the component's execution context) drives it."""

    def __init__(self, jointnum: int, *, speed_limit: float = GRIPPER_SPEED_LIMIT_M_S,
                 max_width: float = GRIPPER_MAX_WIDTH_M):
        self._jointnum = _check_jointnum(jointnum)
        self._speed_limit = _positive_finite("speed_limit", speed_limit)
        self._max_width = _positive_finite("max_width", max_width)
        self._closed = False
        self._clamping = False  # so a 1 kHz loop over the limit warns once, not per cycle

    @property
    def jointnum(self) -> int:
        return self._jointnum

    @property
    def speed_limit(self) -> float:
        """The gripper's speed limit [m/s]; faster commands are clamped to it."""
        return self._speed_limit

    @property
    def max_width(self) -> float:
        """The gripper's full stroke [m]."""
        return self._max_width

    @property
    def closed(self) -> bool:
        return self._closed

    def read(self) -> tuple[tuple[float, ...], float]:
        """The current joint angles [rad] and gripper width [m]."""
        self._check_open()
        return self._read_internal()

    def command(self, joint_velocities: Sequence[float], gripper_velocity: float) -> None:
        """Command joint velocities [rad/s] and a gripper velocity [m/s, + opens]; they
        hold until the next command. PortDataError on a wrong length or a non-finite value."""
        self._check_open()
        _check_length(joint_velocities, self._jointnum, "joint_velocities",
                      f"jointnum={self._jointnum}")
        check_finite(joint_velocities, "joint_velocities")
        if not math.isfinite(gripper_velocity):
            raise PortDataError(f"gripper_velocity is not finite: {gripper_velocity!r}")
        limit = self._speed_limit
        clamped = min(max(float(gripper_velocity), -limit), limit)
        if clamped != gripper_velocity and not self._clamping:
            logger.warning("gripper velocity %r m/s clamped to the speed limit %r m/s "
                           "(logged once until it is back within the limit)",
                           gripper_velocity, limit)
        self._clamping = clamped != gripper_velocity
        self._command_internal(tuple(float(v) for v in joint_velocities), clamped)

    def step(self, dt: float) -> None:
        """Advance by ``dt`` seconds (>= 0): integrate for a simulation, one I/O cycle for
        real hardware."""
        self._check_open()
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f"dt must be a finite number >= 0, got {dt!r}")
        self._step_internal(float(dt))

    def close(self) -> None:
        """Release the unit; calling it again does nothing."""
        if self._closed:
            return
        self._closed = True
        self._close_internal()
        logger.debug("closed %r", self)

    def __enter__(self):
        self._check_open()
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()

    def __repr__(self):
        state = "closed" if self._closed else "open"
        return f"<{type(self).__name__} jointnum={self._jointnum} {state}>"

    def _check_open(self) -> None:
        if self._closed:
            raise BackendError(f"{self!r} is closed")

    @abc.abstractmethod
    def _read_internal(self) -> tuple[tuple[float, ...], float]:
        """(joint angles, width) as tuple of floats and float."""

    @abc.abstractmethod
    def _command_internal(self, joint_velocities: tuple[float, ...],
                          gripper_velocity: float) -> None:
        """Inputs already validated and clamped."""

    @abc.abstractmethod
    def _step_internal(self, dt: float) -> None:
        """dt already validated."""

    def _close_internal(self) -> None:
        """Release resources; called once. Nothing to release by default."""


class SimulatedUnit(HardwareBackend):
    """A deterministic RH unit in memory: commanded velocities are integrated over each
    ``step(dt)`` into joint angles (clamped to the joint limits) and a width (clamped to
    [0, max_width]).

    An object of width ``object_width`` sits between the fingers: closing from at or above
    that width stops on it, and opening leaves it freely. Fingers that are narrower than
    the object have not taken it in yet; once they open to its width they have.
    """

    def __init__(self, jointnum: int = 6, width: float = 0.0,
                 object_width: float | None = None,
                 joint_angles: Sequence[float] | None = None,
                 speed_limit: float = GRIPPER_SPEED_LIMIT_M_S,
                 max_width: float = GRIPPER_MAX_WIDTH_M):
        super().__init__(jointnum, speed_limit=speed_limit, max_width=max_width)
        self._joints = joints_for(self.jointnum)
        if joint_angles is None:
            joint_angles = (0.0,) * self.jointnum
        _check_length(joint_angles, self.jointnum, "joint_angles", f"jointnum={self.jointnum}")
        check_finite(joint_angles, "joint_angles")
        for joint, angle in zip(self._joints, joint_angles):
            if not joint.lower_limit <= angle <= joint.upper_limit:
                raise ValueError(f"joint_angles: {joint.name}={angle!r} rad is outside "
                                 f"[{joint.lower_limit!r}, {joint.upper_limit!r}]")
        width = float(width)
        if not 0.0 <= width <= self.max_width:
            raise ValueError(f"width must be within [0, {self.max_width!r}] m, got {width!r}")
        self._angles = [float(a) for a in joint_angles]
        self._width = width
        self._joint_velocities = (0.0,) * self.jointnum
        self._gripper_velocity = 0.0
        self.object_width = object_width

    @classmethod
    def from_url(cls, location: str, options: Mapping[str, str]) -> SimulatedUnit:
        """``sim://?jointnum=6&width=0.07&object_width=0.03`` (lengths in m; also
        ``speed_limit``, ``max_width`` and ``joint_angles=a1,a2,...``)."""
        if location:
            raise ValueError(f"sim:// takes no location, got {location!r}")
        unknown = sorted(set(options) - set(_SIM_OPTIONS))
        if unknown:
            raise ValueError(f"unknown option(s) {', '.join(unknown)} for sim://; "
                             f"known options: {', '.join(_SIM_OPTIONS)}")
        kwargs = {}
        for name, text in options.items():
            try:
                kwargs[name] = _SIM_OPTIONS[name](text)
            except ValueError as err:
                raise ValueError(f"sim:// option {name}={text!r}: {err}") from err
        return cls(**kwargs)

    @property
    def joints(self) -> tuple[Joint, ...]:
        return self._joints

    @property
    def object_width(self) -> float | None:
        """Width [m] of the object between the fingers, or None; set it to place or remove one."""
        return self._object_width

    @object_width.setter
    def object_width(self, value: float | None) -> None:
        if value is not None:
            value = float(value)
            if not 0.0 < value <= self.max_width:
                raise ValueError(f"object_width must be within (0, {self.max_width!r}] m "
                                 f"or None, got {value!r}")
        self._object_width = value

    @property
    def gripping(self) -> bool:
        """True while the fingers touch the object."""
        return self._object_width is not None and self._width == self._object_width

    def _read_internal(self):
        return tuple(self._angles), self._width

    def _command_internal(self, joint_velocities, gripper_velocity):
        self._joint_velocities = joint_velocities
        self._gripper_velocity = gripper_velocity

    def _step_internal(self, dt):
        angles = self._angles
        for index, (joint, velocity) in enumerate(zip(self._joints, self._joint_velocities)):
            angles[index] = min(max(angles[index] + velocity * dt, joint.lower_limit),
                                joint.upper_limit)
        width = self._width + self._gripper_velocity * dt
        if self._object_width is not None and width < self._object_width <= self._width:
            width = self._object_width
        self._width = min(max(width, 0.0), self.max_width)


def _float_list(text: str) -> tuple[float, ...]:
    return tuple(float(part) for part in text.split(","))


_SIM_OPTIONS = {
    "jointnum": int, "width": float, "object_width": float, "joint_angles": _float_list,
    "speed_limit": float, "max_width": float,
}

# scheme -> (module, class); imported only when a URL of that scheme is opened.
_BACKENDS = {"sim": (__name__, "SimulatedUnit")}
# Known schemes without an implementation, with the reason given to the user.
_NOT_IMPLEMENTED = {
    "rs485": "the RS-485 protocol of the RH unit is not implemented yet (its wire protocol "
             "is not documented); use sim:// meanwhile",
}


def _parse_options(query: str, url: str) -> dict[str, str]:
    try:
        pairs = parse_qsl(query, keep_blank_values=True, strict_parsing=True)
    except ValueError as err:
        raise ValueError(f"malformed options in {url!r}: {err}") from None
    options = {}
    for name, value in pairs:
        if name in options:
            raise ValueError(f"option {name!r} given twice in {url!r}")
        options[name] = value
    return options


def open_backend(url: str) -> HardwareBackend:
    """The backend a URL names: ``sim://?jointnum=6&width=0.07&object_width=0.03``.
    ValueError for a malformed URL, an unknown scheme (listing the known ones) or an
    unknown option; BackendNotImplementedError for ``rs485://``."""
    if not isinstance(url, str) or "://" not in url:
        raise ValueError(f"not a backend URL: {url!r}; expected e.g. 'sim://?jointnum=6'")
    parts = urlsplit(url)
    if parts.scheme in _NOT_IMPLEMENTED:
        raise BackendNotImplementedError(f"{url!r}: {_NOT_IMPLEMENTED[parts.scheme]}")
    if parts.scheme not in _BACKENDS:
        known = ", ".join(f"{s}://" for s in _BACKENDS)
        planned = ", ".join(f"{s}:// (not implemented yet)" for s in _NOT_IMPLEMENTED)
        raise ValueError(f"unknown backend scheme {parts.scheme!r} in {url!r}; "
                         f"known: {known}, {planned}")
    if parts.fragment:
        raise ValueError(f"backend URL {url!r} must not have a fragment")
    options = _parse_options(parts.query, url)
    module_name, class_name = _BACKENDS[parts.scheme]
    backend_class = getattr(importlib.import_module(module_name), class_name)
    backend = backend_class.from_url(parts.netloc + parts.path, options)
    logger.debug("opened %r from %r", backend, url)
    return backend
