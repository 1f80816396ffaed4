"""Behaviour of the gripper state machine, one test per rule of the issue."""

from __future__ import annotations

import dataclasses
import math
import sys
import threading

import pytest

from gripper_logic import (
    ERROR,
    Condition,
    ConfigError,
    GripperConfig,
    GripperLogic,
    GripperLogicError,
    InvalidTimeStepError,
    Mode,
    Reason,
    Result,
)
from logic_cases import CFG, DT, TOL, Plant, run, started

# --- codes --------------------------------------------------------------------------

def test_spec_codes_are_kept_exactly():
    assert [int(m) for m in (Mode.STANDBY, Mode.OPENING, Mode.CLOSING)] == [0, 1, 2]
    assert [int(c) for c in (Condition.CLOSED, Condition.OPEN, Condition.MOVING,
                             Condition.INTERRUPTED, Condition.UNKNOWN)] == [0, 1, 2, 3, -1]
    assert ERROR == -1


def test_result_codes_are_named_distinct_and_only_ok_is_zero():
    assert Result.OK == 0
    non_zero = [r for r in Result if r is not Result.OK]
    assert {r.name for r in non_zero} == {"NOT_ACTIVE", "STATE_UNKNOWN",
                                          "INVALID_CONFIGURATION", "INTERNAL_ERROR",
                                          "INVALID_TARGET"}
    assert all(r != 0 for r in non_zero)
    assert len({int(r) for r in Result}) == len(Result)


def test_exceptions_share_one_base_and_match_builtins():
    assert issubclass(ConfigError, GripperLogicError) and issubclass(ConfigError, ValueError)
    assert issubclass(InvalidTimeStepError, GripperLogicError)
    assert issubclass(InvalidTimeStepError, ValueError)


# --- velocity -----------------------------------------------------------------------

def test_standby_commands_zero():
    logic = started(0.03)
    assert [logic.step(0.03, DT) for _ in range(50)] == [0.0] * 50
    assert logic.get_mode() == Mode.STANDBY


def test_opening_commands_plus_grip_vel():
    logic = started(0.03)
    assert logic.open() == Result.OK
    assert logic.step(0.03, DT) == pytest.approx(CFG.grip_vel)
    assert logic.get_mode() == Mode.OPENING
    assert logic.get_cond() == Condition.MOVING


def test_closing_commands_minus_grip_vel():
    logic = started(0.03)
    assert logic.close() == Result.OK
    assert logic.step(0.03, DT) == pytest.approx(-CFG.grip_vel)
    assert logic.get_mode() == Mode.CLOSING
    assert logic.get_cond() == Condition.MOVING


def test_opening_velocity_is_cut_to_reach_max_width_within_one_cycle():
    dt = 0.1  # one cycle at grip_vel (1 mm) is longer than the remaining 0.6 mm
    logic = started(CFG.max_width - 0.0006)
    logic.open()
    v = logic.step(CFG.max_width - 0.0006, dt)
    assert v == pytest.approx(0.0006 / dt)
    assert v < CFG.grip_vel


def test_closing_velocity_is_cut_to_reach_zero_within_one_cycle():
    dt = 0.1
    logic = started(0.0006)
    logic.close()
    v = logic.step(0.0006, dt)
    assert v == pytest.approx(-0.0006 / dt)


def test_velocity_cut_also_holds_between_measurements():
    # Without new widths the logic predicts the width from what it commanded.
    dt = 0.02
    width = CFG.max_width - 0.0007
    logic = started(width)
    logic.open()
    first = logic.step(width, dt)
    assert first == pytest.approx(CFG.grip_vel)        # 0.2 mm of 0.7 mm
    predicted = width + first * dt
    rest = [logic.step(None, dt) for _ in range(4)]
    for v in rest:
        predicted += v * dt
        assert predicted <= CFG.max_width + 1e-15
    assert predicted == pytest.approx(CFG.max_width)
    assert rest[-1] == 0.0


# --- completion ---------------------------------------------------------------------

