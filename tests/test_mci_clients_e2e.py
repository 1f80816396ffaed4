"""JARA MCI clients of both namings against RH_HandCtrlWrapper, as RTCBuilder generates them:
the demo system's processes plus two client components (tests/components/MciClient.py)
whose consumers are named as RTCBuilder names them (``JARA_ARM_ManipulatorCommon...``) and
as the interfaces are (``ManipulatorCommon...``), wired by stock rtcon with the client
first. Each moves the gripper to 35 mm with moveGripper(50), closes it on the 30 mm object
and opens it, through its own consumers; MCI Common answers getManipInfo, getState while
moving, the watchdog's alarm for a close while the unit is held (SIGSTOP, longer than
width_timeout) and the obstruction's for an opening after rtdis took the unit's commands
away, each until clearAlarms. The checks: mci_clients.py (also run on OpenRTM-aist-Python,
test_openrtm_interfaces.py)."""
import pytest

import mci_clients
from rh_lab import system as rhsystem


@pytest.fixture
def with_clients(start_system):
    return start_system(mci_clients.group())


def test_rtcon_needs_the_client_first_and_the_wrapper_answers_both_namings(orb, with_clients):
    mci_clients.check_rtcon_direction(with_clients)
    mci_clients.check_both_clients(orb, with_clients, with_clients.children[rhsystem.UNIT].pid)
