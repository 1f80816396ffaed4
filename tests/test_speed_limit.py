"""Commands the hardware can trust (issue 10), without CORBA: every parameter bounded,
grip_vel and hold_vel at most the unit's gripper speed limit, refused at once through
rtmlite's validator hook and where the configuration applies, and the data path's last
line of defence on the gripper velocity sent."""
import logging
import math
import os
import re

import pytest
from hypothesis import given, settings, strategies as st

import RH_HandCtrlWrapper as w
import gripper_logic as gl
import rh_data_path as data_path
import rh_hardware as rh
import rh_parameters as params

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
N = 6
DT = 0.001
LIMIT = rh.GRIPPER_SPEED_LIMIT_M_S


def settings_for(**overrides):
    raw = dict(params.DEFAULT_RAW)
    raw.update({k: str(v) for k, v in overrides.items()})
    return params.parse_settings(raw)


def refused(name, overrides):
    with pytest.raises(params.SettingsError) as err:
        settings_for(**overrides)
    assert err.value.name == name, str(err.value)
    return str(err.value)


# ---- the bounds of every parameter ---------------------------------------------------------

ABSURD = [p.name for p in params.PARAMETERS if p.unit.startswith("length") or p.unit == "s"]


def test_every_length_speed_and_time_is_in_the_absurd_list():
    assert set(ABSURD) == {"max_width", "grip_vel", "tolerance", "stall_distance", "stall_time",
                           "motion_timeout", "hold_vel", "width_timeout", "jointvel_timeout",
                           "speed_limit"}


@pytest.mark.parametrize("unit", ["m", "mm"])
@pytest.mark.parametrize("name", ABSURD + ["status_rate"])
def test_1e308_is_refused_for_every_length_speed_time_and_rate(name, unit):
    base = {"length_unit": unit}
    if unit == "mm":
        base.update(max_width=70, grip_vel=10, tolerance=0.5, stall_distance=0.5)
    refused(name, dict(base, **{name: "1e308"}))


BOUNDS = [  # (parameter, value, other values, how the message says why)
    ("max_width", "0.0701", {}, r"exceeds the hardware's stroke"),
    ("tolerance", "0.08", {}, r"0.08 m is beyond the stroke of 0.07 m"),
    ("tolerance", "0.035", {}, r"must be below half of max_width"),
    ("stall_distance", "0.08", {}, r"0.08 m is beyond the stroke of 0.07 m"),
    ("stall_distance", "0.0011", {}, r"a free motion would look like a stall"),
    ("stall_time", "3600.5", {}, r"must be <= 3600 s \(an hour\)"),
    ("motion_timeout", "3601", {}, r"must be <= 3600 s \(an hour\)"),
    ("motion_timeout", "6.9", {}, r"shorter than a full stroke"),
    ("width_timeout", "1e9", {}, r"must be <= 3600 s"),
    ("jointvel_timeout", "3601", {}, r"must be <= 3600 s"),
    ("status_rate", "1000.5", {}, r"must be <= 1000 Hz \(the execution context's rate\)"),
    ("jointnum", "65", {}, r"must be <= 64"),
    ("grip_vel", "0.06", {}, r"0.06 m/s is above the gripper speed limit of 0.05 m/s "
                             r"\(speed_limit: 0, the RH unit's\)"),
    ("grip_vel", "1e3", {}, r"1000 m/s is above the gripper speed limit of 0.05 m/s"),
    ("grip_vel", "60", {"length_unit": "mm", "max_width": "70", "tolerance": "0.5",
                        "stall_distance": "0.5"}, r"60 mm/s is above the gripper speed "
                                                  r"limit of 50 mm/s"),
    ("hold_vel", "0.06", {}, r"0.06 m/s is above the gripper speed limit of 0.05 m/s"),
    ("hold_vel", "0.02", {}, r"exceeds grip_vel=0.01"),
    ("grip_vel", "0.2", {"speed_limit": "0.1"}, r"above the gripper speed limit of 0.1 m/s "
                                                r"\(speed_limit\)"),
    ("speed_limit", "1.5", {}, r"1.5 m/s is above the ceiling of 1 m/s"),
    ("speed_limit", "1001", {"length_unit": "mm", "max_width": "70", "grip_vel": "10",
                             "tolerance": "0.5", "stall_distance": "0.5"},
     r"1001 mm/s is above the ceiling of 1000 mm/s"),
]


