"""Opt-in: RTC::Gripper, GripperState, JARA MCI and rh-gripper's move/--expect with
RH_HandCtrlWrapper on the real OpenRTM-aist-Python, in the mixed system of openrtm_mixed.py
(skipped without an interpreter that imports OpenRTM_aist and this project). The checks are
test_interfaces_e2e.py's (interface_probes.py), unchanged, and test_mci_clients_e2e.py's
MCI clients of both namings (mci_clients.py)."""
import pytest

import interface_probes as interfaces
import mci_clients
import rtsupport
from openrtm_mixed import openrtm_version, opt_in_marks, start_mixed, stop_mixed
from system_probes import RMRC, UNIT, WRAPPER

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


def test_mci_clients_of_both_namings_on_openrtm(orb, naming_service, tmp_path, processes):
    """test_mci_clients_e2e.py's clients (rtmlite) against the wrapper on OpenRTM: OpenRTM's
    CorbaPort publishes both instance names, and its rtcon direction is the same."""
    if openrtm_version() < (2,):
        pytest.skip("OpenRTM-aist-Python %s: a profile call (rtdis walking the tree) while "
                    "the plain client is held waits in PortBase.checkPorts for that client "
                    "and drops its service connection; 2.x keeps it (docs/compatibility.md)"
                    % ".".join(map(str, openrtm_version())))
    system = start_mixed(naming_service, tmp_path, processes,
                         overrides={UNIT: mci_clients.OVERRIDES[UNIT]},
                         clients=mci_clients.clients())
    try:
        system.activate(WRAPPER, UNIT, RMRC, mci_clients.BUILDER, mci_clients.PLAIN)
        rtsupport.rtshell("rtconf", system.path_of(WRAPPER), "set", "grip_vel",
                          str(mci_clients.GRIP_VEL))
        mci_clients.check_rtcon_direction(system)
        mci_clients.check_both_clients(orb, system, system.children[UNIT].pid)
    finally:
        stop_mixed(system)
