"""rh_data_path without CORBA: ThPos/JointVel samples -> Th, JointGripVel, GripperStatus
around a real GripperLogic; bad samples dropped, counted and warned about (rate-limited);
the last line of defence on the gripper velocity sent."""
import logging
import math

import pytest
from hypothesis import given, settings, strategies as st

import gripper_logic as gl
import rh_data_path as data_path
import rh_hardware as rh
import rh_parameters as params
from configurations import MM_LENGTHS, settings_for
from hypothesis_profiles import examples
from port_samples import BAD_SAMPLES, BAD_THPOS, GOOD_JV, GOOD_WIDTH, N, thpos

DT = 0.001


def make_path(unit="m", logic_type=gl.GripperLogic, **overrides):
    """A DataPath around an enabled ``logic_type``, lengths in ``unit``."""
    s = settings_for(unit, **overrides)
    logic = logic_type(s.gripper)
    logic.enable()
    return data_path.DataPath(logic, s)


# ---- the data path ----------------------------------------------------------------------

def test_thpos_gives_th_and_the_width_in_metres():
    path = make_path("mm")
    sample = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 42.0]
    assert path.take_thpos(sample, 0.0)
    assert path.th == sample[:N]
    assert path.width == pytest.approx(0.042)


@pytest.mark.parametrize("sample", [
    [0.0] * N, [0.0] * (N + 2), [], [0.0] * N + [math.nan], [math.inf] + [0.0] * N,
])
def test_bad_thpos_is_dropped_counted_and_unused(sample):
    path = make_path()
    path.take_thpos([1.0] * N + [0.05], 0.0)
    assert not path.take_thpos(sample, 0.0)
    assert path.dropped["ThPos"] == 1
    assert path.th == [1.0] * N and path.width == 0.05


def test_warnings_about_bad_samples_are_rate_limited(caplog):
    path = make_path()
    with caplog.at_level(logging.WARNING, "RH_HandCtrlWrapper"):
        for i in range(1000):
            path.take_jointvel([math.nan] * N, i * DT)        # one second of NaNs at 1 kHz
        path.take_jointvel([0.0] * 3, data_path.WARNING_INTERVAL + 0.5)
    messages = [r.getMessage() for r in caplog.records]
    assert len(messages) == 2
    assert "JointVel[0] is not finite" in messages[0]
    assert "3 values, expected 6" in messages[1] and "999 similar" in messages[1]
    assert "1001 dropped" in messages[1]
    assert path.dropped["JointVel"] == 1001


def test_joint_velocities_pass_through_unchanged_until_stale():
    path = make_path(jointvel_timeout=0.05)
    velocities = [0.1, -0.2, 0.3, -0.4, 0.5, -0.123456789]
    path.step(0.0, DT, None)
    assert path.joint_grip_vel == [0.0] * (N + 1)           # nothing received yet
    path.take_jointvel(velocities, 1.0)
    path.step(1.0, DT, None)
    assert path.joint_grip_vel[:N] == velocities
    path.step(1.049, DT, None)
    assert path.joint_grip_vel[:N] == velocities            # within the timeout
    path.step(1.0501, DT, None)
    assert path.joint_grip_vel == [0.0] * (N + 1)           # stale RMRC
    path.take_jointvel(velocities, 2.0)
    path.step(2.0, DT, None)
    assert path.joint_grip_vel[:N] == velocities


def test_gripper_velocity_goes_last_in_the_length_unit():
    path = make_path("mm")
    path.take_thpos([0.0] * N + [50.0], 0.0)
    path.step(0.0, DT, path.width)
    assert path.logic.close() == gl.Result.OK
    path.step(DT, DT, None)
    assert path.joint_grip_vel[N] == pytest.approx(-10.0)   # mm/s
    path.stop_output()
    assert path.joint_grip_vel == [0.0] * (N + 1)


def test_status_is_written_on_change_and_periodically():
    path = make_path(status_rate=10)
    assert path.status_due(0.0)                              # first: always
    assert path.status == [0.0, -1.0, -1.0, 0.0, 0.0]         # STANDBY, UNKNOWN, no width
    assert not path.status_due(0.05)
    path.take_thpos([0.0] * N + [0.03], 0.05)
    path.step(0.05, DT, path.width)
    assert path.status_due(0.051)                            # condition became known
    assert path.status == [0.0, float(gl.Condition.INTERRUPTED), 0.03, 0.0, 0.0]
    assert not path.status_due(0.1)
    assert path.status_due(0.152)                            # 10 Hz tick
    path.logic.close()
    assert path.status_due(0.153)
    assert path.status[:2] == [float(gl.Mode.CLOSING), float(gl.Condition.MOVING)]


