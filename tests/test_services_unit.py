"""The servants of rh_services on a real GripperLogic, called in-process (no ORB round
trip; test_interfaces_e2e.py makes the same calls over CORBA): what each interface's
answers are, and the ``interfaces`` parameter."""
import logging

import pytest
from omniORB import CORBA
from rtctree.rtc import RTC

import gripper_logic as gl
import rh_hardware as rh
import rh_parameters as params
import rh_services as services
from rh_idl import JARA_ARM

DT = 0.001


@pytest.fixture
def logic():
    logic = gl.GripperLogic()
    logic.enable()
    logic.step(0.07, DT)
    return logic


@pytest.fixture
def commands(logic):
    return services.Commands(logic)


def test_com_tool_ctrl_answers_the_logics_codes(logic, commands):
    servant = services.ComToolCtrl(commands)
    assert servant.gripper_close() == gl.Result.OK
    assert (servant.get_mode(), servant.get_cond()) == (gl.Mode.CLOSING, gl.Condition.MOVING)
    assert servant.gripper_stop() == gl.Result.OK
    logic.disable()
    assert (servant.gripper_open(), servant.get_cond()) == (gl.Result.NOT_ACTIVE, gl.ERROR)


def test_every_command_is_logged_with_its_interface(commands, caplog):
    with caplog.at_level(logging.INFO, "RH_HandCtrlWrapper"):
        services.ManipulatorMiddle(commands).moveGripper(50)
    assert "JARA MCI: move 0.035 m -> 0 (OK)" in caplog.text


def test_gripper_open_and_close_or_bad_inv_order(commands):
    servant = services.GripperService(commands, RTC)
    servant.Close()
    assert commands.mode() == gl.Mode.CLOSING
    servant.Open()
    assert commands.mode() == gl.Mode.OPENING
    unknown = gl.GripperLogic()
    unknown.enable()                     # no width yet: the position is unknown
    with pytest.raises(CORBA.BAD_INV_ORDER):
        services.GripperService(services.Commands(unknown), RTC).Open()


def test_geometry_is_the_stroke_between_the_fingers():
    geometry = services.gripper_geometry(RTC)
    assert geometry.interior.size.w == rh.GRIPPER_MAX_WIDTH_M
    assert geometry.exterior.size.w == pytest.approx(
        rh.GRIPPER_MAX_WIDTH_M + 2 * rh.GRIPPER_FINGER_THICKNESS_M)
    for box in (geometry.interior, geometry.exterior):
        assert box.size.l == rh.GRIPPER_FINGER_LENGTH_M
        assert box.size.h == rh.GRIPPER_FINGER_HEIGHT_M
        assert box.pose.position.x == rh.GRIPPER_FINGER_LENGTH_M / 2


@pytest.mark.parametrize("condition, state", [
    (gl.Condition.OPEN, "GRIPPER_STATE_OPEN"), (gl.Condition.CLOSED, "GRIPPER_STATE_CLOSED"),
    (gl.Condition.MOVING, "GRIPPER_STATE_MOVING"),
    (gl.Condition.INTERRUPTED, "GRIPPER_STATE_OPEN"),
    (gl.Condition.UNKNOWN, "GRIPPER_STATE_UNKNOWN"), (gl.ERROR, "GRIPPER_STATE_UNKNOWN")])
def test_gripper_state_of_each_condition(condition, state):
    assert services.gripper_state(RTC, int(condition)) is getattr(RTC, state)


def test_move_gripper_is_a_ratio_of_max_width_in_force(logic, commands):
    logic.configure(gl.GripperConfig(max_width=0.05))
    mci = services.ManipulatorMiddle(commands)
    answer = mci.moveGripper(40)
    assert answer.id == JARA_ARM.OK
    width = 0.07
    while logic.get_mode() != gl.Mode.STANDBY:
        width += logic.step(width, DT) * DT
    assert width == pytest.approx(0.02, abs=logic.config.tolerance)


