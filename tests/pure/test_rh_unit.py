"""rh_unit: the backend contract, the simulated unit and backend selection by URL."""
import logging
import math

import pytest
from hypothesis import given, strategies as st

import rh_hardware as rh
import rh_unit
from rh_hardware import PortDataError
from rh_unit import SimulatedUnit

# --- the backend contract -------------------------------------------------------------

class RecordingBackend(rh_unit.HardwareBackend):
    """The smallest backend: shows what the base class passes on to a backend."""

    def __init__(self, jointnum=2):
        super().__init__(jointnum, speed_limit=0.05)
        self.commands, self.steps, self.closes = [], [], 0

    def _read_internal(self):
        return (0.0,) * self.jointnum, 0.0

    def _command_internal(self, joint_velocities, gripper_velocity):
        self.commands.append((joint_velocities, gripper_velocity))

    def _step_internal(self, dt):
        self.steps.append(dt)

    def _close_internal(self):
        self.closes += 1


def test_base_class_is_abstract():
    with pytest.raises(TypeError):
        rh_unit.HardwareBackend(6)


@pytest.mark.parametrize("speed_limit", [0.0, -0.01, math.nan, math.inf])
def test_base_class_rejects_bad_speed_limit(speed_limit):
    with pytest.raises(ValueError, match="speed_limit"):
        SimulatedUnit(speed_limit=speed_limit)


def test_command_passes_validated_values_on():
    backend = RecordingBackend()
    backend.command([1, 2.5], -0.02)
    assert backend.commands == [((1.0, 2.5), -0.02)]


@pytest.mark.parametrize("joints, grip, message", [
    ([0.0], 0.0, r"joint_velocities: expected 2 .* got 1"),
    ([0.0, math.nan], 0.0, r"joint_velocities\[1\] is not finite"),
    ([0.0, 0.0], math.inf, "gripper_velocity is not finite"),
])
def test_command_rejects_bad_data_before_the_backend_sees_it(joints, grip, message):
    backend = RecordingBackend()
    with pytest.raises(PortDataError, match=message):
        backend.command(joints, grip)
    assert backend.commands == []


def test_command_clamps_gripper_velocity_and_warns_once_per_episode(caplog):
    backend = RecordingBackend()
    with caplog.at_level(logging.WARNING, logger="rh_unit"):
        backend.command([0, 0], 0.2)
        backend.command([0, 0], -0.3)
        backend.command([0, 0], 0.01)
        backend.command([0, 0], 0.06)
    assert [c[1] for c in backend.commands] == [0.05, -0.05, 0.01, 0.05]
    assert [r.getMessage().startswith("gripper velocity") for r in caplog.records] == [True,
                                                                                      True]


@pytest.mark.parametrize("dt", [-0.001, math.nan, math.inf])
def test_step_rejects_bad_dt(dt):
    backend = RecordingBackend()
    with pytest.raises(ValueError, match="dt must be"):
        backend.step(dt)
    assert backend.steps == []


def test_close_is_idempotent_and_closed_backend_refuses_work():
    backend = RecordingBackend()
    backend.close()
    backend.close()
    assert backend.closed and backend.closes == 1
    for call in (backend.read, lambda: backend.command([0, 0], 0), lambda: backend.step(0.001)):
        with pytest.raises(rh_unit.BackendError, match="closed"):
            call()
    with pytest.raises(rh_unit.BackendError, match="closed"):
        with backend:
            pass


def test_context_manager_closes_even_on_error():
    with pytest.raises(KeyError):
        with RecordingBackend() as backend:
            raise KeyError("boom")
    assert backend.closed and backend.closes == 1


# --- the simulated unit ---------------------------------------------------------------

def run(unit, gripper_velocity, seconds, dt=0.001, joint_velocities=None):
    """Hold one command for ``seconds`` in steps of ``dt``."""
    unit.command(joint_velocities or [0.0] * unit.jointnum, gripper_velocity)
    for _ in range(round(seconds / dt)):
        unit.step(dt)
    return unit.read()


def test_simulated_unit_defaults():
    with SimulatedUnit() as unit:
        assert unit.jointnum == 6 and unit.joints == rh.RH_JOINTS
        assert unit.read() == ((0.0,) * 6, 0.0)
        assert unit.object_width is None and not unit.gripping
        assert unit.max_width == 0.07 and unit.speed_limit == rh.GRIPPER_SPEED_LIMIT_M_S


