"""The RH manipulation unit as data, and the contract of its ports.

What the unit IS: its joints and their limits, its links, the gripper's stroke and speed
limit, the bounds of plausible port data, :class:`LengthUnit`; and the port layouts
(split/join/check functions, :class:`PortDataError`) and the names of the service ports
(:data:`SERVICE_PORT` and the rest of that section). Nothing here knows CORBA, the
gripper state machine or a hardware backend (:mod:`rh_unit`).

Internally every length is in metres and every angle in radians; :class:`LengthUnit`
converts at the port boundary, because the spec says the port lengths "will be changed
to mm".

Assumptions (the spec gives none of these): the joint limits in :data:`RH_JOINTS`, the
gripper speed limit :data:`GRIPPER_SPEED_LIMIT_M_S`, the finger size
(:data:`GRIPPER_FINGER_LENGTH_M` and the two beside it), the limits of joints beyond J6
(:func:`joints_for`), the largest arm :data:`MAX_JOINTNUM`, and the bounds of plausible
port data (:data:`PLAUSIBLE_ANGLE_RAD`, :data:`PLAUSIBLE_JOINT_SPEED_RAD_S`,
:data:`PLAUSIBLE_WIDTH_MARGIN_M`, see :func:`check_magnitude`, :func:`check_width`).
"""
from __future__ import annotations

import enum
import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass
from typing import SupportsIndex

__all__ = [
    "GRIP_FORCE_N", "GRIPPER_FINGER_HEIGHT_M", "GRIPPER_FINGER_LENGTH_M",
    "GRIPPER_FINGER_THICKNESS_M", "GRIPPER_MAX_WIDTH_M", "GRIPPER_SPEED_LIMIT_M_S", "Joint",
    "LINK_LENGTHS_MM", "LengthUnit", "MAX_JOINTNUM", "PLAUSIBLE_ANGLE_RAD",
    "PLAUSIBLE_JOINT_SPEED_RAD_S", "PER_METRE", "PLAUSIBLE_WIDTH_MARGIN_M", "PortDataError",
    "DATA_PORTS", "DataPort", "GRIPPER_INSTANCE", "GRIPPER_PORT", "GRIPPER_TYPE",
    "MANIPULATOR_MANUFACTURER", "MANIPULATOR_TYPE", "MCI_COMMON_INSTANCES", "MCI_COMMON_PORT",
    "MCI_COMMON_TYPE", "MCI_INSTANCE", "MCI_INSTANCES", "MCI_PORT", "MCI_TYPE",
    "RHHardwareError", "RH_JOINTS", "SERVICE_INSTANCE", "SERVICE_PORT", "SERVICE_PORTS",
    "SERVICE_TYPE", "STATE_PORT", "STATUS_PORT", "ServicePort",
    "check_finite", "check_jointnum", "check_length",
    "check_magnitude", "check_width", "join_joint_grip_vel", "join_thpos", "joints_for",
    "split_joint_grip_vel", "split_thpos",
]


# --- errors ---------------------------------------------------------------------------

class RHHardwareError(Exception):
    """Base of every error this module and :mod:`rh_unit` raise on purpose."""


class PortDataError(RHHardwareError, ValueError):
    """Port data of the wrong length or with non-finite values."""


# --- the unit as data -----------------------------------------------------------------

@dataclass(frozen=True)
class Joint:
    """One arm joint: ``kind`` is "turn" (about the link axis) or "bend"; limits in rad."""

    name: str
    kind: str
    lower_limit: float
    upper_limit: float

    def __post_init__(self) -> None:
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
# Assumptions (not in the spec, which gives only the stroke): the size of one finger, for
# RTC::Gripper's GetGeometry. Length along the approach direction, thickness across the
# opening, height the third direction.
GRIPPER_FINGER_LENGTH_M = 0.04
GRIPPER_FINGER_THICKNESS_M = 0.01
GRIPPER_FINGER_HEIGHT_M = 0.02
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


def check_jointnum(jointnum: SupportsIndex) -> int:
    """jointnum as an int >= 1; configuration errors are ValueError, not PortDataError."""
    if isinstance(jointnum, bool):
        raise TypeError(f"jointnum must be an integer, got {jointnum!r}")
    number = operator.index(jointnum)
    if number < 1:
        raise ValueError(f"jointnum must be >= 1, got {number}")
    if number > MAX_JOINTNUM:
        raise ValueError(f"jointnum must be <= {MAX_JOINTNUM}, got {number}")
    return number