@pytest.mark.parametrize("ratio", [101, 150, 2 ** 32 - 1])
def test_move_gripper_beyond_100_is_a_value_error_and_moves_nothing(logic, commands, ratio):
    before = logic.status()
    answer = services.ManipulatorMiddle(commands).moveGripper(ratio)
    assert answer.id == JARA_ARM.VALUE_ERR and str(ratio) in answer.comment
    assert logic.status() == before
    assert logic.step(0.07, DT) == 0.0


def test_mci_gripper_codes():
    unknown = gl.GripperLogic()
    mci = services.ManipulatorMiddle(services.Commands(unknown))
    assert mci.openGripper().id == JARA_ARM.STATUS_ERR          # not active
    unknown.enable()
    assert mci.closeGripper().id == JARA_ARM.STATUS_ERR         # position unknown
    unknown.step(0.03, DT)
    assert mci.moveGripper(0).id == JARA_ARM.OK


def test_every_arm_operation_of_the_idl_answers_not_implemented(commands):
    iface = JARA_ARM.ManipulatorCommonInterface_Middle
    declared = {name[3:]: getattr(iface, name) for name in dir(iface) if name.startswith("_d_")}
    arm = set(declared) - {"openGripper", "closeGripper", "moveGripper"}
    assert arm == set(services.ARM_OPERATIONS)
    mci = services.ManipulatorMiddle(commands)
    for name in sorted(arm):
        ins, outs = declared[name][0], declared[name][1]
        answer = getattr(mci, name)(*[None] * len(ins))
        if len(outs) > 1:                # RETURN_ID and the out parameters
            assert len(answer) == len(outs)
            answer = answer[0]
        assert answer.id == JARA_ARM.NOT_IMPLEMENTED and "RMRC" in answer.comment
    assert commands.mode() == gl.Mode.STANDBY


@pytest.mark.parametrize("text, offered", [
    ("gripper,mci", {"gripper", "mci"}), (" mci ", {"mci"}), ("gripper", {"gripper"}),
    ("none", set()), ("", set())])
def test_interfaces_parameter(text, offered):
    assert params.parse_value("interfaces", text) == offered


def test_interfaces_parameter_refuses_unknown_names():
    with pytest.raises(params.SettingsError, match="unknown interface ros"):
        params.parse_value("interfaces", "gripper,ros")


def test_all_interfaces_by_default():
    assert params.parse_settings(params.DEFAULT_RAW).interfaces == {"gripper", "mci"}


# ---- the component takes ``interfaces`` once, at creation -------------------------------

def _component_with(interfaces):
    import RH_HandCtrlWrapper as w
    comp = w.RH_HandCtrlWrapper(None)
    comp._holders[params.PARAMETER_NAMES.index("interfaces")][0] = interfaces
    return comp


def test_the_interfaces_at_creation_decide(caplog):
    assert _component_with("mci")._take_init_parameters().interfaces == {"mci"}
    with caplog.at_level(logging.ERROR, "RH_HandCtrlWrapper"):
        settings = _component_with("ros")._take_init_parameters()
    assert settings.interfaces == {"gripper", "mci"}
    assert "configuration refused, interfaces=gripper,mci stays in force" in caplog.text


def test_a_later_change_of_interfaces_waits_for_the_next_creation(caplog):
    comp = _component_with("gripper,mci")
    comp._take_init_parameters()
    comp._holders[params.PARAMETER_NAMES.index("interfaces")][0] = "none"
    with caplog.at_level(logging.INFO, "RH_HandCtrlWrapper"):
        assert comp._take_configuration(activation=True)
    assert comp._in_force["interfaces"] == "gripper,mci"
    assert comp._settings.interfaces == {"gripper", "mci"}
    assert "interfaces=none applies only when the component is created" in caplog.text


# ---- JARA MCI Common ------------------------------------------------------------------

def common_servant(commands, angles=None, rate=1000.0):
    return services.mci_providers(commands, lambda: angles, lambda: 6,
                                  lambda: rate)[rh.MCI_COMMON_PORT]


