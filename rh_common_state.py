"""What JARA's MCI Common interface reports of the gripper, without CORBA: the state word
(``getState``), the alarm of the last abnormal end (``getActiveAlarm``, ``clearAlarms``)
and the command cycle (``getManipInfo``). :mod:`rh_services` turns these into IDL values.

An alarm is the last motion's abnormal end (:data:`ALARMS`: obstruction, timeout,
watchdog), with the GripperStatus reason code as its code. It stays active until
``clearAlarms`` or until the next motion starts, whichever comes first; a command that
moves nothing (open while open) leaves it. Nothing here reads a clock or does I/O; the
gripper logic's :class:`gripper_logic.GripperStatus` is the only input.
"""
from __future__ import annotations

import enum
import math
import threading
import types
from collections.abc import Mapping
from dataclasses import dataclass

import gripper_logic as gl

__all__ = ["ALARMED", "ALARMS", "BUFFER_FULL", "MOVING", "SERVO_ON", "Alarm", "AlarmBook",
           "AlarmType", "command_cycle_ms", "state_word"]

# The bits of the state word, as JARA's IDL numbers them (CONST_BINARY_0000000x).
SERVO_ON = 0x01
"""Never set: the arm's servos belong to the RH unit, which this component does not switch."""
MOVING = 0x02
"""A gripper motion is under way (mode opening or closing)."""
ALARMED = 0x04
"""An alarm is active (:class:`AlarmBook`)."""
BUFFER_FULL = 0x08
"""Never set: the gripper takes one command at a time and queues none."""


class AlarmType(enum.Enum):
    """JARA_ARM::AlarmType, by name (the servant maps it to the IDL's enum)."""

    FAULT = "FAULT"
    WARNING = "WARNING"


@dataclass(frozen=True)
class Alarm:
    """One alarm: ``code`` is the GripperStatus reason code of the end it reports."""

    code: int
    type: AlarmType
    description: str


ALARMS: Mapping[gl.Reason, Alarm] = types.MappingProxyType({
    gl.Reason.OBSTRUCTION: Alarm(int(gl.Reason.OBSTRUCTION), AlarmType.WARNING,
                                 "obstruction: the fingers stopped while opening"),
    gl.Reason.TIMEOUT: Alarm(int(gl.Reason.TIMEOUT), AlarmType.WARNING,
                             "timeout: the motion did not end within its timeout"),
    gl.Reason.WATCHDOG: Alarm(int(gl.Reason.WATCHDOG), AlarmType.FAULT,
                              "watchdog: no valid width from the unit for width_timeout"),
})
"""The abnormal ends and their alarms. A grasp, a stop, a reversal and a deactivation are
normal ends, and raise none."""


class AlarmBook:
    """The active alarm, judged from the logic's status when asked, and what was cleared.

    One end of a motion is told from the next by ``status.motions``; clearing remembers
    the motion whose end was cleared. Safe to call from several ORB threads.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._cleared: int | None = None   # status.motions of the end last cleared

    def active(self, status: gl.GripperStatus) -> Alarm | None:
        """The alarm of the last end, unless cleared or a motion is under way."""
        if status.mode is not gl.Mode.STANDBY:
            return None
        alarm = ALARMS.get(status.reason)
        with self._lock:
            if alarm is None or self._cleared == status.motions:
                return None
        return alarm

    def clear(self, status: gl.GripperStatus) -> Alarm | None:
        """Clear the active alarm; the one cleared (None: there was none)."""
        alarm = self.active(status)
        if alarm is not None:
            with self._lock:
                self._cleared = status.motions
        return alarm


def state_word(status: gl.GripperStatus, alarm: Alarm | None) -> int:
    """getState's word: :data:`MOVING` while a motion is under way, :data:`ALARMED` while
    ``alarm`` is active; :data:`SERVO_ON` and :data:`BUFFER_FULL` are never set."""
    word = MOVING if status.mode is not gl.Mode.STANDBY else 0
    return word | (ALARMED if alarm is not None else 0)


def command_cycle_ms(rate_hz: float) -> int:
    """getManipInfo's command cycle [ms] at an execution rate: the period, rounded, at
    least 1 (the IDL's unsigned whole milliseconds); 0 for no usable rate."""
    if not (math.isfinite(rate_hz) and rate_hz > 0.0):
        return 0
    return max(1, round(1000.0 / rate_hz))