def test_opening_completes_at_max_width_minus_tolerance():
    logic = started(0.03)
    logic.open()
    assert logic.step(CFG.max_width - TOL - 1e-6, DT) > 0.0
    assert logic.step(CFG.max_width - TOL, DT) == 0.0
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.OPEN, Reason.COMPLETED)


def test_closing_completes_at_tolerance():
    logic = started(0.03)
    logic.close()
    assert logic.step(TOL + 1e-6, DT) < 0.0
    assert logic.step(TOL, DT) == 0.0
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.CLOSED, Reason.COMPLETED)
    assert status.held_width == 0.0


def test_full_stroke_open_then_close_with_a_following_plant():
    plant = Plant(0.0)
    logic = started(plant.width)
    logic.open()
    velocities = run(logic, plant)
    assert max(velocities) == pytest.approx(CFG.grip_vel)
    assert min(velocities) >= 0.0
    assert len(velocities) == pytest.approx((CFG.max_width - TOL) / CFG.grip_vel / DT, abs=3)
    assert logic.get_cond() == Condition.OPEN
    logic.close()
    run(logic, plant)
    assert logic.get_cond() == Condition.CLOSED
    assert logic.status().reason == Reason.COMPLETED
    assert plant.width == pytest.approx(TOL, abs=CFG.grip_vel * DT)


# --- stall: grasp, obstruction, hold --------------------------------------------------

def test_stall_while_closing_is_a_grasp_and_records_the_width():
    plant = Plant(0.05, lower=0.03)
    logic = started(plant.width)
    logic.close()
    velocities = run(logic, plant)
    contact = (0.05 - 0.03) / CFG.grip_vel
    elapsed = len(velocities) * DT
    assert contact + CFG.stall_time - 0.06 <= elapsed <= contact + CFG.stall_time + 0.01
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.CLOSED, Reason.OBJECT_GRASPED)
    assert status.held_width == pytest.approx(0.03)
    assert velocities[-1] == 0.0          # hold_vel defaults to 0: no squeeze
    assert logic.step(plant.width, DT) == 0.0


def test_stall_while_opening_is_an_obstruction():
    plant = Plant(0.01, upper=0.02)
    logic = started(plant.width)
    logic.open()
    run(logic, plant)
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.INTERRUPTED, Reason.OBSTRUCTION)
    assert status.held_width == 0.0
    assert logic.step(plant.width, DT) == 0.0


def test_slow_but_steady_motion_is_not_a_stall():
    # 30 % of grip_vel still covers 0.6 mm per 0.2 s > stall_distance.
    logic = started(0.01)
    logic.open()
    width = 0.01
    for _ in range(2000):
        width += 0.3 * logic.step(width, DT) * DT
    assert logic.get_mode() == Mode.OPENING


def test_only_progress_in_the_direction_of_motion_counts_against_a_stall():
    # Fingers pushed open while closing: the width is not shrinking.
    logic = started(0.03)
    logic.close()
    width, steps = 0.03, 0
    while logic.get_mode() == Mode.CLOSING:
        logic.step(width, DT)
        width += 0.005 * DT
        steps += 1
    assert steps * DT == pytest.approx(CFG.stall_time, abs=2 * DT)
    assert logic.status().reason == Reason.OBJECT_GRASPED


def grasped(hold_vel: float) -> tuple[GripperLogic, Plant]:
    plant = Plant(0.04, lower=0.03)
    logic = started(plant.width, dataclasses.replace(CFG, hold_vel=hold_vel))
    logic.close()
    run(logic, plant)
    assert logic.status().reason == Reason.OBJECT_GRASPED
    return logic, plant


def test_hold_squeeze_after_grasp_keeps_a_small_closing_velocity_in_standby():
    logic, plant = grasped(hold_vel=0.002)
    for _ in range(100):
        v = logic.step(plant.width, DT)
        assert v == pytest.approx(-0.002)
        plant.move(v, DT)
    assert logic.get_mode() == Mode.STANDBY
    assert logic.get_cond() == Condition.CLOSED
    assert logic.status().velocity == pytest.approx(-0.002)