@pytest.mark.parametrize("name, value, others, why", BOUNDS,
                         ids=["%s=%s" % (b[0], b[1]) for b in BOUNDS])
def test_each_bound_is_refused_with_its_reason(name, value, others, why):
    message = refused(name, dict(others, **{name: value}))
    assert re.search(why, message), message


@pytest.mark.parametrize("overrides", [
    {"grip_vel": "0.05", "hold_vel": "0.05"},                       # at the limit
    {"speed_limit": "0.1", "grip_vel": "0.08", "hold_vel": "0.06"},  # another unit's limit
    {"length_unit": "mm", "max_width": "70", "grip_vel": "50", "tolerance": "0.5",
     "stall_distance": "0.5"},
    {"stall_time": "3600", "motion_timeout": "3600", "width_timeout": "3600",
     "jointvel_timeout": "3600", "status_rate": "1000", "jointnum": "64",
     "speed_limit": "1"},
])
def test_values_at_their_bounds_are_accepted(overrides):
    s = settings_for(**overrides)
    assert s.gripper.grip_vel <= s.speed_limit


def test_the_speed_limit_in_force_is_the_units_unless_configured():
    assert settings_for().speed_limit == LIMIT
    assert settings_for(speed_limit="0.1").speed_limit == 0.1
    assert settings_for(length_unit="mm", max_width=70, grip_vel=10, tolerance=0.5,
                        stall_distance=0.5, speed_limit=20).speed_limit == pytest.approx(0.02)


def test_the_status_rate_bound_is_the_rate_of_the_committed_rtc_conf():
    with open(os.path.join(REPO, "rtc.conf"), encoding="utf-8") as f:
        rate = re.search(r"^exec_cxt\.periodic\.rate:\s*(\S+)", f.read(), re.M).group(1)
    assert float(rate) == params.EC_RATE_HZ


def test_the_readme_table_shows_every_bound():
    table = params.markdown_table()
    for p in params.PARAMETERS:
        row = next(line for line in table.splitlines() if line.startswith("| `%s` |" % p.name))
        assert "`%s`" % p.check in row and p.limits in row
    assert "<= speed_limit" in table and "<= 1 m/s" in table and "0<x<=3600" in table


# ---- refused at once (rtmlite's hook) and where it applies (OpenRTM) -------------------------

@pytest.fixture
def component():
    comp = w.RH_HandCtrlWrapper(None)
    assert comp._take_configuration(activation=True)
    return comp


def set_conf(comp, **values):
    for name, value in values.items():
        comp._holders[params.PARAMETER_NAMES.index(name)][0] = str(value)


def store(comp, **values):
    """What a configuration set holds before it is applied (rtconf set, inactive)."""
    active = comp.getConfigService().getActiveConfigurationSet()
    for name, value in values.items():
        active.setProperty(name, str(value))


@pytest.fixture
def active(component):
    component._jgv_out.write = component._status_out.write = lambda *a: True
    assert component.onActivated(0) == w.RTC.RTC_OK
    return component


@pytest.mark.parametrize("name, value, why", [
    ("grip_vel", "1e308", "above the gripper speed limit of 0.05 m/s"),
    ("grip_vel", "1e3", "above the gripper speed limit of 0.05 m/s"),
    ("grip_vel", "0.06", "above the gripper speed limit of 0.05 m/s"),
    ("hold_vel", "0.02", "exceeds grip_vel=0.01"),
    ("hold_vel", "0.06", "above the gripper speed limit of 0.05 m/s"),
    ("max_width", "0.08", "exceeds the hardware's stroke"),
    ("speed_limit", "1e308", "above the ceiling of 1 m/s"),
])
def test_while_active_the_hook_refuses_a_value_over_a_bound_at_once(active, name, value,
                                                                    why):
    message = active.onConfigurationValue(name, value)
    assert message is not None and message.startswith(name + ": ") and why in message
    assert active.onConfigurationValue(name, params.DEFAULT_RAW[name]) is None


def test_the_hook_judges_a_value_among_the_set_it_joins(active):
    store(active, grip_vel="0.03")
    assert active.onConfigurationValue("hold_vel", "0.02") is None     # 0.02 <= 0.03
    store(active, length_unit="mm")                                    # for the next activation
    assert "10 m/s is above" in active.onConfigurationValue("grip_vel", "10")   # m in force
    assert active.onConfigurationValue("length_unit", "mm") is None


