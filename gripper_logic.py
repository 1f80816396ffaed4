"""The RH gripper's state machine: measured width, elapsed time and commands in, velocity out.

Pure on purpose: no I/O, no CORBA, no clock reads, no logging, nothing of the project
imported.  The component feeds it one ``step(width, dt)`` per execution cycle and
forwards the service port's ``gripper_open/close/stop/get_cond/get_mode`` to the methods
of the same meaning (and the other interfaces' move to a width to ``move_to``), so every
gripper behaviour can be tested without a middleware.

Units: the logic is unit-agnostic.  All lengths share one unit (metres by default) and
velocities are that unit per second; the caller converts.

Codes (kept exactly as the specification numbers them):

    Mode       0 STANDBY, 1 OPENING, 2 CLOSING
    Condition  0 CLOSED (close complete, also after a grasp), 1 OPEN (open complete),
               2 MOVING, 3 INTERRUPTED; -1 UNKNOWN (no valid width since enable())
    get_cond / get_mode answer ERROR (-1) while the logic is disabled; get_cond also
    answers -1 while the condition is unknown.

Return codes of open/close/stop (the spec only says "0 normal, other abnormal"):

    0 OK                     accepted (includes "already there" and "stop when idle")
    1 NOT_ACTIVE             the logic is disabled (component not active)
    2 STATE_UNKNOWN          open/close before a first valid width: position unknown
    3 INVALID_CONFIGURATION  reserved for the component (its configuration is unusable);
                             never returned here, because the logic cannot hold an
                             invalid configuration
    4 INTERNAL_ERROR         reserved for the component's service boundary (an
                             unexpected exception); never returned here
    5 INVALID_TARGET         move_to only: the width is not a finite number within
                             [0, max_width]; nothing moves

Motion rules, per ``step``: a motion ends, in this order of precedence, when the target
is reached (opening: width >= max_width - tolerance; closing: width <= tolerance), when
the fingers stall (less than ``stall_distance`` of progress for ``stall_time``: a grasp
when closing, an obstruction when opening), when no valid width has arrived for
``width_timeout`` (watchdog), or when it has lasted ``effective_timeout()`` (by
default a full stroke's time with a margin: max_width / grip_vel * 1.5 + 1 s).  The
velocity is +/-grip_vel, cut so that the width predicted for the end of the cycle
(last measured width plus what was commanded since) never passes 0 or max_width.
A move to a width (``move_to``) is a motion like these: "opening" or "closing" by its
direction from the measured width, with the same stall, watchdog, timeout and stop rules
and the same velocity cut, towards the target instead of an end.  A target within
``tolerance`` of an end is that end (the move is open() or close()).  A target between the
ends is reached when the width is within ``tolerance`` of it; the motion then ends with
reason COMPLETED and condition INTERRUPTED: of the spec's codes, the one meaning "at rest
between open and closed" (the reason tells a reached target from a stop).  A move to
within ``tolerance`` of the measured width moves nothing (only a hold squeeze ends);
closing on a held object moves nothing, as close() does.
After a grasp the mode is standby, yet ``hold_vel`` (default 0) keeps squeezing, as
the hand has no force sensor; any command or disable() ends that squeeze.  dt is the
cycle period: the time since the last step and the time the returned velocity will
be applied for.  All mode changes go through ``_TRANSITIONS``.

Threading: commands arrive on ORB threads while the component's execution thread calls
``step``.  One ``threading.Lock`` guards all state; every public method holds it only
for a few comparisons, so a command takes effect at the next ``step`` and no caller
ever sees a half-made transition.  Private methods expect the lock to be held.
``changes`` is the one attribute read without it: a count that moves with every change
of mode, condition or enabled, so that a per-cycle reader can skip the lock while it
stands still.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import numbers
import threading
import types
from collections.abc import Callable, Mapping
from typing import Generic, NamedTuple, TypeVar

__all__ = [
    "ERROR",
    "ConfigError",
    "Condition",
    "GripperConfig",
    "GripperLogic",
    "GripperLogicError",
    "GripperStatus",
    "InvalidTimeStepError",
    "InvalidTransitionError",
    "Mode",
    "Reason",
    "Result",
    "Rule",
    "RULES",
]

ERROR = -1
"""What get_cond/get_mode answer on abnormal end (spec)."""


class Mode(enum.IntEnum):
    """The gripper's action mode (spec get_mode)."""

    STANDBY = 0
    OPENING = 1
    CLOSING = 2


