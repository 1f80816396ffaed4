"""rh_hardware: the unit as data, port layouts and units."""
import math

import pytest
from hypothesis import given, strategies as st

import rh_hardware as rh
from rh_hardware import LengthUnit, PortDataError

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
units = st.sampled_from(list(LengthUnit))


# --- the unit as data -----------------------------------------------------------------

def test_joints_are_the_specs_six_in_order():
    assert [(j.name, j.kind) for j in rh.RH_JOINTS] == [
        ("J1", "turn"), ("J2", "bend"), ("J3", "bend"),
        ("J4", "turn"), ("J5", "bend"), ("J6", "turn")]


def test_joint_limits_are_symmetric_and_within_a_turn():
    for joint in rh.RH_JOINTS:
        assert joint.lower_limit == -joint.upper_limit
        assert 0 < joint.upper_limit <= math.pi


def test_dimensions_follow_the_spec():
    assert rh.LINK_LENGTHS_MM == (250.0, 250.0, 200.0, 55.0)
    assert sum(rh.LINK_LENGTHS_MM) == 755.0  # the spec's total length
    assert rh.GRIPPER_MAX_WIDTH_M == 0.07
    assert rh.GRIP_FORCE_N == 10.0
    assert rh.GRIPPER_SPEED_LIMIT_M_S > 0.01  # the default grip_vel must not be clamped


@pytest.mark.parametrize("kind, lower, upper", [
    ("twist", -1.0, 1.0), ("turn", 1.0, 1.0), ("bend", 1.0, -1.0), ("turn", -math.inf, 1.0),
])
def test_joint_rejects_bad_kind_or_limits(kind, lower, upper):
    with pytest.raises(ValueError, match="joint J9"):
        rh.Joint("J9", kind, lower, upper)


def test_joints_for_fewer_joints_takes_the_first_ones():
    assert rh.joints_for(3) == rh.RH_JOINTS[:3]


def test_joints_for_more_than_six_adds_turn_joints_of_plus_minus_pi():
    joints = rh.joints_for(8)
    assert joints[:6] == rh.RH_JOINTS
    assert joints[6:] == (rh.Joint("J7", "turn", -math.pi, math.pi),
                          rh.Joint("J8", "turn", -math.pi, math.pi))


@pytest.mark.parametrize("jointnum, error", [(0, ValueError), (-1, ValueError),
                                             (True, TypeError), (6.0, TypeError)])
def test_joints_for_rejects_bad_jointnum(jointnum, error):
    with pytest.raises(error, match="jointnum|integer"):
        rh.joints_for(jointnum)


# --- units ----------------------------------------------------------------------------

@pytest.mark.parametrize("text, unit", [
    ("m", LengthUnit.METRE), ("mm", LengthUnit.MILLIMETRE), (" mm ", LengthUnit.MILLIMETRE),
    (LengthUnit.MILLIMETRE, LengthUnit.MILLIMETRE),
])
def test_length_unit_parse(text, unit):
    assert LengthUnit.parse(text) is unit


@pytest.mark.parametrize("text", ["M", "Mm", "MM", "cm", "", "metre", None, 1000])
def test_length_unit_parse_rejects_others(text):
    with pytest.raises(ValueError, match="expected 'm' or 'mm'"):
        LengthUnit.parse(text)


def test_length_unit_conversions():
    assert LengthUnit.METRE.to_metres(0.03) == 0.03
    assert LengthUnit.METRE.from_metres(0.07) == 0.07
    assert LengthUnit.MILLIMETRE.to_metres(30.0) == pytest.approx(0.03, abs=1e-15)
    assert LengthUnit.MILLIMETRE.from_metres(0.07) == pytest.approx(70.0, abs=1e-12)


@given(finite, units)
def test_length_unit_round_trip(metres, unit):
    assert unit.to_metres(unit.from_metres(metres)) == pytest.approx(metres, rel=1e-12,
                                                                        abs=1e-15)


# --- port layouts ---------------------------------------------------------------------