def joints_for(jointnum: int) -> tuple[Joint, ...]:
    """The first ``jointnum`` joints of the RH arm; joints beyond J6 (an arm the spec allows
    but does not describe) are taken as turn joints limited to ±π."""
    jointnum = check_jointnum(jointnum)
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
        if isinstance(text, LengthUnit):
            return text
        try:
            return cls(text.strip())
        except (AttributeError, ValueError):
            raise ValueError(f"unknown length unit {text!r}; expected 'm' or 'mm'") from None

    @property
    def per_metre(self) -> float:
        """How many of this unit make one metre."""
        return PER_METRE[self.value]

    def to_metres(self, value: float) -> float:
        return value / self.per_metre

    def from_metres(self, value: float) -> float:
        return value * self.per_metre


PER_METRE = {"m": 1.0, "cm": 100.0, "mm": 1000.0}
"""How many of each length unit make a metre: length_unit's two and what people type."""


# --- the service ports ----------------------------------------------------------------

SERVICE_PORT = "ComRHHandWrap"
"""The component's service port, providing the com_tool_ctrl interface."""
SERVICE_TYPE = "com_tool_ctrl"
"""The provided interface's type name (the IDL interface)."""
SERVICE_INSTANCE = "com_tool_ctrl"
"""The provider's interface instance name. rtcon pairs service ports by instance name, so
an RMRC-side consumer must use the same one (or an explicit mapping, README)."""
GRIPPER_PORT = "Gripper"
"""The RTC::Gripper provider's port (beyond the spec)."""
GRIPPER_TYPE = "RTC::Gripper"
GRIPPER_INSTANCE = "Gripper"
STATE_PORT = "GripperState"
"""The OutPort of RTC::GripperState samples."""
STATUS_PORT = "GripperStatus"
"""The OutPort of GripperStatus samples: mode, condition, width, held width, reason."""
MCI_PORT = "ManipulatorCommonInterface_Middle"
"""The JARA MCI Middle provider's port (beyond the spec)."""
MCI_TYPE = "JARA_ARM::ManipulatorCommonInterface_Middle"
MCI_INSTANCE = "ManipulatorCommonInterface_Middle"
MCI_INSTANCES = (MCI_INSTANCE, "JARA_ARM_ManipulatorCommonInterface_Middle")
"""The instance names the Middle provider is published under: the interface name, and
RTCBuilder's ``<module>_<interface>``, which the MCI clients it generates give their
consumer. rtcon pairs a consumer only with a provider of its own instance name, and an
OpenRTM consumer looks its reference up under ``port.<type>.<its instance name>``."""
MCI_COMMON_PORT = "ManipulatorCommonInterface_Common"
"""The JARA MCI Common provider's port (beyond the spec; offered with Middle)."""
MCI_COMMON_TYPE = "JARA_ARM::ManipulatorCommonInterface_Common"
MCI_COMMON_INSTANCES = ("ManipulatorCommonInterface_Common",
                        "JARA_ARM_ManipulatorCommonInterface_Common")
"""As :data:`MCI_INSTANCES`, for Common."""
MANIPULATOR_MANUFACTURER = "NEDO Intelligent RT Software Project"
MANIPULATOR_TYPE = "RH manipulation unit (Reference Hardware)"
"""What MCI Common's getManipInfo names (assumptions: the spec names the project that made
the Reference Hardware, and no maker or model)."""


@dataclass(frozen=True)
class ServicePort:
    """A provided service port as data: its name, the interface's type name, the instance
    names its provider is published under (the first is the main one), the IDL file that
    declares the interface (in ``idl/``), and the ``interfaces`` option that offers it
    (None: always, the spec's)."""

    name: str
    type_name: str
    instances: tuple[str, ...]
    idl_file: str
    offered_by: str | None


SERVICE_PORTS: tuple[ServicePort, ...] = (
    ServicePort(SERVICE_PORT, SERVICE_TYPE, (SERVICE_INSTANCE,), "ComToolCtrl.idl", None),
    ServicePort(GRIPPER_PORT, GRIPPER_TYPE, (GRIPPER_INSTANCE,), "Gripper.idl", "gripper"),
    ServicePort(MCI_PORT, MCI_TYPE, MCI_INSTANCES, "ManipulatorCommonInterface_Middle.idl",
                "mci"),
    ServicePort(MCI_COMMON_PORT, MCI_COMMON_TYPE, MCI_COMMON_INSTANCES,
                "ManipulatorCommonInterface_Common.idl", "mci"),
)
"""The component's service ports, in the order it registers them (for RTC.xml and the
tools)."""