def test_gripper_integrates_velocity():
    with SimulatedUnit() as unit:
        assert run(unit, 0.01, 2.0)[1] == pytest.approx(0.02, abs=1e-12)
        assert run(unit, -0.005, 1.0)[1] == pytest.approx(0.015, abs=1e-12)
        unit.step(0.0)
        assert unit.read()[1] == pytest.approx(0.015, abs=1e-12)


def test_gripper_width_clamps_to_its_range():
    with SimulatedUnit() as unit:
        assert run(unit, 0.01, 10.0)[1] == 0.07
        assert run(unit, -0.01, 10.0)[1] == 0.0


def test_gripper_speed_is_limited():
    with SimulatedUnit(speed_limit=0.02) as unit:
        assert run(unit, 1.0, 1.0)[1] == pytest.approx(0.02, abs=1e-12)


def test_one_long_step_equals_many_short_ones():
    coarse, fine = SimulatedUnit(width=0.01), SimulatedUnit(width=0.01)
    run(coarse, 0.01, 3.0, dt=3.0, joint_velocities=[0.1] * 6)
    run(fine, 0.01, 3.0, dt=0.001, joint_velocities=[0.1] * 6)
    (coarse_angles, coarse_width), (fine_angles, fine_width) = coarse.read(), fine.read()
    assert coarse_width == pytest.approx(fine_width, abs=1e-12) == pytest.approx(0.04)
    assert coarse_angles == pytest.approx(fine_angles, abs=1e-9)


def test_joints_integrate_and_stop_at_their_limits():
    with SimulatedUnit(jointnum=8) as unit:
        angles, _ = run(unit, 0.0, 1.0, joint_velocities=[0.5, 0, 0, 0, 0, 0, 0, -0.25])
        assert angles == pytest.approx((0.5, 0, 0, 0, 0, 0, 0, -0.25), abs=1e-12)
        angles, _ = run(unit, 0.0, 10.0, joint_velocities=[1, 1, -1, 1, 1, 1, 1, -1])
        assert angles == (math.pi, math.pi / 2, -2.0, math.pi, 2.0, math.pi, math.pi, -math.pi)


def test_closing_stops_on_the_object_and_opening_leaves_it():
    with SimulatedUnit(width=0.07, object_width=0.03) as unit:
        assert run(unit, -0.01, 5.0)[1] == 0.03
        assert unit.gripping
        assert run(unit, 0.01, 1.0)[1] == pytest.approx(0.04, abs=1e-12)
        assert not unit.gripping


def test_one_long_step_does_not_pass_through_the_object():
    with SimulatedUnit(width=0.07, object_width=0.03) as unit:
        assert run(unit, -0.05, 10.0, dt=10.0)[1] == 0.03


def test_removing_the_object_lets_the_fingers_close():
    with SimulatedUnit(width=0.07, object_width=0.03) as unit:
        run(unit, -0.01, 5.0)
        unit.object_width = None
        assert run(unit, -0.01, 5.0)[1] == 0.0
        assert not unit.gripping


def test_an_object_wider_than_the_opening_is_taken_in_once_opened_to_it():
    with SimulatedUnit(width=0.0, object_width=0.03) as unit:
        assert run(unit, -0.01, 1.0)[1] == 0.0 and not unit.gripping
        run(unit, 0.01, 5.0)
        assert run(unit, -0.01, 5.0)[1] == 0.03 and unit.gripping


@pytest.mark.parametrize("object_width", [0.0, -0.01, 0.0701, math.nan])
def test_object_width_must_fit_the_stroke(object_width):
    unit = SimulatedUnit()
    with pytest.raises(ValueError, match="object_width"):
        unit.object_width = object_width
    assert unit.object_width is None