class Condition(enum.IntEnum):
    """The gripper's condition (spec get_cond); UNKNOWN doubles as the spec's -1."""

    UNKNOWN = -1
    CLOSED = 0
    OPEN = 1
    MOVING = 2
    INTERRUPTED = 3


class Reason(enum.IntEnum):
    """Why the last motion ended; kept until the next motion ends."""

    NONE = 0
    COMPLETED = 1
    OBJECT_GRASPED = 2
    OBSTRUCTION = 3
    STOPPED = 4
    TIMEOUT = 5
    REVERSED = 6
    WATCHDOG = 7
    DEACTIVATED = 8


class Result(enum.IntEnum):
    """Return codes of open/close/stop; see the module docstring for their meaning."""

    OK = 0
    NOT_ACTIVE = 1
    STATE_UNKNOWN = 2
    INVALID_CONFIGURATION = 3
    INTERNAL_ERROR = 4
    INVALID_TARGET = 5


class GripperLogicError(Exception):
    """Base of every error this module raises."""


class ConfigError(GripperLogicError, ValueError):
    """A configuration value is unusable; ``field`` names the offending parameter."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(f"{field}: {problem}")
        self.field = field


class InvalidTimeStepError(GripperLogicError, ValueError):
    """step() got a dt that is not a finite positive number of seconds.

    Raised rather than tolerated: every velocity limit divides by dt, and a bad dt is a
    bug in the caller's clock handling that must not move the hardware.
    """


class InvalidTransitionError(GripperLogicError, RuntimeError):
    """An event that the transition table does not allow in the current mode."""


STALL_MARGIN = 2.0
"""A free motion must cover at least this many stall distances within stall_time.

It leaves room for the one cycle of lag between a command and its measurement and for
measurement noise; with less, an unobstructed motion could be taken for a stall.
"""


@dataclasses.dataclass(frozen=True)
class GripperConfig:
    """Tuning of the gripper; all lengths in one unit, times in seconds."""

    max_width: float = 0.07
    grip_vel: float = 0.01
    tolerance: float = 0.0005
    stall_distance: float = 0.0005
    stall_time: float = 0.2
    motion_timeout: float = 0.0
    """Motion timeout; 0 means derived, see effective_timeout()."""
    hold_vel: float = 0.0
    """Closing velocity kept after a grasp (no force sensor); 0 disables the squeeze."""
    width_timeout: float = 0.1
    """Longest wait for a valid width while moving before the watchdog stops the motion."""
    max_width_limit: float = 0.07
    """The hardware's stroke, given by the caller; max_width may not exceed it."""

    def effective_timeout(self) -> float:
        """The motion timeout: ``motion_timeout``, or if 0, a full stroke's time * 1.5 + 1 s."""
        if self.motion_timeout:
            return self.motion_timeout
        return self.max_width / self.grip_vel * 1.5 + 1.0

    def validated(self) -> GripperConfig:
        """Return a copy with every value a float, or raise ConfigError naming the field.

        Besides the per-field checks, a configuration is refused when the machine could
        not do its job with it (:data:`RULES`): open and closed bands overlapping, a free
        motion slow enough to look like a stall, or a timeout shorter than a full stroke.
        """
        values = {f.name: _number(f.name, getattr(self, f.name)) for f in dataclasses.fields(self)}
        for name in ("max_width_limit", "max_width", "grip_vel", "tolerance",
                     "stall_distance", "stall_time", "width_timeout"):
            if values[name] <= 0.0:
                raise ConfigError(name, f"must be > 0 (got {values[name]!r})")
        for name in ("motion_timeout", "hold_vel"):
            if values[name] < 0.0:
                raise ConfigError(name, f"must be >= 0 (got {values[name]!r})")
        cfg = GripperConfig(**values)
        for rule in RULES:
            if not rule.holds(cfg):
                raise ConfigError(rule.names, rule.problem(cfg))
        return cfg


Subject = TypeVar("Subject")