def test_split_thpos_separates_angles_and_width():
    angles, width = rh.split_thpos([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.03], 6)
    assert angles == (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    assert width == 0.03


def test_split_thpos_converts_a_width_in_mm_to_metres():
    angles, width = rh.split_thpos([0.5, 30.0], 1, unit="mm")
    assert angles == (0.5,)
    assert width == pytest.approx(0.03, abs=1e-15)


@pytest.mark.parametrize("length", [0, 6, 8])
def test_split_thpos_wrong_length_says_expected_and_got(length):
    with pytest.raises(PortDataError, match=rf"ThPos: expected 7 .* got {length}") as info:
        rh.split_thpos([0.0] * length, 6)
    assert isinstance(info.value, ValueError) and isinstance(info.value, rh.RHHardwareError)


def test_split_thpos_bad_jointnum_is_a_configuration_error():
    with pytest.raises(ValueError, match="jointnum must be >= 1") as info:
        rh.split_thpos([0.0], 0)
    assert not isinstance(info.value, PortDataError)


def test_join_joint_grip_vel_appends_the_gripper_velocity():
    assert rh.join_joint_grip_vel([1.0, -2.0, 3.0], -0.01, 3) == [1.0, -2.0, 3.0, -0.01]


def test_join_joint_grip_vel_converts_the_velocity_to_mm():
    data = rh.join_joint_grip_vel([0.0] * 6, 0.01, 6, unit=LengthUnit.MILLIMETRE)
    assert len(data) == 7
    assert data[6] == pytest.approx(10.0, abs=1e-12)


@pytest.mark.parametrize("length", [5, 7])
def test_join_joint_grip_vel_wrong_length(length):
    with pytest.raises(PortDataError, match=rf"JointVel: expected 6 .* got {length}"):
        rh.join_joint_grip_vel([0.0] * length, 0.0, 6)


def test_join_thpos_and_split_joint_grip_vel_check_lengths():
    with pytest.raises(PortDataError, match="expected 2 .* got 1"):
        rh.join_thpos([0.0], 0.0, 2)
    with pytest.raises(PortDataError, match="JointGripVel: expected 3 .* got 2"):
        rh.split_joint_grip_vel([0.0, 0.0], 2)


@given(st.integers(1, 20).flatmap(
    lambda n: st.tuples(st.just(n), st.lists(finite, min_size=n, max_size=n), finite, units)))
def test_port_layouts_round_trip(case):
    jointnum, joints, length_value, unit = case
    thpos = rh.join_thpos(joints, length_value, jointnum, unit)
    assert len(thpos) == jointnum + 1
    angles, width = rh.split_thpos(thpos, jointnum, unit)
    assert angles == tuple(joints)
    assert width == pytest.approx(length_value, rel=1e-12, abs=1e-15)
    data = rh.join_joint_grip_vel(joints, length_value, jointnum, unit)
    assert len(data) == jointnum + 1
    velocities, gripper_velocity = rh.split_joint_grip_vel(data, jointnum, unit)
    assert velocities == tuple(joints)
    assert gripper_velocity == pytest.approx(length_value, rel=1e-12, abs=1e-15)


def test_check_finite_accepts_finite_numbers():
    rh.check_finite([0.0, -1.5, 3, 1e300], "JointVel")


@pytest.mark.parametrize("values, index", [
    ([0.0, math.nan, math.inf], 1), ([math.inf], 0), ([0.0, 0.0, -math.inf], 2),
])
def test_check_finite_names_port_and_first_bad_index(values, index):
    with pytest.raises(PortDataError, match=rf"ThPos\[{index}\] is not finite"):
        rh.check_finite(values, "ThPos")


def test_check_finite_rejects_non_numbers():
    with pytest.raises(PortDataError, match=r"JointVel\[1\] is not a number"):
        rh.check_finite([0.0, "1.0"], "JointVel")


# --- the bounds of plausible data ---------------------------------------------------

@pytest.mark.parametrize("values, index", [([0.0, 7.0, 0.0], 1), ([-1e300], 0)])
def test_check_magnitude_names_the_first_value_beyond_the_bound(values, index):
    with pytest.raises(rh.PortDataError, match=r"JointVel\[%d\] = .* beyond the plausible" % index):
        rh.check_magnitude(values, "JointVel", 2 * math.pi)
    rh.check_magnitude([2 * math.pi, -2 * math.pi, 0.0], "JointVel", 2 * math.pi)
    rh.check_magnitude([0.0, 1e300], "ThPos", 1.0, count=1)   # only the first count values


@pytest.mark.parametrize("width, ok", [(0.0, True), (0.07, True), (-0.005, True), (0.079, True),
                                       (-0.011, False), (0.081, False), (1e300, False)])
def test_check_width_takes_the_stroke_with_a_margin(width, ok):
    if ok:
        rh.check_width(width, "ThPos", 6)
    else:
        with pytest.raises(rh.PortDataError, match=r"ThPos\[6\]: width .* outside the stroke"):
            rh.check_width(width, "ThPos", 6)


# --- the service ports as data --------------------------------------------------------

def test_service_ports_name_their_idl_files_and_the_options_that_offer_them():
    import os

    import rh_parameters as params
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    with open(os.path.join(root, "setup.py"), encoding="utf-8") as f:
        setup_text = f.read()
    assert [p.name for p in rh.SERVICE_PORTS] == [
        rh.SERVICE_PORT, rh.GRIPPER_PORT, rh.MCI_PORT, rh.MCI_COMMON_PORT]
    for port in rh.SERVICE_PORTS:
        assert os.path.isfile(os.path.join(root, "idl", port.idl_file)), port
        assert '"%s"' % port.idl_file in setup_text, port          # built into rh_idl
        assert port.offered_by in (None,) + params.OPTIONAL_INTERFACES, port
        assert len(set(port.instances)) == len(port.instances) >= 1, port


def test_mci_providers_answer_rtcbuilders_instance_names_too():
    for port, type_name in ((rh.MCI_PORT, rh.MCI_TYPE), (rh.MCI_COMMON_PORT,
                                                          rh.MCI_COMMON_TYPE)):
        module, interface = type_name.split("::")
        instances = {p.name: p.instances for p in rh.SERVICE_PORTS}[port]
        assert instances == (interface, "%s_%s" % (module, interface))
        assert port == interface
