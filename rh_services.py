"""RH_HandCtrlWrapper's CORBA servants: each turns its interface's calls into the gripper
logic's commands and the logic's answers into its interface's.

- ``com_tool_ctrl`` (the spec's, :class:`ComToolCtrl`): the logic's codes as they are.
- ``RTC::Gripper`` (OpenRTM's standard, :class:`GripperService`): Open/Close, and the
  geometry from :mod:`rh_hardware`; :func:`gripper_state` for the GripperState OutPort.
- ``JARA_ARM::ManipulatorCommonInterface_Middle`` (:class:`ManipulatorMiddle`): its gripper
  operations; its arm operations belong to the RMRC component and answer NOT_IMPLEMENTED.
- ``JARA_ARM::ManipulatorCommonInterface_Common`` (:class:`ManipulatorCommon`): what the
  manipulator is, its state and alarms (:mod:`rh_common_state`), the joint angles; the
  servos and the soft limits answer NOT_IMPLEMENTED.

The logic never sees IDL, and the component only creates these and registers them.
Every command goes through :class:`Commands`, so each is logged the same way whichever
interface it came by. Lengths here are in metres, as OpenRTM's data types have them.
"""
from __future__ import annotations

import logging
from collections.abc import Callable

from omniORB import CORBA

import gripper_logic as gl
import rh_common_state as cs
import rh_hardware as rh
from rh_idl import JARA_ARM, JARA_ARM__POA, RTC__POA, _GlobalIDL__POA

log = logging.getLogger("RH_HandCtrlWrapper")   # the component's logger: its messages

class Commands:
    """The gripper commands the servants give, logged; ``move`` takes metres."""

    def __init__(self, logic: gl.GripperLogic):
        self._logic = logic

    def run(self, via: str, what: str, *args) -> gl.Result:
        """One command ("open", "close", "stop", "move" with a width), from interface ``via``."""
        logic = self._logic
        result = {"open": logic.open, "close": logic.close, "stop": logic.stop,
                  "move": logic.move_to}[what](*args)
        log.info("%s: %s%s -> %d (%s)", via, what,
                 " %.4g m" % args[0] if args else "", result, result.name)
        return result

    def cond(self) -> int:
        return self._logic.get_cond()

    def mode(self) -> int:
        return self._logic.get_mode()

    def max_width(self) -> float:
        """The max_width in force, in metres."""
        return self._logic.config.max_width

    def status(self) -> gl.GripperStatus:
        return self._logic.status()


# --- com_tool_ctrl ---------------------------------------------------------------------

class ComToolCtrl(_GlobalIDL__POA.com_tool_ctrl):
    """The spec's service: each operation returns the logic's code.

    Exceptions stop here (logged once with their traceback): commands answer
    INTERNAL_ERROR (4), queries -1, as the spec's "abnormal end".
    """

    VIA = "com_tool_ctrl"

    def __init__(self, commands: Commands):
        self._commands = commands

    def _call(self, what, failure, query=None):
        try:
            return int(query() if query else self._commands.run(self.VIA, what))
        except Exception:
            log.exception("com_tool_ctrl.%s failed", what)
            return int(failure)

    def gripper_open(self):
        return self._call("open", gl.Result.INTERNAL_ERROR)

    def gripper_close(self):
        return self._call("close", gl.Result.INTERNAL_ERROR)

    def gripper_stop(self):
        return self._call("stop", gl.Result.INTERNAL_ERROR)

    def get_cond(self):
        return self._call("get_cond", gl.ERROR, self._commands.cond)

    def get_mode(self):
        return self._call("get_mode", gl.ERROR, self._commands.mode)


# --- RTC::Gripper ----------------------------------------------------------------------