@dataclasses.dataclass(frozen=True)
class Rule(Generic[Subject]):
    """A bound between parameters, and its description in one object.

    ``holds(subject)`` says whether the configuration keeps the bound; when it does not,
    the configuration is refused naming ``names`` (the parameter a breach is blamed on),
    for the reason ``problem(subject)``. ``reads`` says, for each parameter the rule bounds,
    how that parameter reads the bound (the docs show these texts).
    """

    names: str
    reads: Mapping[str, str]
    holds: Callable[[Subject], bool]
    problem: Callable[[Subject], str]


RULES: tuple[Rule[GripperConfig], ...] = (
    Rule("max_width", {"max_width": "<= max_width_limit"},
         lambda c: c.max_width <= c.max_width_limit,
         lambda c: f"{c.max_width!r} exceeds the hardware's stroke "
                   f"max_width_limit={c.max_width_limit!r}"),
    Rule("tolerance", {"tolerance": "< max_width / 2"},
         lambda c: c.tolerance < c.max_width / 2.0,
         lambda c: f"{c.tolerance!r} must be below half of max_width={c.max_width!r}"),
    Rule("hold_vel", {"hold_vel": "<= grip_vel"},
         lambda c: c.hold_vel <= c.grip_vel,
         lambda c: f"{c.hold_vel!r} exceeds grip_vel={c.grip_vel!r}"),
    Rule("stall_distance", {"stall_distance": f"<= grip_vel * stall_time / {STALL_MARGIN:g}",
                            "grip_vel": f">= {STALL_MARGIN:g} * stall_distance / stall_time"},
         lambda c: c.grip_vel * c.stall_time >= STALL_MARGIN * c.stall_distance,
         lambda c: f"{c.stall_distance!r} is more than 1/{STALL_MARGIN:g} of grip_vel * "
                   "stall_time; a free motion would look like a stall"),
    Rule("motion_timeout",
         {"motion_timeout": "0 or >= a full stroke's time (max_width / grip_vel)"},
         lambda c: c.effective_timeout() >= c.max_width / c.grip_vel,
         lambda c: f"{c.motion_timeout!r} s is shorter than a full stroke (max_width / "
                   f"grip_vel = {c.max_width / c.grip_vel:g} s)"),
)
"""The bounds between GripperConfig's fields, in the order validated() checks them (the
first one broken is the one named); the per-field ones (> 0, >= 0, finite) come first."""


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(name, f"must be a number (got {value!r})")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(name, f"must be finite (got {value!r})")
    return value


@dataclasses.dataclass(frozen=True)
class GripperStatus:
    """A consistent snapshot of the logic, for the component and a status port.

    ``velocity`` is the logic's current command: what the last step() returned, reset to
    0 when a command or disable() changes the mode or ends the hold squeeze.
    ``rejected_widths`` counts non-finite widths since construction (never reset).
    ``motions`` counts the motions started since construction (never reset; a reversal
    starts one): with ``reason`` it tells one end of a motion from the next.
    """

    mode: Mode
    condition: Condition
    width: float
    held_width: float
    reason: Reason
    velocity: float
    rejected_widths: int
    motions: int


class _Event(enum.Enum):
    OPEN = "open"
    CLOSE = "close"
    STOP = "stop"
    ALREADY_OPEN = "open while open"
    ALREADY_CLOSED = "close while closed"
    REACHED = "end reached"
    TARGET_REACHED = "width reached"
    ALREADY_AT = "move to where it is"
    STALL = "stall"
    TIMEOUT = "timeout"
    WATCHDOG = "no width"
    DISABLE = "disable"


class _Held(enum.Enum):
    KEEP = "keep"
    CLEAR = "clear"
    GRASP = "grasp"  # record the width as held and start the hold squeeze


class _Row(NamedTuple):
    mode: Mode
    condition: Condition | None  # None: unchanged
    reason: Reason | None        # None: no motion ended, the last reason stays
    held: _Held = _Held.KEEP


