"""Closed loop: gripper_logic driving the simulated RH unit at 1 kHz through the port
layouts, the way the component will, checked against the stroke times of the spec's
defaults (max_width 0.07 m, grip_vel 0.01 m/s)."""
import pytest

import rh_hardware as rh
import rh_unit
from gripper_logic import Condition, GripperConfig, GripperLogic, Mode, Reason, Result

DT = 0.001
MAX_WIDTH_M, GRIP_VEL_M_S = 0.07, 0.01
STROKE_TIME = MAX_WIDTH_M / GRIP_VEL_M_S  # 7 s
OBJECT_M = 0.03
# The user's configuration as written in each unit of length.
USER_CONFIG = {rh.LengthUnit.METRE: (0.07, 0.01), rh.LengthUnit.MILLIMETRE: (70.0, 10.0)}


class Loop:
    """One component cycle without the middleware: the unit's width goes out on ThPos, the
    logic's velocity comes back on JointGripVel, both in the configured length unit."""

    def __init__(self, unit, length_unit):
        self.unit, self.length_unit = unit, length_unit
        max_width, grip_vel = USER_CONFIG[length_unit]
        self.logic = GripperLogic(GripperConfig(
            max_width=length_unit.to_metres(max_width), grip_vel=length_unit.to_metres(grip_vel),
            max_width_limit=unit.max_width))
        self.zero = [0.0] * unit.jointnum
        self.start_angles = unit.read()[0]
        self.logic.enable()
        self.tick()  # a first width, so the logic knows its condition

    def tick(self):
        n, lu = self.unit.jointnum, self.length_unit
        angles, width = self.unit.read()
        _, measured = rh.split_thpos(rh.join_thpos(angles, width, n, lu), n, lu)
        velocity = self.logic.step(measured, DT)
        joints, grip = rh.split_joint_grip_vel(
            rh.join_joint_grip_vel(self.zero, velocity, n, lu), n, lu)
        self.unit.command(joints, grip)
        self.unit.step(DT)

    def run(self, seconds):
        for _ in range(round(seconds / DT)):
            self.tick()

    def run_until_standby(self, limit=2 * STROKE_TIME):
        """Seconds of ticks until the logic leaves its moving mode."""
        for ticks in range(1, round(limit / DT) + 1):
            self.tick()
            if self.logic.get_mode() == Mode.STANDBY:
                return ticks * DT
        raise AssertionError(f"still moving after {limit} s: {self.logic.status()}")

    @property
    def width(self):
        return self.unit.read()[1]


@pytest.fixture(params=[(rh.LengthUnit.METRE, 6), (rh.LengthUnit.MILLIMETRE, 6),
                        (rh.LengthUnit.MILLIMETRE, 1)], ids=["m-6", "mm-6", "mm-1"])
def make_loop(request):
    """Build a Loop over a fresh simulated unit; every unit is closed at teardown."""
    length_unit, jointnum = request.param
    units = []

    def make(**unit_options):
        unit = rh_unit.SimulatedUnit(jointnum=jointnum, **unit_options)
        units.append(unit)
        return Loop(unit, length_unit)

    yield make
    for unit in units:
        assert unit.read()[0] == (0.0,) * jointnum  # the gripper loop never moves the arm
        unit.close()


def test_opens_fully_from_closed_in_one_stroke_time(make_loop):
    loop = make_loop(width=0.0)
    assert loop.logic.get_cond() == Condition.CLOSED
    assert loop.logic.open() == Result.OK
    seconds = loop.run_until_standby()
    assert seconds == pytest.approx(STROKE_TIME, rel=0.05)
    status = loop.logic.status()
    assert (status.condition, status.reason) == (Condition.OPEN, Reason.COMPLETED)
    tolerance = loop.logic.config.tolerance
    assert MAX_WIDTH_M - tolerance <= loop.width <= MAX_WIDTH_M


def test_closes_on_a_30_mm_object_and_reports_the_grasp(make_loop):
    loop = make_loop(width=MAX_WIDTH_M, object_width=OBJECT_M)
    assert loop.logic.get_cond() == Condition.OPEN
    assert loop.logic.close() == Result.OK
    seconds = loop.run_until_standby()
    cfg = loop.logic.config
    travel = (MAX_WIDTH_M - OBJECT_M) / GRIP_VEL_M_S
    # Contact after the travel, then the stall window: it runs from the last stall_distance
    # of progress, which came up to stall_distance / grip_vel before the contact.
    assert travel + cfg.stall_time - cfg.stall_distance / cfg.grip_vel <= seconds
    assert seconds <= (travel + cfg.stall_time) * 1.05
    status = loop.logic.status()
    assert (status.condition, status.reason) == (Condition.CLOSED, Reason.OBJECT_GRASPED)
    assert status.held_width == pytest.approx(OBJECT_M, abs=cfg.tolerance + cfg.stall_distance)
    assert loop.unit.gripping and loop.width == OBJECT_M


def test_closes_fully_with_no_object(make_loop):
    loop = make_loop(width=MAX_WIDTH_M)
    assert loop.logic.close() == Result.OK
    seconds = loop.run_until_standby()
    assert seconds == pytest.approx(STROKE_TIME, rel=0.05)
    status = loop.logic.status()
    assert (status.condition, status.reason) == (Condition.CLOSED, Reason.COMPLETED)
    assert 0.0 <= loop.width <= loop.logic.config.tolerance
    assert not loop.unit.gripping


def test_gripper_stop_halts_the_motion_mid_way(make_loop):
    loop = make_loop(width=0.0)
    assert loop.logic.open() == Result.OK
    loop.run(3.0)
    assert loop.logic.get_mode() == Mode.OPENING
    assert loop.logic.stop() == Result.OK
    loop.tick()
    status = loop.logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.INTERRUPTED, Reason.STOPPED)
    stopped_at = loop.width
    assert stopped_at == pytest.approx(3.0 * GRIP_VEL_M_S, abs=2 * GRIP_VEL_M_S * DT)
    loop.run(1.0)
    assert loop.width == stopped_at
    assert loop.logic.get_cond() == Condition.INTERRUPTED