def gripper_geometry(RTC):
    """RTC::GripperGeometry of the open RH gripper, from rh_hardware's stroke and fingers.

    Frames (assumptions; the spec gives none): the gripper's origin is the middle of the
    finger bases, x along the fingers (the approach direction), y across the opening, z
    the third direction; its parent frame is the tool flange, taken to coincide with it.
    ``exterior`` is the box around both open fingers, ``interior`` the space between them
    (stroke wide), each centred along the fingers.
    """
    length, height = rh.GRIPPER_FINGER_LENGTH_M, rh.GRIPPER_FINGER_HEIGHT_M
    stroke = rh.GRIPPER_MAX_WIDTH_M

    def box(width):
        return RTC.Geometry3D(RTC.Pose3D(RTC.Point3D(length / 2.0, 0.0, 0.0),
                                         RTC.Orientation3D(0.0, 0.0, 0.0)),
                              RTC.Size3D(length, width, height))
    return RTC.GripperGeometry(box(stroke + 2.0 * rh.GRIPPER_FINGER_THICKNESS_M), box(stroke))


def gripper_state(RTC, condition: int):
    """The RTC::GripperStatus for a get_cond answer.

    MOVING, OPEN and CLOSED (also after a grasp) are themselves; INTERRUPTED (at rest
    between the ends: stopped, obstructed, or a move to a width) is OPEN, as the fingers
    stand apart and hold nothing; UNKNOWN and not active (-1) are UNKNOWN.
    """
    return {gl.Condition.MOVING: RTC.GRIPPER_STATE_MOVING,
            gl.Condition.OPEN: RTC.GRIPPER_STATE_OPEN,
            gl.Condition.INTERRUPTED: RTC.GRIPPER_STATE_OPEN,
            gl.Condition.CLOSED: RTC.GRIPPER_STATE_CLOSED}.get(condition,
                                                               RTC.GRIPPER_STATE_UNKNOWN)


class GripperService(RTC__POA.Gripper):
    """OpenRTM's RTC::Gripper: Open and Close as gripper_open and gripper_close.

    The operations return nothing, so a refusal is an exception: BAD_INV_ORDER when the
    gripper cannot move now (its position is unknown: no valid width since activation),
    INTERNAL for an unexpected error (logged).
    """

    VIA = "RTC::Gripper"

    def __init__(self, commands: Commands, RTC):
        self._commands = commands
        self._geometry = gripper_geometry(RTC)

    def _call(self, what):
        try:
            result = self._commands.run(self.VIA, what)
        except Exception:
            log.exception("RTC::Gripper.%s failed", what)
            raise CORBA.INTERNAL(0, CORBA.COMPLETED_MAYBE) from None
        if result is not gl.Result.OK:
            raise CORBA.BAD_INV_ORDER(0, CORBA.COMPLETED_NO)

    def GetGeometry(self):
        return self._geometry

    def Open(self):
        self._call("open")

    def Close(self):
        self._call("close")


# --- JARA_ARM::ManipulatorCommonInterface_Middle --------------------------------------

_JARA_CODE = {
    gl.Result.OK: JARA_ARM.OK,
    gl.Result.NOT_ACTIVE: JARA_ARM.STATUS_ERR,
    gl.Result.STATE_UNKNOWN: JARA_ARM.STATUS_ERR,
    gl.Result.INVALID_TARGET: JARA_ARM.VALUE_ERR,
}
MAX_RATIO = 100


def _returned(result: gl.Result, what: str):
    text = {gl.Result.OK: "accepted",
            gl.Result.NOT_ACTIVE: "the component is not active",
            gl.Result.STATE_UNKNOWN: "the gripper position is unknown (no valid width yet)",
            gl.Result.INVALID_TARGET: "the width is outside 0..max_width"}.get(result, result.name)
    return JARA_ARM.RETURN_ID(_JARA_CODE.get(result, JARA_ARM.NG), "%s: %s" % (what, text))