def _build_transitions() -> types.MappingProxyType[tuple[Mode, _Event], _Row]:
    S, O, C = Mode.STANDBY, Mode.OPENING, Mode.CLOSING  # noqa: E741  (the table reads as one)
    E, K = _Event, Condition
    table = {
        (S, E.OPEN): _Row(O, K.MOVING, None, _Held.CLEAR),
        (S, E.CLOSE): _Row(C, K.MOVING, None, _Held.CLEAR),
        (S, E.ALREADY_OPEN): _Row(S, K.OPEN, None, _Held.CLEAR),
        (S, E.ALREADY_CLOSED): _Row(S, K.CLOSED, None),
        (S, E.ALREADY_AT): _Row(S, None, None),
        (S, E.STOP): _Row(S, None, None),
        (S, E.DISABLE): _Row(S, None, None),
        (O, E.OPEN): _Row(O, K.MOVING, None),
        (O, E.CLOSE): _Row(C, K.MOVING, Reason.REVERSED),
        (O, E.REACHED): _Row(S, K.OPEN, Reason.COMPLETED),
        (O, E.TARGET_REACHED): _Row(S, K.INTERRUPTED, Reason.COMPLETED),
        (O, E.STALL): _Row(S, K.INTERRUPTED, Reason.OBSTRUCTION),
        (C, E.CLOSE): _Row(C, K.MOVING, None),
        (C, E.OPEN): _Row(O, K.MOVING, Reason.REVERSED),
        (C, E.REACHED): _Row(S, K.CLOSED, Reason.COMPLETED),
        (C, E.TARGET_REACHED): _Row(S, K.INTERRUPTED, Reason.COMPLETED),
        (C, E.STALL): _Row(S, K.CLOSED, Reason.OBJECT_GRASPED, _Held.GRASP),
    }
    for moving in (O, C):
        for event, reason in ((E.STOP, Reason.STOPPED), (E.TIMEOUT, Reason.TIMEOUT),
                              (E.WATCHDOG, Reason.WATCHDOG), (E.DISABLE, Reason.DEACTIVATED)):
            table[(moving, event)] = _Row(S, K.INTERRUPTED, reason)
    return types.MappingProxyType(table)


_TRANSITIONS = _build_transitions()
"""(mode, event) -> row.  A motion starts whenever a row enters a moving mode it was not
in (reversals included); the hold squeeze runs exactly while the last row was GRASP."""


def _condition_from_width(width: float, cfg: GripperConfig) -> Condition:
    """Where a width lies: the one place that decides what counts as open and closed."""
    if width >= cfg.max_width - cfg.tolerance:
        return Condition.OPEN
    if width <= cfg.tolerance:
        return Condition.CLOSED
    return Condition.INTERRUPTED


def _limited(speed: float, room: float, dt: float) -> float:
    """The speed, cut so that one cycle of dt covers no more than room (none if < 0).

    Callers negate it as ``0.0 - ...`` so that standing still reads 0.0, never -0.0.
    """
    return min(speed, max(0.0, room) / dt)