def test_hold_squeeze_never_commands_the_width_below_zero():
    # With no new widths the logic squeezes on its own prediction, down to 0 and no further.
    logic, plant = grasped(hold_vel=0.002)
    dt = 0.1
    predicted = plant.width
    for i in range(200):
        v = logic.step(None if i else plant.width, dt)
        predicted += v * dt
        assert predicted >= -1e-15
    assert predicted == pytest.approx(0.0, abs=1e-15)
    assert logic.step(None, dt) == 0.0


@pytest.mark.parametrize("command, mode, condition", [
    ("stop", Mode.STANDBY, Condition.CLOSED),
    ("close", Mode.STANDBY, Condition.CLOSED),
    ("open", Mode.OPENING, Condition.MOVING),
])
def test_any_command_ends_the_hold_squeeze(command, mode, condition):
    logic, plant = grasped(hold_vel=0.002)
    assert logic.step(plant.width, DT) < 0.0
    assert getattr(logic, command)() == Result.OK
    assert logic.status().velocity == 0.0
    v = logic.step(plant.width, DT)
    assert (logic.get_mode(), logic.get_cond()) == (mode, condition)
    assert v == (pytest.approx(CFG.grip_vel) if mode is Mode.OPENING else 0.0)
    if command == "open":
        assert logic.status().held_width == 0.0
    else:
        assert logic.status().held_width == pytest.approx(0.03)


def test_disable_ends_the_hold_squeeze():
    logic, plant = grasped(hold_vel=0.002)
    logic.disable()
    assert logic.step(plant.width, DT) == 0.0


# --- reasons, timeout, watchdog -------------------------------------------------------

def test_motion_longer_than_timeout_stops_as_interrupted():
    # The plant moves at 40 % of the command: no stall, but a full stroke takes 17.5 s.
    logic = started(0.0)
    logic.open()
    width, steps = 0.0, 0
    dt = 0.01
    while logic.get_mode() == Mode.OPENING:
        width += 0.4 * logic.step(width, dt) * dt
        steps += 1
    assert steps * dt == pytest.approx(CFG.effective_timeout(), abs=2 * dt)
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.INTERRUPTED, Reason.TIMEOUT)
    assert logic.step(width, dt) == 0.0


def test_default_timeout_is_a_full_stroke_times_1_5_plus_1_s():
    assert CFG.effective_timeout() == pytest.approx(0.07 / 0.01 * 1.5 + 1.0)
    faster = GripperConfig(grip_vel=0.02)
    assert faster.effective_timeout() == pytest.approx(0.07 / 0.02 * 1.5 + 1.0)
    assert GripperConfig(motion_timeout=30.0).effective_timeout() == 30.0


def test_watchdog_stops_a_motion_without_fresh_widths():
    logic = started(0.03)
    logic.close()
    assert logic.step(0.03, DT) < 0.0
    steps = 0
    while logic.get_mode() == Mode.CLOSING:
        logic.step(None if steps % 2 else math.nan, DT)   # rejected widths count as missing
        steps += 1
    assert steps * DT == pytest.approx(CFG.width_timeout, abs=1.5 * DT)
    status = logic.status()
    assert (status.condition, status.reason) == (Condition.INTERRUPTED, Reason.WATCHDOG)
    assert status.rejected_widths == (steps + 1) // 2
    assert logic.step(None, DT) == 0.0


def test_gaps_shorter_than_the_watchdog_do_not_stop_a_motion():
    logic = started(0.03)
    logic.open()
    width = 0.03
    for i in range(1000):
        v = logic.step(width if i % 50 == 0 else None, DT)
        width += v * DT
    assert logic.get_mode() == Mode.OPENING


def test_reason_stays_until_the_next_motion_ends():
    logic = started(0.03)
    logic.open()
    logic.stop()
    assert logic.status().reason == Reason.STOPPED
    logic.close()
    logic.step(0.03, DT)
    assert logic.status().reason == Reason.STOPPED
    logic.step(TOL, DT)
    assert logic.status().reason == Reason.COMPLETED


# --- stop, repeats, reversal ----------------------------------------------------------

