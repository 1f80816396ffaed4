"""Opt-in: RTC::Gripper, GripperState, JARA MCI and rh-gripper's move/--expect with
RH_HandCtrlWrapper on the real OpenRTM-aist-Python, in the mixed system of openrtm_mixed.py
(skipped without an interpreter that imports OpenRTM_aist and this project). The checks are
test_interfaces_e2e.py's (interface_probes.py), unchanged."""
import pytest

import interface_probes as interfaces
from openrtm_mixed import opt_in_marks, start_mixed, stop_mixed

pytestmark = opt_in_marks()


@pytest.fixture
def active(naming_service, tmp_path, processes):
    """The mixed system, wired and active."""
    system = start_mixed(naming_service, tmp_path, processes)
    try:
        system.activate()
        yield system
    finally:
        stop_mixed(system)


def test_rtc_gripper_on_openrtm(orb, active):
    interfaces.check_rtc_gripper(orb, active)


def test_mci_on_openrtm(orb, active):
    interfaces.check_mci(orb, active)


def test_rh_gripper_move_and_expect_on_openrtm(orb, active):
    interfaces.check_rh_gripper_move_and_expect(orb, active)


def test_all_interfaces_are_offered_on_openrtm(orb, active):
    assert interfaces.port_names(orb, active) == interfaces.ALL_PORTS
