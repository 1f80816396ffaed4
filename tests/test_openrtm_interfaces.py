"""Opt-in: RTC::Gripper, GripperState, JARA MCI and rh-gripper's move/--expect with
RH_HandCtrlWrapper on the real OpenRTM-aist-Python, in the mixed system of
test_openrtm_component.py (skipped, as there, without an interpreter that imports
OpenRTM_aist and this project). The checks are test_interfaces_e2e.py's, unchanged."""
import pytest

import test_interfaces_e2e as interfaces
from test_openrtm_component import mixed, orb, pytestmark  # noqa: F401  (fixtures, skip)


@pytest.fixture
def active(mixed):
    mixed.activate()
    return mixed


def test_rtc_gripper_on_openrtm(orb, active):
    interfaces.check_rtc_gripper(orb, active)


def test_mci_on_openrtm(orb, active):
    interfaces.check_mci(orb, active)


def test_rh_gripper_move_and_expect_on_openrtm(orb, active):
    interfaces.check_rh_gripper_move_and_expect(orb, active)


def test_all_interfaces_are_offered_on_openrtm(orb, active):
    assert interfaces.port_names(orb, active) == sorted(
        interfaces.SPEC_PORTS + ["Gripper", "GripperState", "ManipulatorCommonInterface_Middle"])