def test_mci_providers_one_servant_per_instance_name(commands):
    providers = services.mci_providers(commands, lambda: None, lambda: 6, lambda: 1000.0)
    for port, type_name, instances in ((rh.MCI_PORT, rh.MCI_TYPE, rh.MCI_INSTANCES),
                                       (rh.MCI_COMMON_PORT, rh.MCI_COMMON_TYPE,
                                        rh.MCI_COMMON_INSTANCES)):
        assert [(i, t) for i, t, _ in providers[port]] == [(i, type_name) for i in instances]
        assert len({id(s) for _, _, s in providers[port]}) == len(instances)


def test_mci_common_manip_info_state_and_feedback(logic, commands):
    (_, _, common), (_, _, other) = common_servant(commands, angles=[0.5] * 6, rate=500.0)
    answer, info = common.getManipInfo()
    assert answer.id == JARA_ARM.OK
    assert (info.manufactur, info.type) == (rh.MANIPULATOR_MANUFACTURER, rh.MANIPULATOR_TYPE)
    assert (info.axisNum, info.cmdCycle, info.isGripper) == (6, 2, True)
    assert common.getState()[1] == 0
    assert commands.run("test", "close") == gl.Result.OK
    assert common.getState()[1] == JARA_ARM.CONST_BINARY_00000010          # moving
    answer, angles = common.getFeedbackPosJoint()
    assert (answer.id, angles) == (JARA_ARM.OK, [0.5] * 6)
    (_, _, empty), _ = common_servant(commands)
    assert empty.getFeedbackPosJoint()[0].id == JARA_ARM.STATUS_ERR       # no ThPos yet


def test_mci_common_alarm_of_an_obstruction_until_cleared_by_either_servant(logic, commands):
    (_, _, common), (_, _, other) = common_servant(commands)
    logic.step(0.01, DT)                  # the fingers at 10 mm
    assert commands.run("test", "open") == gl.Result.OK
    while logic.get_mode() != gl.Mode.STANDBY:
        logic.step(0.01, DT)              # they do not move: an obstruction
    answer, alarms = common.getActiveAlarm()
    assert answer.id == JARA_ARM.OK and len(alarms) == 1
    assert (alarms[0].code, alarms[0].type) == (gl.Reason.OBSTRUCTION, JARA_ARM.WARNING)
    assert "obstruction" in alarms[0].description
    assert other.getState()[1] == JARA_ARM.CONST_BINARY_00000100        # alarmed
    assert other.clearAlarms().id == JARA_ARM.OK                        # the shared book
    assert common.getActiveAlarm()[1] == [] and common.getState()[1] == 0
    assert "no alarm" in common.clearAlarms().comment


def test_mci_common_servos_and_soft_limits_are_the_units(commands):
    (_, _, common), _ = common_servant(commands)
    for answer in (common.servoON(), common.servoOFF(), common.getSoftLimitJoint()[0],
                   common.setSoftLimitJoint([])):
        assert answer.id == JARA_ARM.NOT_IMPLEMENTED and "RH unit" in answer.comment
    assert common.getSoftLimitJoint()[1] == []


def test_every_common_operation_of_the_idl_is_answered(commands):
    iface = JARA_ARM.ManipulatorCommonInterface_Common
    declared = {name[3:] for name in dir(iface) if name.startswith("_d_")}
    assert len(declared) == 9
    assert all(callable(getattr(services.ManipulatorCommon, name)) for name in declared)


def test_mci_common_answers_ng_on_an_unexpected_error(commands, caplog):
    def broken():
        raise RuntimeError("no rate")
    common = services.ManipulatorCommon(commands, services.cs.AlarmBook(), lambda: None,
                                        lambda: 6, broken)
    with caplog.at_level(logging.ERROR, "RH_HandCtrlWrapper"):
        answer, info = common.getManipInfo()
    assert answer.id == JARA_ARM.NG and info.isGripper
    assert "getManipInfo failed" in caplog.text
