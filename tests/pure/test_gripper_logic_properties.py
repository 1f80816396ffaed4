"""Invariants of the gripper state machine over random configurations and command sequences."""

from __future__ import annotations

import dataclasses
import math

from hypothesis import given, strategies as st

from gripper_logic import (
    Condition,
    ConfigError,
    GripperConfig,
    GripperLogic,
    Mode,
    Reason,
    Result,
)
from logic_cases import EPS, SETTINGS, configs

COMMANDS = st.sampled_from(["open", "close", "open", "close", "stop", "disable", "enable"])
FEEDS = st.sampled_from(["measure"] * 6 + ["none", "nan", "inf"])
STEPS = st.tuples(st.just("step"), FEEDS, st.integers(10, 1000), st.integers(1, 300))


@SETTINGS
@given(cfg=configs(), data=st.data())
def test_velocity_invariants_over_random_command_sequences(cfg, data):
    """Checked after every step: |v| <= grip_vel, v = 0 in standby except the hold
    squeeze, the sign of v follows the mode, and the commanded width stays in range."""
    start = data.draw(st.floats(0.0, 1.0)) * cfg.max_width
    lower = data.draw(st.floats(0.0, 1.0)) * start          # faces of an object or obstacle
    upper = start + data.draw(st.floats(0.0, 1.0)) * (cfg.max_width - start)
    width = start
    logic = GripperLogic(cfg)
    logic.enable()
    enabled, estimate = True, math.nan   # the model: what the logic may know

    for op in data.draw(st.lists(st.one_of(COMMANDS, STEPS), min_size=4, max_size=30)):
        if op == "enable":
            if not enabled:
                estimate = math.nan
            logic.enable()
            enabled = True
        elif op == "disable":
            logic.disable()
            enabled = False
        elif op in ("open", "close", "stop"):
            result = getattr(logic, op)()
            if not enabled:
                assert result is Result.NOT_ACTIVE
            elif math.isnan(estimate) and op != "stop":
                assert result is Result.STATE_UNKNOWN
            else:
                assert result is Result.OK
        else:
            _, feed, cycles_per_stroke, repeat = op
            dt = cfg.max_width / cfg.grip_vel / cycles_per_stroke
            for _ in range(repeat):
                fed = {"measure": width, "none": None, "nan": math.nan, "inf": math.inf}[feed]
                v = logic.step(fed, dt)
                status = logic.status()
                if enabled and feed == "measure":
                    estimate = width
                assert abs(v) <= cfg.grip_vel
                if not enabled or math.isnan(estimate):
                    assert v == 0.0
                elif status.mode is Mode.OPENING:
                    assert v >= 0.0
                elif status.mode is Mode.CLOSING:
                    assert v <= 0.0
                elif status.held_width > 0.0:
                    assert status.condition is Condition.CLOSED
                    assert -cfg.hold_vel <= v <= 0.0
                else:
                    assert v == 0.0
                if enabled and not math.isnan(estimate):
                    estimate += v * dt
                    assert -EPS <= estimate <= cfg.max_width + EPS
                width = min(upper, max(lower, width + v * dt))
        status = logic.status()
        assert logic.get_cond() == (int(status.condition) if enabled else -1)
        if enabled:
            assert (status.condition is Condition.UNKNOWN) == math.isnan(estimate)
        assert (status.mode is Mode.STANDBY) == (status.condition is not Condition.MOVING)


@SETTINGS
@given(cfg=configs(), fraction=st.floats(0.0, 1.0))
def test_condition_on_start_follows_the_width(cfg, fraction):
    width = fraction * cfg.max_width
    logic = GripperLogic(cfg)
    logic.enable()
    logic.step(width, 0.001)
    if width >= cfg.max_width - cfg.tolerance:
        expected = Condition.OPEN
    elif width <= cfg.tolerance:
        expected = Condition.CLOSED
    else:
        expected = Condition.INTERRUPTED
    assert logic.get_cond() == expected


@SETTINGS
@given(cfg=configs(), fraction=st.floats(0.0, 1.0), cycles=st.integers(5, 2000))
def test_a_free_motion_always_completes_and_never_overshoots(cfg, fraction, cycles):
    dt = cfg.max_width / cfg.grip_vel / cycles   # any cycle, also longer than stall_time
    width = fraction * cfg.max_width
    logic = GripperLogic(cfg)
    logic.enable()
    logic.step(width, dt)
    for command, condition in ((logic.open, Condition.OPEN), (logic.close, Condition.CLOSED)):
        assert command() is Result.OK
        for _ in range(int(cfg.effective_timeout() / dt) + 2):
            width += logic.step(width, dt) * dt
            assert -EPS <= width <= cfg.max_width + EPS
            if logic.get_mode() == Mode.STANDBY:
                break
        assert logic.get_cond() == condition
        assert logic.status().reason in (Reason.COMPLETED, Reason.NONE)


FIELDS = [f.name for f in dataclasses.fields(GripperConfig)]


@SETTINGS
@given(field=st.sampled_from(FIELDS),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5)))
def test_a_rejected_configuration_leaves_the_logic_unchanged(field, value):
    logic = GripperLogic()
    before = logic.config
    candidate = dataclasses.replace(before, **{field: value})
    try:
        logic.configure(candidate)
    except ConfigError as err:
        assert err.field in FIELDS
        assert logic.config == before
    else:
        assert logic.config == candidate.validated()
        assert logic.config.validated() == logic.config


@SETTINGS
@given(cfg=configs(), data=st.data())
def test_changes_moves_with_every_change_of_mode_condition_or_enabled(cfg, data):
    """The data path reads ``changes`` without the lock and looks at mode and condition
    only when it moved: a change it did not follow would be a status never sent."""
    logic = GripperLogic(cfg)
    widths = st.floats(0.0, 1.0).map(lambda f: f * cfg.max_width)
    ops = st.one_of(COMMANDS, st.tuples(st.just("move_to"), widths),
                    st.tuples(st.just("step"), st.one_of(st.none(), widths), st.integers(1, 400)))
    for op in data.draw(st.lists(ops, min_size=4, max_size=40)):
        before = (logic.changes, logic.get_mode(), logic.get_cond(), logic.enabled)
        if isinstance(op, str):
            getattr(logic, op)()
        elif op[0] == "move_to":
            logic.move_to(op[1])
        else:
            for _ in range(op[2]):
                logic.step(op[1], cfg.max_width / cfg.grip_vel / 100)
        after = (logic.changes, logic.get_mode(), logic.get_cond(), logic.enabled)
        if after[1:] != before[1:]:
            assert after[0] != before[0], (op, before, after)