@dataclass(frozen=True)
class DataPort:
    """A data port as data: its name, ``"in"`` or ``"out"``, the OpenRTM data type, its
    length (``n`` = jointnum; ``-`` for a type that is not a sequence), what it carries,
    and the ``interfaces`` option that offers it (None: always)."""

    name: str
    direction: str
    type_name: str
    length: str
    description: str
    offered_by: str | None = None


DATA_PORTS: tuple[DataPort, ...] = (
    DataPort("JointVel", "in", "RTC::TimedDoubleSeq", "n",
             "joint angular velocities [rad/s], from RMRC"),
    DataPort("ThPos", "in", "RTC::TimedDoubleSeq", "n+1",
             "joint angles J1..Jn [rad], then the gripper opening width [length_unit]"),
    DataPort("Th", "out", "RTC::TimedDoubleSeq", "n",
             "the joint angles of the newest valid ThPos, with its timestamp (to RMRC)"),
    DataPort("JointGripVel", "out", "RTC::TimedDoubleSeq", "n+1",
             "the joint velocities of the newest valid JointVel, then the gripper open/close "
             "velocity [length_unit/s] (+ opens)"),
    DataPort(STATUS_PORT, "out", "RTC::TimedDoubleSeq", "5",
             "mode, condition, width (-1 unknown), held width (0 none), reason"),
    DataPort(STATE_PORT, "out", "RTC::GripperState", "-",
             "OpenRTM's RTC::GripperState, written with GripperStatus", "gripper"),
)
"""The component's data ports, in the order it adds them (for RTC.xml and the tools)."""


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


def check_length(values: Sequence[float], expected: int, port_name: str, what: str) -> None:
    if len(values) != expected:
        raise PortDataError(f"{port_name}: expected {expected} values ({what}), "
                            f"got {len(values)}")


def split_thpos(values: Sequence[float], jointnum: int,
                unit: LengthUnit | str = LengthUnit.METRE) -> tuple[tuple[float, ...], float]:
    """ThPos (J1..Jn angles [rad], then width [unit]) -> (angles, width [m])."""
    jointnum = check_jointnum(jointnum)
    check_length(values, jointnum + 1, "ThPos", f"{jointnum} joint angles + width")
    unit = LengthUnit.parse(unit)
    return tuple(float(v) for v in values[:jointnum]), unit.to_metres(float(values[jointnum]))


def join_thpos(joint_angles: Sequence[float], width: float, jointnum: int,
               unit: LengthUnit | str = LengthUnit.METRE) -> list[float]:
    """(angles [rad], width [m]) -> ThPos data, as the simulated unit's component sends it."""
    jointnum = check_jointnum(jointnum)
    check_length(joint_angles, jointnum, "joint angles", f"jointnum={jointnum}")
    unit = LengthUnit.parse(unit)
    return [float(v) for v in joint_angles] + [unit.from_metres(float(width))]


def join_joint_grip_vel(joint_velocities: Sequence[float], gripper_velocity: float,
                        jointnum: int, unit: LengthUnit | str = LengthUnit.METRE) -> list[float]:
    """(joint velocities [rad/s], gripper velocity [m/s]) -> JointGripVel data."""
    jointnum = check_jointnum(jointnum)
    check_length(joint_velocities, jointnum, "JointVel", f"jointnum={jointnum}")
    unit = LengthUnit.parse(unit)
    return [float(v) for v in joint_velocities] + [unit.from_metres(float(gripper_velocity))]


def split_joint_grip_vel(values: Sequence[float], jointnum: int,
                         unit: LengthUnit | str = LengthUnit.METRE
                         ) -> tuple[tuple[float, ...], float]:
    """JointGripVel data -> (joint velocities [rad/s], gripper velocity [m/s])."""
    jointnum = check_jointnum(jointnum)
    check_length(values, jointnum + 1, "JointGripVel",
                  f"{jointnum} joint velocities + gripper velocity")
    unit = LengthUnit.parse(unit)
    return tuple(float(v) for v in values[:jointnum]), unit.to_metres(float(values[jointnum]))