@pytest.mark.parametrize("command", ["open", "close"])
def test_stop_during_motion_interrupts(command):
    logic = started(0.03)
    getattr(logic, command)()
    logic.step(0.03, DT)
    assert logic.stop() == Result.OK
    status = logic.status()
    assert (status.mode, status.condition, status.reason) == (
        Mode.STANDBY, Condition.INTERRUPTED, Reason.STOPPED)
    assert status.velocity == 0.0
    assert logic.step(0.03, DT) == 0.0


@pytest.mark.parametrize("width", [0.0, 0.03, CFG.max_width])
def test_stop_when_idle_changes_nothing(width):
    logic = started(width)
    before = logic.status()
    assert logic.stop() == Result.OK
    assert logic.status() == before
    assert logic.step(width, DT) == 0.0


def test_open_while_open_succeeds_and_moves_nothing():
    logic = started(CFG.max_width)
    logic.close()
    logic.stop()                      # condition interrupted, width still at max
    assert logic.open() == Result.OK
    assert (logic.get_mode(), logic.get_cond()) == (Mode.STANDBY, Condition.OPEN)
    assert logic.step(CFG.max_width, DT) == 0.0
    assert logic.status().reason == Reason.STOPPED


def test_close_while_closed_succeeds_and_moves_nothing():
    logic = started(0.0)
    assert logic.close() == Result.OK
    assert (logic.get_mode(), logic.get_cond()) == (Mode.STANDBY, Condition.CLOSED)
    assert logic.step(0.0, DT) == 0.0


def test_close_while_holding_an_object_moves_nothing():
    logic, plant = grasped(hold_vel=0.0)
    assert logic.close() == Result.OK
    assert logic.get_mode() == Mode.STANDBY
    assert logic.step(plant.width, DT) == 0.0


def test_open_during_closing_reverses_at_once():
    logic = started(0.03)
    logic.close()
    assert logic.step(0.03, DT) < 0.0
    assert logic.open() == Result.OK
    assert (logic.get_mode(), logic.get_cond()) == (Mode.OPENING, Condition.MOVING)
    assert logic.status().reason == Reason.REVERSED
    assert logic.step(0.03, DT) == pytest.approx(CFG.grip_vel)


def test_close_during_opening_reverses_at_once():
    logic = started(0.03)
    logic.open()
    assert logic.step(0.03, DT) > 0.0
    assert logic.close() == Result.OK
    assert logic.get_mode() == Mode.CLOSING
    assert logic.status().reason == Reason.REVERSED
    assert logic.step(0.03, DT) == pytest.approx(-CFG.grip_vel)


def test_repeating_the_current_motion_keeps_it_running():
    logic = started(0.03)
    logic.open()
    for _ in range(10):
        logic.step(0.03, DT)
    assert logic.open() == Result.OK
    assert logic.status().velocity == pytest.approx(CFG.grip_vel)
    assert logic.status().reason == Reason.NONE


# --- unknown state, measurements, lifecycle ---------------------------------------------

def test_new_logic_is_disabled_like_an_inactive_component():
    logic = GripperLogic()
    assert not logic.enabled
    assert (logic.get_cond(), logic.get_mode()) == (ERROR, ERROR)
    assert [logic.open(), logic.close(), logic.stop()] == [Result.NOT_ACTIVE] * 3
    assert logic.step(0.03, DT) == 0.0


def test_condition_is_unknown_until_a_first_valid_width():
    logic = GripperLogic()
    logic.enable()
    assert logic.get_cond() == -1
    assert logic.get_mode() == Mode.STANDBY
    assert logic.open() == Result.STATE_UNKNOWN
    assert logic.close() == Result.STATE_UNKNOWN
    assert logic.stop() == Result.OK
    assert logic.step(None, DT) == 0.0
    assert logic.step(math.nan, DT) == 0.0
    assert logic.get_cond() == -1
    assert math.isnan(logic.status().width)
    logic.step(0.03, DT)
    assert logic.get_cond() == Condition.INTERRUPTED
    assert logic.open() == Result.OK