class ManipulatorMiddle(JARA_ARM__POA.ManipulatorCommonInterface_Middle):
    """JARA's MCI (middle level): openGripper, closeGripper, moveGripper(ratio) work.

    moveGripper opens to ``angleRatio`` percent of max_width (a width in whole percent:
    0.7 mm steps at 70 mm); above 100 it answers VALUE_ERR and nothing moves. Codes:
    OK accepted; STATUS_ERR the gripper cannot move now (position unknown); NG an
    unexpected error (logged). The arm operations (ARM_OPERATIONS) answer NOT_IMPLEMENTED:
    this component drives the gripper only, the arm is RMRC's. stop, pause and resume are
    arm operations too (the gripper stops through com_tool_ctrl's gripper_stop).
    """

    VIA = "JARA MCI"

    def __init__(self, commands: Commands):
        self._commands = commands

    def _call(self, what, *args):
        try:
            return _returned(self._commands.run(self.VIA, what, *args), what)
        except Exception:
            log.exception("ManipulatorCommonInterface_Middle.%s failed", what)
            return JARA_ARM.RETURN_ID(JARA_ARM.NG, "%s: internal error (logged)" % what)

    def openGripper(self):
        return self._call("open")

    def closeGripper(self):
        return self._call("close")

    def moveGripper(self, angleRatio):
        if angleRatio > MAX_RATIO:
            return JARA_ARM.RETURN_ID(JARA_ARM.VALUE_ERR, "moveGripper: angleRatio %d is "
                                      "beyond %d %%" % (angleRatio, MAX_RATIO))
        return self._call("move", self._commands.max_width() * angleRatio / MAX_RATIO)


def _hg_matrix():
    return [[0.0] * 4 for _ in range(3)]


def _limit():
    return JARA_ARM.LimitValue(0.0, 0.0)


ARM_OPERATIONS = {
    # operation -> its out parameters (placeholders: the call only says NOT_IMPLEMENTED)
    "getBaseOffset": (_hg_matrix,),
    "getFeedbackPosCartesian": (lambda: JARA_ARM.CarPosWithElbow(_hg_matrix(), 0.0, 0),),
    "getMaxSpeedCartesian": (lambda: JARA_ARM.CartesianSpeed(0.0, 0.0),),
    "getMaxSpeedJoint": (list,),
    "getMinAccelTimeCartesian": (float,),
    "getMinAccelTimeJoint": (float,),
    "getSoftLimitCartesian": (_limit, _limit, _limit),
    "getHome": (list,),
    **{name: () for name in (
        "moveLinearCartesianAbs", "moveLinearCartesianRel", "movePTPCartesianAbs",
        "movePTPCartesianRel", "movePTPJointAbs", "movePTPJointRel", "pause", "resume",
        "stop", "setAccelTimeCartesian", "setAccelTimeJoint", "setBaseOffset",
        "setControlPointOffset", "setMaxSpeedCartesian", "setMaxSpeedJoint",
        "setMinAccelTimeCartesian", "setMinAccelTimeJoint", "setSoftLimitCartesian",
        "setSpeedCartesian", "setSpeedJoint", "moveCircularCartesianAbs",
        "moveCircularCartesianRel", "setHome", "goHome")},
}


def _not_implemented(name, outs):
    def operation(self, *args):
        answer = JARA_ARM.RETURN_ID(
            JARA_ARM.NOT_IMPLEMENTED, "%s: RH_HandCtrlWrapper drives only the gripper; use "
            "the RMRC component for the arm" % name)
        return (answer,) + tuple(make() for make in outs) if outs else answer
    operation.__name__ = name
    return operation


for _name, _outs in ARM_OPERATIONS.items():
    setattr(ManipulatorMiddle, _name, _not_implemented(_name, _outs))


# --- JARA_ARM::ManipulatorCommonInterface_Common --------------------------------------

_ALARM_TYPE = {cs.AlarmType.FAULT: JARA_ARM.FAULT, cs.AlarmType.WARNING: JARA_ARM.WARNING}


def _alarm(alarm: cs.Alarm):
    return JARA_ARM.Alarm(alarm.code, _ALARM_TYPE[alarm.type], alarm.description)


