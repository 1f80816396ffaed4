"""Move to a width (GripperLogic.move_to): one test per rule, then property tests."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import assume, given, strategies as st

from gripper_logic import Condition, GripperLogic, Mode, Reason, Result
from logic_cases import CFG, DT, EPS, SETTINGS, TOL, configs, run, started


class Fingers:
    """Fingers that follow the commanded velocity at ``speed`` times it, between faces."""

    def __init__(self, width: float, lower: float = 0.0, upper: float = CFG.max_width,
                 speed: float = 1.0) -> None:
        self.width = width
        self.lower = lower
        self.upper = upper
        self.speed = speed
        self.extremes = [width, width]

    def move(self, velocity: float, dt: float) -> None:
        self.width = min(self.upper, max(self.lower, self.width + self.speed * velocity * dt))
        self.extremes = [min(self.extremes[0], self.width), max(self.extremes[1], self.width)]


# --- reaching a width -----------------------------------------------------------------

@pytest.mark.parametrize("start, target, mode", [(0.010, 0.035, Mode.OPENING),
                                                  (0.070, 0.035, Mode.CLOSING),
                                                  (0.000, 0.0012, Mode.OPENING),
                                                  (0.050, 0.0688, Mode.OPENING)])
def test_a_move_reaches_its_width_at_grip_vel_without_overshoot(start, target, mode):
    logic, fingers = started(start), Fingers(start)
    assert logic.move_to(target) is Result.OK
    assert logic.get_mode() == mode
    assert logic.get_cond() == Condition.MOVING
    velocities = run(logic, fingers)
    sign = 1.0 if mode is Mode.OPENING else -1.0
    assert velocities[0] == sign * CFG.grip_vel
    assert all(sign * v >= 0.0 for v in velocities)
    assert max(abs(v) for v in velocities) == CFG.grip_vel
    if mode is Mode.OPENING:
        assert fingers.extremes[1] <= target + EPS
    else:
        assert fingers.extremes[0] >= target - EPS
    assert abs(fingers.width - target) <= TOL
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.INTERRUPTED, Reason.COMPLETED)
    assert status.velocity == 0.0


def test_the_move_takes_the_time_of_its_distance_at_grip_vel():
    logic, fingers = started(0.010), Fingers(0.010)
    logic.move_to(0.040)
    steps = len(run(logic, fingers))
    assert steps * DT == pytest.approx((0.030 - TOL) / CFG.grip_vel, abs=2 * DT)


def test_the_velocity_cut_holds_between_measurements():
    """With a width only every 50 cycles the commanded width still stops at the target."""
    logic, fingers = started(0.010), Fingers(0.010)
    logic.move_to(0.0305)
    for step in range(10_000):
        v = logic.step(fingers.width if step % 50 == 0 else None, DT)
        fingers.move(v, DT)
        assert fingers.width <= 0.0305 + EPS
        if logic.get_mode() == Mode.STANDBY:
            break
    assert logic.status().reason is Reason.COMPLETED
    assert abs(fingers.width - 0.0305) <= TOL


@pytest.mark.parametrize("target, condition", [(CFG.max_width, Condition.OPEN),
                                               (CFG.max_width - TOL, Condition.OPEN),
                                               (0.0, Condition.CLOSED),
                                               (TOL, Condition.CLOSED)])
def test_a_target_within_tolerance_of_an_end_is_that_end(target, condition):
    logic, fingers = started(0.035), Fingers(0.035)
    assert logic.move_to(target) is Result.OK
    run(logic, fingers)
    assert logic.get_cond() == condition
    assert logic.status().reason is Reason.COMPLETED
    assert fingers.width >= CFG.max_width - TOL if condition is Condition.OPEN \
        else fingers.width <= TOL


def test_a_move_closing_past_an_object_is_a_grasp():
    logic, fingers = started(0.070), Fingers(0.070, lower=0.030)
    logic.move_to(0.020)
    run(logic, fingers)
    status = logic.status()
    assert (status.condition, status.reason) == (Condition.CLOSED, Reason.OBJECT_GRASPED)
    assert status.held_width == pytest.approx(0.030)


def test_a_move_closing_to_above_an_object_stops_short_of_it():
    logic, fingers = started(0.070), Fingers(0.070, lower=0.030)
    logic.move_to(0.035)
    run(logic, fingers)
    status = logic.status()
    assert (status.condition, status.reason, status.held_width) == (
        Condition.INTERRUPTED, Reason.COMPLETED, 0.0)


def test_a_move_opening_into_an_obstacle_is_an_obstruction():
    logic, fingers = started(0.010), Fingers(0.010, upper=0.040)
    logic.move_to(0.050)
    run(logic, fingers)
    status = logic.status()
    assert (status.condition, status.reason) == (Condition.INTERRUPTED, Reason.OBSTRUCTION)
    assert status.held_width == 0.0


def test_the_hold_squeeze_follows_a_grasp_by_a_move():
    cfg = dataclasses.replace(CFG, hold_vel=0.001)
    logic, fingers = started(0.070, cfg), Fingers(0.070, lower=0.030)
    logic.move_to(0.010)
    run(logic, fingers)
    assert logic.step(fingers.width, DT) == -0.001


# --- the other ends of a motion -------------------------------------------------------

def test_a_move_longer_than_the_timeout_stops_as_interrupted():
    cfg = dataclasses.replace(CFG, motion_timeout=CFG.max_width / CFG.grip_vel)   # 7 s
    logic, fingers = started(0.001, cfg), Fingers(0.001, speed=0.6)   # 59 mm at 6 mm/s
    logic.move_to(0.060)
    velocities = run(logic, fingers)
    assert logic.status().reason is Reason.TIMEOUT
    assert logic.get_cond() == Condition.INTERRUPTED
    assert len(velocities) * DT == pytest.approx(7.0, abs=2 * DT)


def test_the_watchdog_stops_a_move_without_fresh_widths():
    logic = started(0.010)
    logic.move_to(0.050)
    steps = 0
    while logic.get_mode() != Mode.STANDBY:
        logic.step(None, DT)
        steps += 1
        assert steps < 1000
    assert logic.status().reason is Reason.WATCHDOG
    assert steps * DT == pytest.approx(CFG.width_timeout, abs=2 * DT)


@pytest.mark.parametrize("end, reason", [("stop", Reason.STOPPED), ("disable", Reason.DEACTIVATED)])
def test_stop_and_disable_end_a_move(end, reason):
    logic, fingers = started(0.010), Fingers(0.010)
    logic.move_to(0.050)
    for _ in range(100):
        fingers.move(logic.step(fingers.width, DT), DT)
    getattr(logic, end)()
    assert logic.step(fingers.width, DT) == 0.0
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.INTERRUPTED, reason)


# --- commands during and around a move ------------------------------------------------

def test_a_move_against_the_current_motion_reverses_it():
    logic, fingers = started(0.010), Fingers(0.010)
    logic.move_to(0.050)
    for _ in range(1000):                      # to about 20 mm
        fingers.move(logic.step(fingers.width, DT), DT)
    assert logic.move_to(0.015) is Result.OK
    assert logic.get_mode() == Mode.CLOSING
    assert logic.status().reason is Reason.REVERSED
    run(logic, fingers)
    assert abs(fingers.width - 0.015) <= TOL
    assert logic.status().reason is Reason.COMPLETED


def test_a_new_target_ahead_keeps_the_motion_and_moves_its_end():
    logic, fingers = started(0.010), Fingers(0.010)
    logic.move_to(0.050)
    for _ in range(1000):
        fingers.move(logic.step(fingers.width, DT), DT)
    logic.move_to(0.040)
    assert logic.get_mode() == Mode.OPENING
    assert logic.status().reason is Reason.NONE
    run(logic, fingers)
    assert fingers.extremes[1] <= 0.040 + EPS
    assert abs(fingers.width - 0.040) <= TOL


def test_a_target_at_the_width_reached_while_moving_ends_the_motion_as_completed():
    logic, fingers = started(0.010), Fingers(0.010)
    logic.move_to(0.050)
    for _ in range(1000):
        fingers.move(logic.step(fingers.width, DT), DT)
    logic.move_to(fingers.width + TOL / 2)
    assert logic.step(fingers.width, DT) == 0.0
    assert logic.status().reason is Reason.COMPLETED
    assert logic.get_cond() == Condition.INTERRUPTED


@pytest.mark.parametrize("command, condition", [("open", Condition.OPEN),
                                                ("close", Condition.CLOSED)])
def test_open_or_close_during_a_move_heads_for_the_end(command, condition):
    logic, fingers = started(0.030), Fingers(0.030)
    logic.move_to(0.040 if command == "open" else 0.020)
    for _ in range(100):
        fingers.move(logic.step(fingers.width, DT), DT)
    assert getattr(logic, command)() is Result.OK
    run(logic, fingers)
    assert logic.get_cond() == condition


def test_a_move_to_where_the_fingers_are_moves_nothing_and_ends_the_squeeze():
    cfg = dataclasses.replace(CFG, hold_vel=0.001)
    logic, fingers = started(0.070, cfg), Fingers(0.070, lower=0.030)
    logic.close()
    run(logic, fingers)
    before = logic.status()
    assert logic.move_to(fingers.width + TOL / 2) is Result.OK
    assert logic.step(fingers.width, DT) == 0.0
    after = logic.status()
    assert (after.mode, after.condition, after.reason, after.held_width) == (
        Mode.STANDBY, before.condition, before.reason, before.held_width)


def test_a_move_closing_on_a_held_object_moves_nothing():
    logic, fingers = started(0.070), Fingers(0.070, lower=0.030)
    logic.close()
    run(logic, fingers)
    assert logic.move_to(0.010) is Result.OK
    assert logic.get_mode() == Mode.STANDBY
    assert logic.get_cond() == Condition.CLOSED
    assert logic.step(fingers.width, DT) == 0.0


def test_a_move_opening_from_a_held_object_releases_it():
    logic, fingers = started(0.070), Fingers(0.070, lower=0.030)
    logic.close()
    run(logic, fingers)
    assert logic.move_to(0.050) is Result.OK
    assert logic.get_mode() == Mode.OPENING
    assert logic.status().held_width == 0.0
    run(logic, fingers)
    assert abs(fingers.width - 0.050) <= TOL


def test_a_smaller_max_width_below_the_target_ends_the_move_open():
    logic, fingers = started(0.010), Fingers(0.010)
    logic.move_to(0.060)
    for _ in range(1000):
        fingers.move(logic.step(fingers.width, DT), DT)
    logic.configure(dataclasses.replace(CFG, max_width=0.040))
    run(logic, fingers)
    assert fingers.extremes[1] <= 0.040 + EPS
    assert logic.get_cond() == Condition.OPEN


# --- refusals -------------------------------------------------------------------------

@pytest.mark.parametrize("target", [math.nan, math.inf, -math.inf, -1e-6,
                                    CFG.max_width + 1e-6, "wide", None])
def test_an_invalid_target_is_refused_and_nothing_moves(target):
    logic = started(0.035)
    assert logic.move_to(target) is Result.INVALID_TARGET
    assert logic.get_mode() == Mode.STANDBY
    assert logic.step(0.035, DT) == 0.0


def test_an_invalid_target_leaves_a_running_motion_alone():
    logic = started(0.010)
    logic.open()
    assert logic.move_to(1.0) is Result.INVALID_TARGET
    assert logic.get_mode() == Mode.OPENING
    assert logic.step(0.010, DT) == CFG.grip_vel


def test_a_move_needs_an_active_logic_and_a_known_width():
    logic = GripperLogic()
    assert logic.move_to(0.035) is Result.NOT_ACTIVE
    logic.enable()
    assert logic.move_to(0.035) is Result.STATE_UNKNOWN
    logic.step(0.010, DT)
    assert logic.move_to(0.035) is Result.OK


# --- properties -----------------------------------------------------------------------

@SETTINGS
@given(cfg=configs(), start=st.floats(0.0, 1.0), where=st.floats(0.0, 1.0),
       cycles=st.integers(5, 2000))
def test_a_free_move_always_ends_within_tolerance_and_never_overshoots(cfg, start, where, cycles):
    dt = cfg.max_width / cfg.grip_vel / cycles
    width, target = start * cfg.max_width, where * cfg.max_width
    logic = GripperLogic(cfg)
    logic.enable()
    logic.step(width, dt)
    goal = (cfg.max_width if target >= cfg.max_width - cfg.tolerance   # an end: that end
            else 0.0 if target <= cfg.tolerance else target)
    low, high = min(width, goal), max(width, goal)
    assert logic.move_to(target) is Result.OK
    for _ in range(int(cfg.effective_timeout() / dt) + 2):
        v = logic.step(width, dt)
        assert abs(v) <= cfg.grip_vel
        width += v * dt
        assert low - EPS <= width <= high + EPS
        if logic.get_mode() == Mode.STANDBY:
            break
    status = logic.status()
    assert status.mode is Mode.STANDBY
    assert status.reason in (Reason.COMPLETED, Reason.NONE)
    if target >= cfg.max_width - cfg.tolerance:
        assert status.condition is Condition.OPEN
    elif target <= cfg.tolerance:
        assert status.condition is Condition.CLOSED
    else:
        assert abs(width - target) <= cfg.tolerance + EPS


@SETTINGS
@given(cfg=configs(), face=st.floats(0.05, 0.95), goal=st.floats(0.0, 1.0))
def test_a_closing_move_grasps_an_object_in_its_way_or_stops_above_it(cfg, face, goal):
    dt = cfg.max_width / cfg.grip_vel / 1000
    face, target = face * cfg.max_width, goal * cfg.max_width
    assume(target < cfg.max_width - 2 * cfg.tolerance)
    assume(abs(target - face) > 2 * cfg.tolerance)   # clearly one side of the object
    # the travel to the object and a stall window fit in the motion timeout (else TIMEOUT)
    assume((cfg.max_width - face) / cfg.grip_vel + 2 * cfg.stall_time < cfg.effective_timeout())
    width = cfg.max_width
    logic = GripperLogic(cfg)
    logic.enable()
    logic.step(width, dt)
    assert logic.move_to(target) is Result.OK
    for _ in range(int(cfg.effective_timeout() / dt) + 2):
        width = max(face, width + logic.step(width, dt) * dt)
        if logic.get_mode() == Mode.STANDBY:
            break
    status = logic.status()
    if target < face:
        assert (status.condition, status.reason) == (Condition.CLOSED, Reason.OBJECT_GRASPED)
        assert status.held_width == pytest.approx(face)
    else:
        assert status.reason is Reason.COMPLETED
        assert abs(width - target) <= cfg.tolerance + EPS


COMMANDS = st.one_of(st.sampled_from(["open", "close", "stop", "disable", "enable"]),
                     st.tuples(st.just("move"), st.floats(-0.2, 1.2)))
STEPS = st.tuples(st.just("step"), st.sampled_from(["measure"] * 6 + ["none", "nan"]),
                  st.integers(10, 1000), st.integers(1, 300))


@SETTINGS
@given(cfg=configs(), data=st.data())
def test_velocity_invariants_over_random_sequences_with_moves(cfg, data):
    """After every step: |v| <= grip_vel, its sign follows the mode, v = 0 in standby but
    for the hold squeeze, the commanded width stays in [0, max_width]; a refused target
    changes nothing."""
    width = data.draw(st.floats(0.0, 1.0)) * cfg.max_width
    lower = data.draw(st.floats(0.0, 1.0)) * width
    upper = width + data.draw(st.floats(0.0, 1.0)) * (cfg.max_width - width)
    logic = GripperLogic(cfg)
    logic.enable()
    enabled, known = True, False
    for op in data.draw(st.lists(st.one_of(COMMANDS, STEPS), min_size=4, max_size=30)):
        if op == "enable":
            known = known and enabled
            logic.enable()
            enabled = True
        elif op == "disable":
            logic.disable()
            enabled = False
        elif op in ("open", "close", "stop"):
            getattr(logic, op)()
        elif op[0] == "move":
            target = op[1] * cfg.max_width
            before = logic.status()
            result = logic.move_to(target)
            in_range = 0.0 <= target <= cfg.max_width
            if not enabled:
                assert result is Result.NOT_ACTIVE
            elif not in_range:
                assert result is Result.INVALID_TARGET
                assert logic.status() == before
            else:
                assert result is (Result.OK if known else Result.STATE_UNKNOWN)
        else:
            _, feed, cycles_per_stroke, repeat = op
            dt = cfg.max_width / cfg.grip_vel / cycles_per_stroke
            for _ in range(repeat):
                v = logic.step({"measure": width, "none": None, "nan": math.nan}[feed], dt)
                known = known or (enabled and feed == "measure")
                status = logic.status()
                assert abs(v) <= cfg.grip_vel
                if status.mode is Mode.OPENING:
                    assert v >= 0.0
                elif status.mode is Mode.CLOSING:
                    assert v <= 0.0
                elif status.held_width > 0.0:
                    assert -cfg.hold_vel <= v <= 0.0
                else:
                    assert v == 0.0
                width = min(upper, max(lower, width + v * dt))
        status = logic.status()
        assert (status.mode is Mode.STANDBY) == (status.condition is not Condition.MOVING)