@pytest.mark.parametrize("width, condition", [
    (CFG.max_width, Condition.OPEN),
    (CFG.max_width - TOL, Condition.OPEN),
    (CFG.max_width - TOL - 1e-6, Condition.INTERRUPTED),
    (0.03, Condition.INTERRUPTED),
    (TOL + 1e-6, Condition.INTERRUPTED),
    (TOL, Condition.CLOSED),
    (0.0, Condition.CLOSED),
])
def test_condition_on_start_comes_from_the_width(width, condition):
    assert started(width).get_cond() == condition


def test_restart_forgets_the_old_state_and_derives_it_again():
    logic, plant = grasped(hold_vel=0.0)
    logic.disable()
    logic.enable()
    assert logic.get_cond() == -1
    assert logic.status().held_width == 0.0
    logic.step(plant.width, DT)
    assert logic.get_cond() == Condition.INTERRUPTED


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_widths_are_rejected_counted_and_not_used(bad):
    logic = started(0.03)
    logic.open()
    logic.step(0.03, DT)
    for n in range(1, 4):
        logic.step(bad, DT)
        status = logic.status()
        assert status.rejected_widths == n
        assert status.width == 0.03
        assert status.mode == Mode.OPENING


def test_disable_during_motion_ends_it_with_the_given_reason():
    logic = started(0.03)
    logic.close()
    logic.step(0.03, DT)
    logic.disable(Reason.WATCHDOG)
    status = logic.status()
    assert (status.mode, status.condition, status.reason, status.velocity) == (
        Mode.STANDBY, Condition.INTERRUPTED, Reason.WATCHDOG, 0.0)
    assert not logic.enabled
    assert logic.step(0.03, DT) == 0.0
    assert logic.open() == Result.NOT_ACTIVE
    assert (logic.get_cond(), logic.get_mode()) == (ERROR, ERROR)


def test_disable_defaults_to_deactivated_and_refuses_none():
    logic = started(0.03)
    logic.open()
    logic.disable()
    assert logic.status().reason == Reason.DEACTIVATED
    with pytest.raises(ValueError):
        logic.disable(Reason.NONE)


@pytest.mark.parametrize("dt", [0.0, -0.001, math.nan, math.inf])
def test_step_rejects_a_bad_dt_and_changes_nothing(dt):
    logic = started(0.03)
    logic.open()
    logic.step(0.03, DT)
    before = logic.status()
    with pytest.raises(InvalidTimeStepError):
        logic.step(0.03, dt)
    assert logic.status() == before


# --- configuration ------------------------------------------------------------------

def test_defaults_match_the_spec():
    assert (CFG.max_width, CFG.grip_vel) == (0.07, 0.01)
    assert CFG.validated() == CFG


def test_validated_returns_floats():
    cfg = GripperConfig(max_width=1, max_width_limit=2, grip_vel=1, stall_time=1).validated()
    assert all(type(getattr(cfg, f.name)) is float for f in dataclasses.fields(cfg))


@pytest.mark.parametrize("field, value", [
    ("max_width", 0.0), ("max_width", -0.01), ("max_width", math.nan), ("max_width", 0.08),
    ("grip_vel", 0.0), ("grip_vel", -0.01), ("grip_vel", math.inf),
    ("tolerance", 0.0), ("tolerance", 0.035),
    ("stall_distance", 0.0), ("stall_distance", 0.0011),
    ("stall_time", 0.0), ("stall_time", math.nan),
    ("motion_timeout", -1.0), ("motion_timeout", 6.9),
    ("hold_vel", -0.001), ("hold_vel", 0.011),
    ("width_timeout", 0.0),
    ("max_width_limit", 0.0),
    ("grip_vel", True), ("grip_vel", "0.01"), ("grip_vel", None),
])
def test_invalid_configuration_is_rejected_naming_the_field(field, value):
    with pytest.raises(ConfigError) as caught:
        dataclasses.replace(CFG, **{field: value}).validated()
    assert caught.value.field == field
    assert str(caught.value).startswith(caught.value.field + ":")


