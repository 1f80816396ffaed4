"""RHUnitSim opens the unit its ``backend`` parameter names (rh_unit.open_backend), and
refuses one it cannot open. Integration tier: the component module imports the runtime,
and so omniORB; the backends themselves are tested in tests/pure/test_rh_unit.py."""
import re

import pytest

import rh_hardware as rh
from rh_sim import RHUnitSim
from rh_unit import SimulatedUnit

RAW = {"backend": "sim://", "jointnum": "6", "length_unit": "mm", "width": "50",
       "joint_angles": "0.1"}


def test_rhunitsim_opens_the_backend_its_parameter_names():
    unit, length_unit = RHUnitSim.build_unit(dict(RAW, backend="sim://?speed_limit=0.02"))
    with unit:
        assert isinstance(unit, SimulatedUnit) and length_unit is rh.LengthUnit.MILLIMETRE
        assert unit.read() == ((0.1,) * 6, 0.05) and unit.speed_limit == 0.02


@pytest.mark.parametrize("backend, message", [
    ("rs485:///dev/ttyUSB0", "RS-485 protocol of the RH unit is not implemented yet"),
    ("can://", "unknown backend scheme 'can'"),
    ("sim://?jointnum=3", "jointnum also given by the caller"),
])
def test_rhunitsim_refuses_a_backend_it_cannot_open(backend, message):
    with pytest.raises(ValueError, match="initial state backend=%s.* refused: .*%s" % (
            re.escape(repr(backend)), message)):
        RHUnitSim.build_unit(dict(RAW, backend=backend))