@pytest.mark.parametrize("name, value", [("grip_vel", "1e308"), ("grip_vel", "1e3"),
                                         ("max_width", "1e308"), ("speed_limit", "2e3")])
def test_while_inactive_a_value_wrong_in_every_unit_is_refused_at_once(component, name,
                                                                      value):
    assert component.onConfigurationValue(name, value).startswith(name + ": ")


def test_while_inactive_a_length_right_in_another_unit_waits_for_the_activation(component,
                                                                               caplog):
    """The same set may change length_unit (an RTSProfile restoring a system in mm):
    70 is no max_width in m, but it is in mm."""
    for name, value in (("max_width", "70"), ("grip_vel", "10"), ("tolerance", "0.5"),
                        ("stall_distance", "0.5")):
        assert component.onConfigurationValue(name, value) is None
    assert component.onConfigurationValue("grip_vel", "60") is not None   # in m and in mm
    set_conf(component, grip_vel="0.06")                  # stored and bound while inactive
    with caplog.at_level(logging.ERROR, "RH_HandCtrlWrapper"):
        assert component._take_configuration(activation=True)
    assert component._logic.config.grip_vel == 0.01       # refused where it applies
    assert "configuration refused, grip_vel=0.01 stays in force: grip_vel: 0.06 m/s is " \
           "above the gripper speed limit" in caplog.text


def test_a_conflict_naming_another_parameter_is_left_to_the_apply_point(active):
    assert active.onConfigurationValue("grip_vel", "0.002") is None  # names stall_distance


@pytest.mark.parametrize("name, value", [("grip_vel", "1e308"), ("grip_vel", "0.06"),
                                         ("hold_vel", "0.02"), ("hold_vel", "0.06")])
def test_where_it_applies_a_value_over_a_bound_leaves_the_one_in_force(component, caplog,
                                                                      name, value):
    """OpenRTM never calls the hook: the value reaches the bound variable."""
    set_conf(component, **{name: value})
    with caplog.at_level(logging.ERROR, "RH_HandCtrlWrapper"):
        component._update_live_configuration()
    cfg = component._logic.config
    assert (cfg.grip_vel, cfg.hold_vel) == (0.01, 0.0)
    assert component._path.settings.gripper.grip_vel == 0.01
    assert "configuration refused, %s=%s stays in force" % (
        name, params.DEFAULT_RAW[name]) in caplog.text


def test_speed_limit_applies_at_the_next_activation(component, caplog):
    set_conf(component, speed_limit="0.1")
    with caplog.at_level(logging.INFO, "RH_HandCtrlWrapper"):
        component._update_live_configuration()
    assert "speed_limit=0.1 will apply at the next activation" in caplog.text
    assert component._settings.speed_limit == LIMIT
    set_conf(component, grip_vel="0.08")
    component._update_live_configuration()
    assert component._logic.config.grip_vel == 0.01        # over the limit in force
    assert component._take_configuration(activation=True)
    assert component._settings.speed_limit == 0.1
    assert component._logic.config.grip_vel == 0.08


# ---- the last line of defence in the data path ----------------------------------------------

class RunawayLogic(gl.GripperLogic):
    """Fault injection: a gripper logic that commands ``runaway`` (the real one cannot)."""

    runaway = 0.0

    def step(self, width, dt):
        super().step(width, dt)
        return self.runaway


def runaway_path(unit="m", **overrides):
    lengths = {"length_unit": unit}
    if unit == "mm":
        lengths.update(max_width=70, grip_vel=10, tolerance=0.5, stall_distance=0.5)
    s = settings_for(**dict(lengths, **overrides))
    logic = RunawayLogic(s.gripper)
    logic.enable()
    return data_path.DataPath(logic, s)


@pytest.mark.parametrize("unit", ["m", "mm"])
@pytest.mark.parametrize("runaway, sent", [
    (206.6, 0.01), (-1e308, -0.01), (math.inf, 0.0), (-math.inf, 0.0), (math.nan, 0.0),
    (0.0100001, 0.01), (-0.01, -0.01), (0.0, 0.0),
])
def test_the_gripper_velocity_sent_is_finite_and_within_grip_vel(unit, runaway, sent):
    path = runaway_path(unit)
    path.logic.runaway = runaway
    path.step(0.0, DT, None)
    assert path.joint_grip_vel[N] == pytest.approx(sent * path.unit.per_metre, rel=1e-12)
    assert path.clamped == (0 if -0.01 <= runaway <= 0.01 else 1)