def test_rejected_configuration_keeps_the_previous_values():
    good = GripperConfig(grip_vel=0.02)
    logic = GripperLogic(good)
    with pytest.raises(ConfigError, match="grip_vel"):
        logic.configure(GripperConfig(grip_vel=-1.0))
    assert logic.config == good


def test_constructor_rejects_an_invalid_configuration():
    with pytest.raises(ConfigError, match="max_width"):
        GripperLogic(GripperConfig(max_width=0.1))


def test_larger_hardware_allows_a_larger_max_width():
    cfg = GripperConfig(max_width=0.1, max_width_limit=0.12).validated()
    assert cfg.max_width == 0.1


def test_new_configuration_applies_at_once_to_a_running_motion():
    logic = started(0.03)
    logic.open()
    assert logic.step(0.03, DT) == pytest.approx(0.01)
    logic.configure(GripperConfig(grip_vel=0.02))
    assert logic.step(0.03, DT) == pytest.approx(0.02)
    logic.configure(GripperConfig(max_width=0.03))
    assert logic.step(0.03, DT) == 0.0
    assert logic.get_cond() == Condition.OPEN


# --- threads ------------------------------------------------------------------------

def test_commands_from_other_threads_while_stepping():
    """ORB threads command and read while the execution thread steps: every snapshot is
    consistent, every command is accepted, and the machine still works afterwards."""
    hold = dataclasses.replace(CFG, hold_vel=0.001)
    logic = started(0.03, hold)
    plant = Plant(0.03, lower=0.01)
    steps = 20_000
    barrier = threading.Barrier(6)
    done = threading.Event()
    errors: list[Exception] = []
    seen_results: set[Result] = set()

    def ticker():
        try:
            barrier.wait()
            for i in range(steps):
                v = logic.step(plant.width if i % 7 else None, DT)
                assert abs(v) <= hold.grip_vel
                before = plant.width
                plant.move(v, DT)
                assert 0.0 <= before + v * DT <= hold.max_width + 1e-12
        except Exception as err:  # reported by the main thread
            errors.append(err)
        finally:
            done.set()

    def commander(commands):
        try:
            barrier.wait()
            while not done.is_set():
                for command in commands:
                    seen_results.add(getattr(logic, command)())
        except Exception as err:
            errors.append(err)

    def reader():
        try:
            barrier.wait()
            while not done.is_set():
                assert logic.get_cond() in {0, 1, 2, 3}
                assert logic.get_mode() in {0, 1, 2}
                assert_consistent(logic.status(), hold)
        except Exception as err:
            errors.append(err)

    threads = [threading.Thread(target=ticker)]
    threads += [threading.Thread(target=reader) for _ in range(2)]
    threads += [threading.Thread(target=commander, args=(c,))
                for c in (["open", "stop"], ["close", "open"], ["stop", "close"])]
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)   # switch threads often: unguarded state shows up in snapshots
    try:
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=60)
    finally:
        sys.setswitchinterval(interval)
    assert not any(t.is_alive() for t in threads)
    assert errors == []
    assert seen_results == {Result.OK}

    # The machine is not wedged: it still stops, and a full open completes.
    assert logic.stop() == Result.OK
    assert logic.step(plant.width, DT) == 0.0
    assert logic.get_mode() == Mode.STANDBY
    assert logic.open() == Result.OK
    run(logic, plant)
    assert logic.get_cond() == Condition.OPEN
    assert plant.width >= hold.max_width - hold.tolerance


def assert_consistent(status, cfg):
    """The invariants any snapshot must satisfy, whichever thread took it."""
    v = status.velocity
    assert abs(v) <= cfg.grip_vel
    if status.mode is Mode.OPENING:
        assert v >= 0.0 and status.condition is Condition.MOVING
    elif status.mode is Mode.CLOSING:
        assert v <= 0.0 and status.condition is Condition.MOVING
    elif status.held_width > 0.0:
        assert -cfg.hold_vel <= v <= 0.0 and status.condition is Condition.CLOSED
    else:
        assert v == 0.0 and status.condition is not Condition.MOVING