def test_a_grasp_shows_in_the_status():
    path = make_path()
    width, now = 0.05, 0.0
    path.take_thpos([0.0] * N + [width], now)
    path.step(now, DT, width)
    path.logic.close()
    for _ in range(3000):                                    # fingers stop at 0.03
        now += DT
        velocity = path.logic.status().velocity
        width = max(0.03, width + velocity * DT)
        path.take_thpos([0.0] * N + [width], now)
        path.step(now, DT, width)
        path.status_due(now)
        if path.status[0] == gl.Mode.STANDBY:
            break
    assert path.status == [0.0, 0.0, pytest.approx(0.03), pytest.approx(0.03),
                           float(gl.Reason.OBJECT_GRASPED)]


def test_status_reads_not_active_after_disable():
    path = make_path()
    path.status_due(0.0)
    path.logic.disable(gl.Reason.DEACTIVATED)
    path.fill_status()
    assert path.status[:2] == [-1.0, -1.0]


samples = st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                             st.floats(-10, 10)), max_size=9)


def _detailed_checks_pass(path, port, values):
    try:
        rh.check_finite(values, port)
        path._check_plausible(port, values)
        return True
    except rh.PortDataError:
        return False


edges = st.sampled_from([rh.PLAUSIBLE_ANGLE_RAD, -rh.PLAUSIBLE_ANGLE_RAD,
                         math.nextafter(rh.PLAUSIBLE_ANGLE_RAD, math.inf), -rh.PLAUSIBLE_WIDTH_MARGIN_M,
                         rh.GRIPPER_MAX_WIDTH_M + rh.PLAUSIBLE_WIDTH_MARGIN_M, 80.0, -10.0, 1e300])
values7 = st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-8, 8),
                             edges), min_size=N + 1, max_size=N + 1)


@settings(max_examples=examples(500), deadline=None)
@given(values7, st.sampled_from(["m", "mm"]))
def test_the_fast_bounds_check_accepts_exactly_what_the_detailed_checks_accept(values, unit):
    path = make_path(unit)
    for port, sample in (("ThPos", values), ("JointVel", values[:N])):
        assert path._within_bounds(port, sample) == _detailed_checks_pass(path, port, sample)


@settings(max_examples=examples(300), deadline=None)
@given(st.lists(st.tuples(samples, samples), max_size=40))
def test_no_input_crashes_the_path_or_reaches_the_output_unchecked(cycles):
    path = make_path()
    path.take_thpos([0.0] * N + [0.04], 0.0)
    path.logic.close()
    now = 0.0
    for thpos_sample, jointvel in cycles:
        now += DT
        before = list(path.th)
        width = path.width if path.take_thpos(thpos_sample, now) else None
        if width is None:
            assert path.th == before
        else:
            assert path.th == thpos_sample[:N]
        path.take_jointvel(jointvel, now)
        path.step(now, DT, width)
        path.status_due(now)
        out = path.joint_grip_vel
        assert len(out) == N + 1 and all(math.isfinite(v) for v in out)
        assert all(math.isfinite(v) for v in path.status)


# ---- bad samples of every kind, in m and mm --------------------------------------------

@pytest.mark.parametrize("what, make", BAD_SAMPLES, ids=[b[0] for b in BAD_SAMPLES])
def test_the_data_path_drops_each_bad_joint_velocity_sample(what, make):
    path = make_path()
    assert path.take_jointvel(GOOD_JV, 0.0)
    assert not path.take_jointvel(make(N), 0.001)
    path.step(0.002, 0.001, None)
    assert path.joint_grip_vel == GOOD_JV + [0.0]     # the last good sample stays in use
    assert path.dropped == {"ThPos": 0, "JointVel": 1}


@pytest.mark.parametrize("what, make", BAD_THPOS, ids=[b[0] for b in BAD_THPOS])
@pytest.mark.parametrize("unit", ["m", "mm"])
def test_the_data_path_drops_each_bad_thpos_sample(what, make, unit):
    path = make_path(unit)
    good = thpos(GOOD_WIDTH * (1000 if unit == "mm" else 1), 0.25)
    assert path.take_thpos(good, 0.0)
    assert not path.take_thpos(make(N), 0.001)
    assert path.th == [0.25] * N and path.width == pytest.approx(GOOD_WIDTH)
    assert path.dropped == {"ThPos": 1, "JointVel": 0}


# ---- the last line of defence in the data path ----------------------------------------------

class RunawayLogic(gl.GripperLogic):
    """Fault injection: a gripper logic that commands ``runaway`` (the real one cannot)."""

    runaway = 0.0

    def step(self, width, dt):
        super().step(width, dt)
        return self.runaway


def runaway_path(unit="m", **overrides):
    return make_path(unit, RunawayLogic, **overrides)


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

LENGTHS = {"m": {}, "mm": MM_LENGTHS}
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


@settings(max_examples=examples(300), deadline=None)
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
