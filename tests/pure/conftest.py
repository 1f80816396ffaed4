"""The pure tier: the gripper logic, the hardware contract, the simulated unit, the
parameters and the data path, in plain Python. A run of only these tests must not import
omniORB (so they run, and fail, on their own, in seconds): checked after the last of them."""
import sys

import pytest


@pytest.fixture(scope="session", autouse=True)
def no_orb_in_the_pure_tier(request):
    """After a run of only the pure tier: an error (at the last test's teardown) if
    omniORB was imported, at collection or by a test."""
    yield
    items = request.session.items
    if items and all(item.get_closest_marker("pure") for item in items):
        assert "omniORB" not in sys.modules, \
            "the pure tier imported omniORB (a pure test, or a conftest.py, imports the ORB)"
