"""Hardware backends of the RH unit: one interface, picked by a URL string.

:class:`HardwareBackend` is the contract (read, command, step, close; validated, clamped
to the unit's speed limit and logged the same way for every backend);
:class:`SimulatedUnit` is the unit in memory; :func:`open_backend` picks a backend by URL
(``sim://?jointnum=6``), the way python-can's ``interface=`` picks a bus and pyserial's
``serial_for_url`` a protocol handler. The simulated unit's component
(:mod:`rh_sim.RHUnitSim`) opens its unit through it, from its ``backend`` parameter.

Adding the real unit later: write a module (say ``rh_rs485.py``) with a
``HardwareBackend`` subclass that implements the ``_..._internal`` methods (over
pyserial's ``serial.serial_for_url(location, baudrate=...)``, a dependency to add then)
and has a ``from_url(location, options, **settings)`` classmethod like
:meth:`SimulatedUnit.from_url`; then move ``"rs485"`` from ``_NOT_IMPLEMENTED`` to
``_BACKENDS``. Until then ``rs485://`` is a known scheme that raises
:class:`BackendNotImplementedError`, because the wire protocol is not documented.
"""
from __future__ import annotations

import abc
import importlib
import logging
import math
from collections.abc import Callable, Mapping, Sequence
from types import TracebackType
from typing import Any, TypeVar
from urllib.parse import parse_qsl, urlsplit

import rh_hardware as rh

logger = logging.getLogger(__name__)

__all__ = ["BackendError", "BackendNotImplementedError", "HardwareBackend", "SimulatedUnit",
           "open_backend"]


class BackendError(rh.RHHardwareError, RuntimeError):
    """A hardware backend cannot do what was asked (closed, failed, unavailable)."""


class BackendNotImplementedError(BackendError, NotImplementedError):
    """A known backend scheme whose implementation does not exist yet."""


def _positive_finite(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


_Backend = TypeVar("_Backend", bound="HardwareBackend")


class HardwareBackend(abc.ABC):
    """One RH unit. The public methods validate, clamp and log, then call the one
    ``_..._internal`` method a backend overrides, so every backend behaves the same at its
    edges. Not thread-safe: one owner (the component's execution context) drives it."""

    def __init__(self, jointnum: int, *, speed_limit: float = rh.GRIPPER_SPEED_LIMIT_M_S,
                 max_width: float = rh.GRIPPER_MAX_WIDTH_M):
        self._jointnum = rh.check_jointnum(jointnum)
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
        hold until the next command. rh.PortDataError on a wrong length or a non-finite value."""
        self._check_open()
        rh.check_length(joint_velocities, self._jointnum, "joint_velocities",
                      f"jointnum={self._jointnum}")
        rh.check_finite(joint_velocities, "joint_velocities")
        if not math.isfinite(gripper_velocity):
            raise rh.PortDataError(f"gripper_velocity is not finite: {gripper_velocity!r}")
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

    def __enter__(self: _Backend) -> _Backend:
        self._check_open()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else "open"
        return f"<{type(self).__name__} jointnum={self._jointnum} {state}>"

    @classmethod
    def from_url(cls, location: str, options: Mapping[str, str],
                 **settings: object) -> HardwareBackend:
        """The backend a URL names (:func:`open_backend`): ``location`` is what follows
        ``scheme://`` up to the query, ``options`` the query; a backend that can be opened
        by URL overrides this."""
        raise NotImplementedError(f"{cls.__name__} cannot be opened by URL")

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

    def _close_internal(self) -> None:  # noqa: B027  (optional: most backends hold nothing)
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
                 speed_limit: float = rh.GRIPPER_SPEED_LIMIT_M_S,
                 max_width: float = rh.GRIPPER_MAX_WIDTH_M):
        super().__init__(jointnum, speed_limit=speed_limit, max_width=max_width)
        self._joints = rh.joints_for(self.jointnum)
        if joint_angles is None:
            joint_angles = (0.0,) * self.jointnum
        rh.check_length(joint_angles, self.jointnum, "joint_angles", f"jointnum={self.jointnum}")
        rh.check_finite(joint_angles, "joint_angles")
        for joint, angle in zip(self._joints, joint_angles, strict=True):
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
    def from_url(cls, location: str, options: Mapping[str, str],
                 **settings: object) -> SimulatedUnit:
        """``sim://?jointnum=6&width=0.07&object_width=0.03`` (lengths in m; also
        ``speed_limit``, ``max_width`` and ``joint_angles=a1,a2,...``); ``settings`` are
        constructor arguments from the caller, which the URL may not repeat."""
        if location:
            raise ValueError(f"sim:// takes no location, got {location!r}")
        unknown = sorted(set(options) - set(_SIM_OPTIONS))
        if unknown:
            raise ValueError(f"unknown option(s) {', '.join(unknown)} for sim://; "
                             f"known options: {', '.join(_SIM_OPTIONS)}")
        twice = sorted(set(options) & set(settings))
        if twice:
            raise ValueError(f"sim:// option(s) {', '.join(twice)} also given by the caller")
        kwargs: dict[str, Any] = dict(settings)
        for name, text in options.items():
            try:
                kwargs[name] = _SIM_OPTIONS[name](text)
            except ValueError as err:
                raise ValueError(f"sim:// option {name}={text!r}: {err}") from err
        return cls(**kwargs)

    @property
    def joints(self) -> tuple[rh.Joint, ...]:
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

    def _read_internal(self) -> tuple[tuple[float, ...], float]:
        return tuple(self._angles), self._width

    def _command_internal(self, joint_velocities: tuple[float, ...],
                          gripper_velocity: float) -> None:
        self._joint_velocities = joint_velocities
        self._gripper_velocity = gripper_velocity

    def _step_internal(self, dt: float) -> None:
        angles = self._angles
        moving = zip(self._joints, self._joint_velocities, strict=True)
        for index, (joint, velocity) in enumerate(moving):
            angles[index] = min(max(angles[index] + velocity * dt, joint.lower_limit),
                                joint.upper_limit)
        width = self._width + self._gripper_velocity * dt
        if self._object_width is not None and width < self._object_width <= self._width:
            width = self._object_width
        self._width = min(max(width, 0.0), self.max_width)


def _float_list(text: str) -> tuple[float, ...]:
    return tuple(float(part) for part in text.split(","))


_SIM_OPTIONS: dict[str, Callable[[str], object]] = {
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


def open_backend(url: str, **settings: object) -> HardwareBackend:
    """The backend a URL names: ``sim://?jointnum=6&width=0.07&object_width=0.03``;
    ``settings`` (e.g. ``jointnum=6``) are passed to the backend as its own arguments, as
    python-can passes a bus's keyword arguments on. ValueError for a malformed URL, an
    unknown scheme (listing the known ones), an unknown option or one the settings give
    too; BackendNotImplementedError for ``rs485://``."""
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
    backend_class: type[HardwareBackend] = getattr(importlib.import_module(module_name),
                                                   class_name)
    backend = backend_class.from_url(parts.netloc + parts.path, options, **settings)
    logger.debug("opened %r from %r", backend, url)
    return backend