def test_the_bound_is_the_smaller_of_grip_vel_and_the_speed_limit():
    path = runaway_path(speed_limit="0.1", grip_vel="0.08")
    path.logic.runaway = -1.0
    path.step(0.0, DT, None)
    assert path.joint_grip_vel[N] == -0.08
    path.settings = settings_for(speed_limit="0.1", grip_vel="0.02")   # a live change
    path.step(DT, DT, None)
    assert path.joint_grip_vel[N] == -0.02
    assert path.clamped == 2


def test_the_clamp_is_counted_and_warned_about_at_most_every_5_s(caplog):
    path = runaway_path()
    path.logic.runaway = 1.0
    with caplog.at_level(logging.WARNING, "RH_HandCtrlWrapper"):
        for i in range(1000):                                 # one second at 1 kHz
            path.step(i * DT, DT, None)
        path.step(data_path.WARNING_INTERVAL + 0.5, DT, None)
    messages = [r.getMessage() for r in caplog.records]
    assert len(messages) == 2 and path.clamped == 1001
    assert "the gripper logic commanded 1.0 m/s, beyond min(grip_vel, speed limit) = " \
           "0.01 m/s: 0.01 m/s sent; 1 clamped since start" in messages[0]
    assert "1001 clamped since start (999 similar" in messages[1]


# ---- property: nothing makes the gripper velocity exceed grip_vel or not finite -------------

LENGTHS = {"m": {}, "mm": {"max_width": "70", "grip_vel": "10", "tolerance": "0.5",
                           "stall_distance": "0.5"}}
speeds = st.sampled_from(["0.001", "0.005", "0.01", "0.02", "0.05", "0.06", "0.5", "1e3",
                          "1e308", "nan", "-0.01", "0"])
changes = st.tuples(st.just("configure"), st.sampled_from(
    ["grip_vel"] * 4 + ["hold_vel"] * 3 + ["max_width", "tolerance", "stall_distance",
                                           "stall_time", "motion_timeout", "width_timeout"]),
    speeds)
widths = st.one_of(st.floats(-0.02, 0.09), st.just(math.nan), st.just(math.inf),
                   st.just(None), st.just(None))                   # None: no sample (stale)
cycles = st.tuples(st.just("cycle"), widths,
                   st.sampled_from([5e-324, 1e-300, 1e-12, 1e-6, 1e-3, 1e-3, 0.02, 10.0]),
                   st.integers(1, 50))
calls = st.sampled_from(["open", "close", "stop", "open", "close"])


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(["m", "mm"]), st.floats(0.0, 0.07),
       st.lists(st.one_of(changes, changes, cycles, calls), min_size=3, max_size=60))
def test_no_sequence_makes_the_gripper_velocity_exceed_grip_vel_or_not_finite(unit, start,
                                                                              operations):
    """Configuration changes (applied only when they check, as the component does), ThPos
    widths (jumps, NaN and inf dropped, none for a while), service calls and any dt: the
    velocity sent never exceeds the grip_vel in force, is finite, and the clamp never acts."""
    raw = dict(params.DEFAULT_RAW, length_unit=unit, **LENGTHS[unit])
    s = params.parse_settings(raw)
    logic = gl.GripperLogic(s.gripper)
    logic.enable()
    path = data_path.DataPath(logic, s)
    per_metre = path.unit.per_metre
    now = 0.0
    path.take_thpos([0.0] * N + [start * per_metre], now)
    path.step(now, DT, path.width)
    for op in operations:
        if op[0] == "configure":
            _, name, text = op
            value = text if unit == "m" or text in ("nan", "0") else repr(float(text) * 1000)
            candidate = dict(raw, **{name: value})
            try:
                s = params.parse_settings(candidate)
            except params.SettingsError:
                continue
            raw = candidate
            logic.configure(s.gripper)
            path.settings = s
        elif op[0] == "cycle":
            _, width, dt, repeat = op
            for _ in range(repeat):
                now += dt
                taken = width is not None and path.take_thpos(
                    [0.0] * N + [width * per_metre], now)
                path.step(now, dt, path.width if taken else None)
                sent = path.joint_grip_vel[N]
                assert math.isfinite(sent)
                assert abs(sent) <= path.settings.gripper.grip_vel * per_metre
        else:
            getattr(logic, op)()
    assert path.clamped == 0
