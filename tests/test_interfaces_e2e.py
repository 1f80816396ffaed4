"""OpenRTM's standard interfaces of RH_HandCtrlWrapper, end to end on the demo system
(rtcd processes, omniNames, the simulated unit with a 30 mm object): RTC::Gripper with its
GripperState OutPort, JARA's ManipulatorCommonInterface_Middle, rh-gripper's ``move`` and
``close --expect`` (the checks: interface_probes.py; on OpenRTM-aist-Python:
test_openrtm_interfaces.py), and the ``interfaces`` parameter that picks them."""
import io

import pytest

from interface_probes import (
    ALL_PORTS,
    MCI,
    SPEC_PORTS,
    check_mci,
    check_rh_gripper_move_and_expect,
    check_rtc_gripper,
    port_names,
    rh_gripper,
)
from rh_client import codes
from rh_lab import system as rhsystem
from rh_tools import rh_gripper as gripper_tool
from system_probes import OBJECT, WRAPPER, service, wait_standby


def start(naming_service, tmp_path, interfaces=None):
    """The demo system, activated; ``interfaces`` set at the wrapper's creation."""
    extra = {}
    if interfaces is not None:
        extra[WRAPPER] = {"Manipulator.RH_HandCtrlWrapper.conf.default.interfaces": interfaces}
    return rhsystem.System(workdir=str(tmp_path), naming=naming_service.address,
                           start_naming=False, extra_conf=extra,
                           group=rhsystem.members(object_width=OBJECT, pattern="zero")).start()


@pytest.fixture
def running(naming_service, tmp_path):
    system = start(naming_service, tmp_path)
    yield system
    system.stop()


# ---- RTC::Gripper ---------------------------------------------------------------------

def test_rtc_gripper_closes_on_the_object_and_opens(orb, running):
    check_rtc_gripper(orb, running)


# ---- JARA MCI -------------------------------------------------------------------------

def test_mci_moves_to_a_ratio_grasps_refuses_beyond_100_and_leaves_the_arm_to_rmrc(
        orb, running):
    check_mci(orb, running)


# ---- rh-gripper -----------------------------------------------------------------------

def test_rh_gripper_move_and_close_expect(orb, running):
    check_rh_gripper_move_and_expect(orb, running)


def test_a_held_width_outside_expect_exits_9_distinct_from_the_others():
    assert (gripper_tool.EXIT["no_samples"], gripper_tool.EXIT["mismatch"]) == (8, 9)
    assert len(set(gripper_tool.EXIT.values())) == len(gripper_tool.EXIT)


def test_rh_gripper_refuses_a_width_without_a_unit_it_knows(orb):
    out = io.StringIO()
    assert gripper_tool.main(["move", "3in"], orb=orb, out=out) == gripper_tool.EXIT["usage"]


# ---- which interfaces are offered -----------------------------------------------------

@pytest.mark.parametrize("interfaces, extra", [
    ("none", []), ("mci", ["ManipulatorCommonInterface_Middle"]),
    ("gripper", ["Gripper", "GripperState"])])
def test_the_interfaces_parameter_picks_the_ports(orb, naming_service, tmp_path, interfaces,
                                                  extra):
    system = start(naming_service, tmp_path, interfaces)
    try:
        assert port_names(orb, system) == sorted(SPEC_PORTS + extra)
        if MCI[0] not in extra:
            status, output = rh_gripper(system, "move", "35mm")
            assert status == gripper_tool.EXIT["not_found"], output
        gripper = service(orb, system)        # the spec's service, unchanged
        try:
            assert gripper.call("gripper_close") == codes.Result.OK
            wait_standby(gripper)
            assert gripper.call("get_cond") == codes.Condition.CLOSED
        finally:
            gripper.close()
    finally:
        system.stop()


def test_all_interfaces_are_offered_by_default(orb, running):
    assert port_names(orb, running) == ALL_PORTS