@pytest.mark.parametrize("kwargs, error, message", [
    ({"width": -0.001}, ValueError, "width must be within"),
    ({"width": 0.08}, ValueError, "width must be within"),
    ({"width": math.nan}, ValueError, "width must be within"),
    ({"joint_angles": [0.0] * 5}, PortDataError, "joint_angles: expected 6"),
    ({"joint_angles": [0.0, math.nan, 0, 0, 0, 0]}, PortDataError, r"joint_angles\[1\]"),
    ({"joint_angles": [0.0, 1.6, 0, 0, 0, 0]}, ValueError, "J2=1.6 rad is outside"),
    ({"jointnum": 0}, ValueError, "jointnum"),
    ({"max_width": 0.0}, ValueError, "max_width"),
])
def test_simulated_unit_rejects_bad_arguments(kwargs, error, message):
    with pytest.raises(error, match=message):
        SimulatedUnit(**kwargs)


commands = st.lists(st.tuples(st.floats(-0.2, 0.2), st.floats(0.0, 0.5)), max_size=40)


@given(commands, st.floats(0.0, 0.07), st.none() | st.floats(0.001, 0.07))
def test_width_stays_in_range_and_never_crosses_a_held_object(steps, width, object_width):
    unit = SimulatedUnit(width=width, object_width=object_width)
    twin = SimulatedUnit(width=width, object_width=object_width)
    taken_in = object_width is not None and width >= object_width
    for velocity, dt in steps:
        for backend in (unit, twin):
            backend.command([0.0] * 6, velocity)
            backend.step(dt)
        current = unit.read()[1]
        assert 0.0 <= current <= 0.07
        taken_in = taken_in or (object_width is not None and current >= object_width)
        if taken_in:
            assert current >= object_width
    assert unit.read() == twin.read()  # deterministic


# --- choosing a backend by URL --------------------------------------------------------

def test_open_backend_sim_with_options():
    url = ("sim://?jointnum=3&width=0.07&object_width=0.03&speed_limit=0.02&max_width=0.08"
           "&joint_angles=0.1,-0.2,0.3")
    with rh_unit.open_backend(url) as unit:
        assert isinstance(unit, SimulatedUnit)
        assert unit.jointnum == 3 and unit.read() == ((0.1, -0.2, 0.3), 0.07)
        assert unit.object_width == 0.03
        assert unit.speed_limit == 0.02 and unit.max_width == 0.08


def test_open_backend_sim_defaults_match_the_class():
    with rh_unit.open_backend("sim://") as unit, SimulatedUnit() as default:
        assert unit.read() == default.read() and unit.jointnum == 6
        assert unit.object_width is None


def test_open_backend_style_example_url():
    with rh_unit.open_backend("sim://?jointnum=6&object_width=0.03&width=0.0") as unit:
        assert unit.read()[1] == 0.0 and unit.object_width == 0.03


@pytest.mark.parametrize("url, message", [
    ("serial:///dev/ttyUSB0", r"unknown backend scheme 'serial'.*sim://.*rs485://"),
    ("sim", "not a backend URL"),
    ("sim://?baud=9600", r"unknown option\(s\) baud for sim://; known options: jointnum"),
    ("sim://?jointnum=six", "option jointnum='six'"),
    ("sim://?joint_angles=0,x", "option joint_angles='0,x'"),
    ("sim://?jointnum", "malformed options"),
    ("sim://?width=0.01&width=0.02", "option 'width' given twice"),
    ("sim://localhost/unit", "sim:// takes no location"),
    ("sim://?width=0.5", "width must be within"),
    ("sim://#frag", "must not have a fragment"),
])
def test_open_backend_rejects_bad_urls(url, message):
    with pytest.raises(ValueError, match=message):
        rh_unit.open_backend(url)


def test_rs485_is_known_but_not_implemented():
    with pytest.raises(rh_unit.BackendNotImplementedError,
                       match="RS-485 protocol .* not implemented yet") as info:
        rh_unit.open_backend("rs485:///dev/ttyUSB0?baud=115200")
    assert isinstance(info.value, NotImplementedError)
    assert isinstance(info.value, rh_unit.BackendError)


def test_open_backend_passes_the_callers_settings_on():
    with rh_unit.open_backend("sim://?speed_limit=0.02", jointnum=2, width=0.01) as unit:
        assert unit.jointnum == 2 and unit.read()[1] == 0.01 and unit.speed_limit == 0.02
    with pytest.raises(ValueError, match="option.* jointnum also given by the caller"):
        rh_unit.open_backend("sim://?jointnum=3", jointnum=2)
