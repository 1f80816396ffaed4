"""RH_HandCtrlWrapper's per-cycle data path: ThPos/JointVel samples in, Th, JointGripVel
and GripperStatus out, around the gripper logic.

No CORBA and no clock: the component passes the samples and the times in, and writes the
buffers this module fills in place (allocated once per layout, so the 1 kHz cycle does
not allocate). Warnings about bad input are rate-limited. The gripper velocity sent is
bounded here as well as by the configuration checks: finite, and at most
min(grip_vel, speed limit) in magnitude, whatever the gripper logic computed.
"""
from __future__ import annotations

import enum
import logging
import math
from collections.abc import Sequence

import gripper_logic as gl
import rh_hardware as rh
from rh_parameters import Settings
from rtmlite.ratelimit import RateLimitedLog

log = logging.getLogger("RH_HandCtrlWrapper")   # the component's logger: its messages

STATUS_FIELDS = ("mode", "condition", "width", "held_width", "reason")
UNKNOWN_WIDTH = -1.0
WARNING_INTERVAL = 5.0
"""Seconds between two warnings about the same kind of bad input."""


class DataPath:
    """ThPos/JointVel samples -> Th, JointGripVel, GripperStatus, around the gripper logic.

    The buffers (``th``, ``joint_grip_vel``, ``status``) are allocated once per layout
    and updated in place each cycle; the component's port data objects hold the same
    lists. Times are seconds on one monotonic clock, passed in by the caller.
    """

    def __init__(self, logic: gl.GripperLogic, settings: Settings):
        self.logic = logic
        self.dropped = {"ThPos": 0, "JointVel": 0}
        self.clamped = 0
        """Gripper velocities the last line of defence had to change (it never should)."""
        self._warn = {port: RateLimitedLog(log, WARNING_INTERVAL)
                      for port in ("ThPos", "JointVel", "JointGripVel")}
        self.settings = settings
        self.layout(settings.jointnum, settings.unit)
        self.reset(0.0)

    @property
    def settings(self) -> Settings:
        return self._settings

    @settings.setter
    def settings(self, settings: Settings) -> None:
        """The configuration in force; also the bound of the gripper velocity sent:
        min(grip_vel, speed limit) [m/s]."""
        self._settings = settings
        self._velocity_bound = min(settings.gripper.grip_vel, settings.speed_limit)

    def layout(self, jointnum: int, unit: rh.LengthUnit) -> None:
        """(Re)allocate the buffers for ``jointnum`` joints; lengths in ``unit`` on the ports."""
        self.jointnum = jointnum
        self.unit = unit
        self._per_metre = unit.per_metre
        self.th = [0.0] * jointnum
        self.joint_grip_vel = [0.0] * (jointnum + 1)
        self.status = [float(gl.ERROR), float(gl.Condition.UNKNOWN), UNKNOWN_WIDTH, 0.0, 0.0]
        self._jointvel = [0.0] * jointnum
        # what each port's samples hold, for the drop warning (made here, not per sample)
        self._expected = {"ThPos": "%d joint angles + width" % jointnum,
                          "JointVel": "%d joint velocities" % jointnum}

    def reset(self, now: float) -> None:
        """Forget the inputs (at activation): no width yet, joint velocities stale, zeros out."""
        self.width: float | None = None
        self._jointvel_time = -math.inf
        self._jointvel_fresh = False
        self._mode_seen: int | None = None
        self._cond_seen: int | None = None
        self._changes_seen = -1
        self._next_status = now
        self.stop_output()

    def take_thpos(self, values: Sequence[float], now: float) -> bool:
        """A ThPos sample: copy its angles to ``th`` and its width (m) to ``width``.

        Returns False, counting and (rate-limited) warning, for a wrong length, a value
        that is not finite or one beyond rh_hardware's plausible bounds (an angle, the
        width); nothing of a dropped sample is used.
        """
        n = self.jointnum
        if len(values) != n + 1 or not self._within_bounds("ThPos", values):
            return self._drop("ThPos", values, n + 1, now)
        self.th[:] = values[:n]     # one slice store: joint_angles never sees half a sample
        self.width = values[n] / self._per_metre
        return True

    def joint_angles(self) -> list[float] | None:
        """The joint angles [rad] of the newest valid ThPos since the last reset (a copy,
        safe from another thread); None before the first one."""
        if self.width is None:
            return None
        return list(self.th)

    def take_jointvel(self, values: Sequence[float], now: float) -> bool:
        """A JointVel sample; it stays in use until ``jointvel_timeout`` after ``now``."""
        if len(values) != self.jointnum or not self._within_bounds("JointVel", values):
            return self._drop("JointVel", values, self.jointnum, now)
        self._jointvel[:] = values
        self._jointvel_time = now
        return True

    def _drop(self, port: str, values: Sequence[float], length: int, now: float) -> bool:
        """Count a sample that failed the checks and warn (rate-limited) saying why; False."""
        if len(values) != length:
            problem = "%d values, expected %d (%s)" % (len(values), length, self._expected[port])
        else:
            try:
                rh.check_finite(values, port)
                self._check_plausible(port, values)
                problem = "a value outside the plausible bounds"  # the same bounds as above
            except rh.PortDataError as err:
                problem = str(err)
        self.dropped[port] += 1
        self._warn[port].warning("%s: dropped a sample: %s; %d dropped since start",
                                 port, problem, self.dropped[port], now=now)
        return False

    def _within_bounds(self, port: str, values: Sequence[float]) -> bool:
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

    def _check_plausible(self, port: str, values: Sequence[float]) -> None:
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
        velocity = self.logic.step(width, dt)
        bound = self._velocity_bound
        if not -bound <= velocity <= bound:           # NaN fails the comparison too
            velocity = self._clamp(velocity, now)
        out[n] = velocity * self._per_metre

    def _clamp(self, velocity: float, now: float) -> float:
        """The last line of defence: whatever the logic computed, JointGripVel carries a
        finite gripper velocity within min(grip_vel, speed limit); counted and warned."""
        bound = self._velocity_bound
        sent = math.copysign(bound, velocity) if math.isfinite(velocity) else 0.0
        self.clamped += 1
        self._warn["JointGripVel"].warning(
            "JointGripVel: the gripper logic commanded %r m/s, beyond min(grip_vel, "
            "speed limit) = %g m/s: %g m/s sent; %d clamped since start",
            velocity, bound, sent, self.clamped, now=now)
        return sent

    def stop_output(self) -> None:
        """All-zero JointGripVel (activation, deactivation, abort, error)."""
        out = self.joint_grip_vel
        for i in range(len(out)):
            out[i] = 0.0

    def status_due(self, now: float) -> bool:
        """Whether GripperStatus is to be written now (a change of mode or condition, or
        the periodic tick); if so ``status`` holds the new values."""
        logic = self.logic
        periodic = now >= self._next_status
        changes = logic.changes         # no lock each cycle: mode and condition only when it moved
        if changes == self._changes_seen and not periodic:
            return False
        self._changes_seen = changes
        mode = logic.get_mode()
        cond = logic.get_cond()
        changed = mode != self._mode_seen or cond != self._cond_seen
        if not changed and not periodic:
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


def _name(enum_type: type[enum.IntEnum], value: float) -> str:
    """A code's name for log lines; -1 where the enum has none means "not active"."""
    try:
        return enum_type(int(value)).name
    except ValueError:
        return "NOT_ACTIVE" if int(value) == gl.ERROR else str(value)