class ManipulatorCommon(JARA_ARM__POA.ManipulatorCommonInterface_Common):
    """JARA's MCI (common commands), for what the gripper's component knows.

    getManipInfo: rh_hardware's manufacturer and type, ``jointnum`` axes, the execution
    rate's period in ms, isGripper. getState: the moving and alarm bits. getActiveAlarm /
    clearAlarms: the last abnormal end (:mod:`rh_common_state`). getFeedbackPosJoint: the
    angles of the newest valid ThPos (STATUS_ERR before one). servoON, servoOFF and the
    joint soft limits answer NOT_IMPLEMENTED: the arm's servos and limits belong to the
    RH unit, which this component only passes velocities to. Unexpected errors answer NG
    (logged). The servants of one port share ``alarms``.
    """

    VIA = "JARA MCI Common"

    def __init__(self, commands: Commands, alarms: cs.AlarmBook,
                 joint_angles: Callable[[], list[float] | None],
                 jointnum: Callable[[], int], rate_hz: Callable[[], float]):
        self._commands = commands
        self._alarms = alarms
        self._joint_angles = joint_angles
        self._jointnum = jointnum
        self._rate_hz = rate_hz

    def _call(self, what, answer, *placeholders):
        """``answer()`` -> (RETURN_ID, outs...); NG and the placeholders on an exception."""
        try:
            return answer()
        except Exception:
            log.exception("ManipulatorCommonInterface_Common.%s failed", what)
            failed = JARA_ARM.RETURN_ID(JARA_ARM.NG, "%s: internal error (logged)" % what)
            return (failed,) + placeholders if placeholders else failed

    def getManipInfo(self):
        def answer():
            info = JARA_ARM.ManipInfo(rh.MANIPULATOR_MANUFACTURER, rh.MANIPULATOR_TYPE,
                                      self._jointnum(), cs.command_cycle_ms(self._rate_hz()),
                                      True)
            return _ok("getManipInfo"), info
        return self._call("getManipInfo", answer, JARA_ARM.ManipInfo("", "", 0, 0, True))

    def getState(self):
        def answer():
            status = self._commands.status()
            return _ok("getState"), cs.state_word(status, self._alarms.active(status))
        return self._call("getState", answer, 0)

    def getActiveAlarm(self):
        def answer():
            alarm = self._alarms.active(self._commands.status())
            return _ok("getActiveAlarm"), [] if alarm is None else [_alarm(alarm)]
        return self._call("getActiveAlarm", answer, [])

    def clearAlarms(self):
        def answer():
            alarm = self._alarms.clear(self._commands.status())
            if alarm is not None:
                log.info("%s: clearAlarms: alarm %d (%s) cleared", self.VIA, alarm.code,
                         alarm.description)
            return JARA_ARM.RETURN_ID(JARA_ARM.OK, "clearAlarms: %s" % (
                "no alarm was active" if alarm is None else "alarm %d cleared" % alarm.code))
        return self._call("clearAlarms", answer)

    def getFeedbackPosJoint(self):
        def answer():
            angles = self._joint_angles()
            if angles is None:
                return JARA_ARM.RETURN_ID(JARA_ARM.STATUS_ERR, "getFeedbackPosJoint: no "
                                          "valid ThPos since activation"), []
            return _ok("getFeedbackPosJoint"), angles
        return self._call("getFeedbackPosJoint", answer, [])

    # The arm's servos and joint limits are the RH unit's: this component sends it
    # velocities on JointGripVel and switches nothing, so it cannot honour these.
    def servoON(self):
        return _unit_only("servoON")

    def servoOFF(self):
        return _unit_only("servoOFF")

    def getSoftLimitJoint(self):
        return _unit_only("getSoftLimitJoint"), []

    def setSoftLimitJoint(self, softLimit):
        return _unit_only("setSoftLimitJoint")


def _ok(what):
    return JARA_ARM.RETURN_ID(JARA_ARM.OK, what)


def _unit_only(what):
    return JARA_ARM.RETURN_ID(JARA_ARM.NOT_IMPLEMENTED, "%s: the arm's servos and joint "
                              "limits belong to the RH unit, not to RH_HandCtrlWrapper" % what)


def mci_providers(commands: Commands, joint_angles: Callable[[], list[float] | None],
                  jointnum: Callable[[], int], rate_hz: Callable[[], float]):
    """The MCI ports' providers: {port name: [(instance name, type name, servant)]}, one
    servant per instance name of rh_hardware's (a servant is active under one object id
    only, on OpenRTM as on rtmlite). Common's servants share one alarm book."""
    alarms = cs.AlarmBook()
    return {
        rh.MCI_PORT: [(instance, rh.MCI_TYPE, ManipulatorMiddle(commands))
                      for instance in rh.MCI_INSTANCES],
        rh.MCI_COMMON_PORT: [
            (instance, rh.MCI_COMMON_TYPE,
             ManipulatorCommon(commands, alarms, joint_angles, jointnum, rate_hz))
            for instance in rh.MCI_COMMON_INSTANCES],
    }