class GripperLogic:
    """The gripper state machine; starts disabled, like a component before activation."""

    def __init__(self, config: GripperConfig = GripperConfig()) -> None:
        self._config = config.validated()
        self._lock = threading.Lock()
        self._enabled = False
        self._mode = Mode.STANDBY
        self._condition = Condition.UNKNOWN
        self._reason = Reason.NONE
        self._width = math.nan      # last valid measured width
        self._estimate = math.nan   # width predicted for the end of the current cycle
        self._since_width = 0.0     # time since the last valid width
        self._held_width = 0.0
        self._holding = False       # hold squeeze active
        self._target: float | None = None   # width a move heads for; None: the end of its direction
        self._velocity = 0.0
        self._rejected = 0
        self._motions = 0
        self._elapsed = 0.0         # time the current motion has been commanded: counted
                                    # from its first step, as a width lags one cycle
        self._stall_ref = math.nan  # width the stall window measures progress from
        self._stall_since = 0.0     # elapsed time at which that window started
        self.changes = 0
        """Moves, under the lock, whenever mode, condition or enabled may have changed;
        read without it (get_mode/get_cond, which take it, then say what changed)."""

    @property
    def config(self) -> GripperConfig:
        with self._lock:
            return self._config

    def configure(self, config: GripperConfig) -> None:
        """Replace the configuration, or raise ConfigError and keep the current one.

        Takes effect at the next step(), also for a motion under way: its velocity,
        target, tolerance, stall and timeout limits change at once, and its elapsed
        time is kept (a shorter timeout may therefore end it at the next step).
        """
        checked = config.validated()
        with self._lock:
            self._config = checked

    @property
    def enabled(self) -> bool:
        with self._lock:
            return self._enabled

    def enable(self) -> None:
        """Start (again): the condition is unknown until the next valid width.

        Widths seen before, and a held object, are forgotten: the hand may have been
        moved while the component was inactive.  No-op when already enabled.
        """
        with self._lock:
            if self._enabled:
                return
            self._enabled = True
            self._condition = Condition.UNKNOWN
            self._width = self._estimate = math.nan
            self._since_width = 0.0
            self._held_width = 0.0
            self.changes += 1

    def disable(self, reason: Reason = Reason.DEACTIVATED) -> None:
        """Stop commanding: a motion ends with ``reason``, step() returns 0 until enable()."""
        reason = Reason(reason)
        if reason is Reason.NONE:
            raise ValueError("disable() needs a reason for ending a motion, not NONE")
        with self._lock:
            self._fire(_Event.DISABLE, reason)
            self._enabled = False
            self._velocity = 0.0

    def open(self) -> Result:
        return self._command(_Event.OPEN)

    def close(self) -> Result:
        return self._command(_Event.CLOSE)

    def stop(self) -> Result:
        """Interrupt a motion; when idle, only ends a hold squeeze."""
        return self._command(_Event.STOP)

    def move_to(self, width: float) -> Result:
        """Move to ``width`` (0 <= width <= max_width); see the module docstring."""
        try:
            width = float(width)
        except (TypeError, ValueError):
            width = math.nan
        with self._lock:
            if not self._enabled:
                return Result.NOT_ACTIVE
            cfg = self._config
            if not (math.isfinite(width) and 0.0 <= width <= cfg.max_width):
                return Result.INVALID_TARGET
            if self._condition is Condition.UNKNOWN:
                return Result.STATE_UNKNOWN
            end = _condition_from_width(width, cfg)
            if end is Condition.OPEN:
                event, target = _Event.OPEN, None
            elif end is Condition.CLOSED:
                event, target = _Event.CLOSE, None
            elif abs(width - self._width) > cfg.tolerance:
                event, target = (_Event.OPEN if width > self._width else _Event.CLOSE), width
            elif self._mode is Mode.STANDBY:
                event, target = _Event.ALREADY_AT, None
            else:   # there already: the current motion ends at the next step, as reached
                event, target = (_Event.OPEN if self._mode is Mode.OPENING
                                 else _Event.CLOSE), width
            self._start(event, target)
            return Result.OK

    def get_cond(self) -> int:
        with self._lock:
            return int(self._condition) if self._enabled else ERROR

    def get_mode(self) -> int:
        with self._lock:
            return int(self._mode) if self._enabled else ERROR

    def status(self) -> GripperStatus:
        with self._lock:
            return GripperStatus(self._mode, self._condition, self._width, self._held_width,
                                 self._reason, self._velocity, self._rejected, self._motions)

    def step(self, width: float | None, dt: float) -> float:
        """Advance one cycle of ``dt`` seconds; return the velocity to command (+ opens).

        ``width`` None means no new measurement; a non-finite width is counted in
        ``rejected_widths`` and treated the same.  Raises InvalidTimeStepError, changing
        nothing, unless dt is finite and > 0.  Returns 0.0 while disabled.
        """
        if not (math.isfinite(dt) and dt > 0.0):
            raise InvalidTimeStepError(f"dt must be a finite number of seconds > 0, got {dt!r}")
        measured = width is not None and math.isfinite(width)
        with self._lock:
            if width is not None and not measured:
                self._rejected += 1
            if not self._enabled:
                return 0.0
            if measured and width is not None:     # (measured implies a width)
                self._take_width(float(width))
            else:
                self._since_width += dt
            if self._mode is not Mode.STANDBY:
                event = self._motion_event(measured)
                if event is not None:
                    self._fire(event)
            self._velocity = self._command_velocity(dt)
            self._estimate += self._velocity * dt
            self._elapsed += dt
            return self._velocity

    def _command(self, event: _Event) -> Result:
        with self._lock:
            if not self._enabled:
                return Result.NOT_ACTIVE
            if self._condition is Condition.UNKNOWN and event is not _Event.STOP:
                return Result.STATE_UNKNOWN
            self._start(event, None)
            return Result.OK

    def _start(self, event: _Event, target: float | None) -> None:
        """Fire a command's event; a motion it starts or continues heads for ``target``."""
        if self._mode is Mode.STANDBY:
            event = self._already_there(event)
        if event in (_Event.OPEN, _Event.CLOSE):
            self._target = target
        self._fire(event)

    def _already_there(self, event: _Event) -> _Event:
        """Turn open/close into "already there" when it would move nothing.

        Judged on the measured width (a max_width changed since the last open counts),
        and for closing also on a held object: the fingers cannot close further on it.
        """
        where = _condition_from_width(self._width, self._config)
        if event is _Event.OPEN and where is Condition.OPEN:
            return _Event.ALREADY_OPEN
        if event is _Event.CLOSE and (where is Condition.CLOSED or self._held_width > 0.0):
            return _Event.ALREADY_CLOSED
        return event

    def _fire(self, event: _Event, reason: Reason | None = None) -> None:
        """Apply the table's row; ``reason`` replaces the row's (disable() passes its own)."""
        try:
            row = _TRANSITIONS[(self._mode, event)]
        except KeyError:
            raise InvalidTransitionError(
                f"{event.value!r} is not allowed in mode {self._mode.name}") from None
        was = (self._mode, self._holding)
        if row.mode is not Mode.STANDBY and row.mode is not self._mode:
            self._motions += 1
            self._elapsed = 0.0
            self._stall_ref = self._width
            self._stall_since = 0.0
        if row.held is _Held.GRASP:
            self._held_width = self._width
        elif row.held is _Held.CLEAR:
            self._held_width = 0.0
        self._holding = row.held is _Held.GRASP
        if row.condition is not None:
            self._condition = row.condition
        if row.reason is not None:
            self._reason = row.reason if reason is None else reason
        self._mode = row.mode
        if (self._mode, self._holding) != was:
            self._velocity = 0.0
        self.changes += 1

    def _take_width(self, width: float) -> None:
        self._width = self._estimate = width
        self._since_width = 0.0
        if self._condition is Condition.UNKNOWN:
            self._condition = _condition_from_width(width, self._config)
            self.changes += 1

    def _motion_event(self, measured: bool) -> _Event | None:
        """The event ending the current motion this cycle, if any (in precedence order)."""
        cfg = self._config
        opening = self._mode is Mode.OPENING
        end = Condition.OPEN if opening else Condition.CLOSED
        if _condition_from_width(self._width, cfg) is end:
            return _Event.REACHED
        if self._target is not None:
            goal = self._goal(cfg)
            if (self._width >= goal - cfg.tolerance if opening
                    else self._width <= goal + cfg.tolerance):
                return _Event.TARGET_REACHED
        if measured and self._stalled(opening, cfg):
            return _Event.STALL
        if self._since_width >= cfg.width_timeout:
            return _Event.WATCHDOG
        if self._elapsed >= cfg.effective_timeout():
            return _Event.TIMEOUT
        return None

    def _stalled(self, opening: bool, cfg: GripperConfig) -> bool:
        """Whether the new width shows too little progress over the stall window."""
        progress = self._width - self._stall_ref if opening else self._stall_ref - self._width
        if progress >= cfg.stall_distance:
            self._stall_ref = self._width
            self._stall_since = self._elapsed
            return False
        return self._elapsed - self._stall_since >= cfg.stall_time

    def _goal(self, cfg: GripperConfig) -> float:
        """The width the current motion heads for (a target beyond max_width: max_width)."""
        if self._mode is Mode.OPENING:
            return cfg.max_width if self._target is None else min(self._target, cfg.max_width)
        return 0.0 if self._target is None else self._target

    def _command_velocity(self, dt: float) -> float:
        cfg = self._config
        if self._mode is Mode.OPENING:
            return _limited(cfg.grip_vel, self._goal(cfg) - self._estimate, dt)
        if self._mode is Mode.CLOSING:
            return 0.0 - _limited(cfg.grip_vel, self._estimate - self._goal(cfg), dt)
        if self._holding:
            return 0.0 - _limited(cfg.hold_vel, self._estimate, dt)
        return 0.0
