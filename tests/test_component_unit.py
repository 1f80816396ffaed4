"""RH_HandCtrlWrapper without CORBA: the parameter table and what is derived from it, the
configuration rules, and the per-cycle data path (ThPos/JointVel -> Th, JointGripVel,
GripperStatus) around a real GripperLogic."""
import logging
import math
import os

import pytest
from hypothesis import given, settings, strategies as st

import RH_HandCtrlWrapper as w
import gripper_logic as gl
import rh_hardware as rh
import rh_parameters as params
import rh_data_path as data_path

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
N = 6
DT = 0.001


def settings_for(**overrides):
    raw = dict(params.DEFAULT_RAW)
    raw.update({k: str(v) for k, v in overrides.items()})
    return params.parse_settings(raw)


def make_path(**overrides):
    s = settings_for(**overrides)
    logic = gl.GripperLogic(s.gripper)
    logic.enable()
    return data_path.DataPath(logic, s)


# ---- the table and its derivations ------------------------------------------------------

def test_spec_defaults_are_the_tables_and_the_logics():
    spec = w.rh_handctrlwrapper_spec
    pairs = dict(zip(spec[0::2], spec[1::2]))
    for p in params.PARAMETERS:
        assert pairs["conf.default." + p.name] == p.default
        assert pairs["conf.__type__." + p.name] == p.type
    assert (pairs["conf.default.max_width"], pairs["conf.default.grip_vel"],
            pairs["conf.default.jointnum"]) == ("0.07", "0.01", "6")   # the spec's defaults
    assert params.parse_settings(params.DEFAULT_RAW).gripper == gl.GripperConfig().validated()
    assert spec[-1] == "" and len(spec) % 2 == 1


def test_committed_conf_file_is_the_generated_one():
    with open(os.path.join(REPO, "RH_HandCtrlWrapper.conf"), encoding="utf-8") as f:
        assert f.read() == params.conf_text(), "run: python docs/gen_params.py"


def test_readme_table_is_the_generated_one():
    with open(os.path.join(REPO, "README.md"), encoding="utf-8") as f:
        assert params.markdown_table() in f.read(), "run: python docs/gen_params.py"


@pytest.mark.parametrize("name, text", [
    ("grip_vel", "abc"), ("grip_vel", "nan"), ("grip_vel", "-0.01"), ("grip_vel", "0"),
    ("max_width", "inf"), ("jointnum", "0"), ("jointnum", "1.5"), ("jointnum", ""),
    ("length_unit", "Mm"), ("motion_timeout", "-1"), ("status_rate", "0"),
    ("jointvel_timeout", "x"),
])
def test_bad_values_are_refused_by_name(name, text):
    with pytest.raises(params.SettingsError) as err:
        params.parse_value(name, text)
    assert err.value.name == name and repr(text) in str(err.value)


def test_lengths_are_read_in_the_length_unit():
    s = settings_for(length_unit="mm", max_width=70, grip_vel=10, tolerance=0.5,
                     stall_distance=0.5)
    assert s.gripper.max_width == pytest.approx(0.07)
    assert s.gripper.grip_vel == pytest.approx(0.01)
    assert s.unit is rh.LengthUnit.MILLIMETRE


@pytest.mark.parametrize("overrides, culprit", [
    ({"max_width": "0.08"}, "max_width"),          # beyond the stroke
    ({"tolerance": "0.04"}, "tolerance"),          # bands overlap
    ({"hold_vel": "0.02"}, "hold_vel"),            # squeeze faster than grip_vel
    ({"motion_timeout": "1"}, "motion_timeout"),   # shorter than a stroke
])
def test_conflicts_between_parameters_name_the_logics_field(overrides, culprit):
    with pytest.raises(params.SettingsError) as err:
        settings_for(**overrides)
    assert err.value.name == culprit


# ---- the component's configuration rules (no ORB needed) ------------------------------

@pytest.fixture
def component():
    comp = w.RH_HandCtrlWrapper(None)
    assert comp._take_configuration(activation=True)
    return comp


def set_conf(comp, **values):
    for name, value in values.items():
        comp._holders[params.PARAMETER_NAMES.index(name)][0] = str(value)


def test_a_bad_live_value_is_refused_once_and_the_previous_stays(component, caplog):
    set_conf(component, grip_vel="abc", max_width="0.05")
    with caplog.at_level(logging.INFO, "RH_HandCtrlWrapper"):
        component._update_live_configuration()
        component._update_live_configuration()
    assert component._logic.config.grip_vel == 0.01
    assert component._logic.config.max_width == 0.05
    refusals = [r for r in caplog.records if "refused" in r.getMessage()]
    assert len(refusals) == 1 and "grip_vel" in refusals[0].getMessage()
    set_conf(component, grip_vel="0.02")
    component._update_live_configuration()
    assert component._logic.config.grip_vel == 0.02


def test_a_conflict_refuses_the_change_the_logic_names(component):
    set_conf(component, grip_vel="0.005", motion_timeout="10")  # 14 s stroke > 10 s timeout
    component._update_live_configuration()
    cfg = component._logic.config
    assert (cfg.grip_vel, cfg.motion_timeout) == (0.005, 0.0)


def test_a_conflict_with_an_unchanged_value_refuses_every_change(component):
    set_conf(component, grip_vel="0.002")  # too slow for the default stall detection
    component._update_live_configuration()
    assert component._logic.config.grip_vel == 0.01


def test_layout_parameters_wait_for_the_next_activation(component, caplog):
    set_conf(component, jointnum="7", length_unit="mm", max_width="70", grip_vel="10",
             tolerance="0.5", stall_distance="0.5")
    with caplog.at_level(logging.INFO, "RH_HandCtrlWrapper"):
        component._update_live_configuration()
    assert component._settings.jointnum == 6
    assert "jointnum=7 will apply at the next activation" in caplog.text
    assert component._take_configuration(activation=True)
    assert component._settings.jointnum == 7
    assert component._settings.unit is rh.LengthUnit.MILLIMETRE
    assert component._logic.config.max_width == pytest.approx(0.07)


def test_first_activation_fails_without_a_valid_layout(caplog):
    comp = w.RH_HandCtrlWrapper(None)
    set_conf(comp, jointnum="zero")
    assert not comp._take_configuration(activation=True)
    assert "cannot activate" in caplog.text
    set_conf(comp, jointnum="3")
    assert comp._take_configuration(activation=True)
    set_conf(comp, jointnum="-2")
    assert comp._take_configuration(activation=True)   # a later one keeps the old layout
    assert comp._settings.jointnum == 3


def test_validator_hook_refuses_what_does_not_parse(component):
    assert component.onConfigurationValue("grip_vel", "0.02") is None
    assert "grip_vel" in component.onConfigurationValue("grip_vel", "fast")
    assert component.onConfigurationValue("jointnum", "0") is not None
    assert component.onConfigurationValue("not_ours", "whatever") is None


# ---- the data path ----------------------------------------------------------------------

def test_thpos_gives_th_and_the_width_in_metres():
    path = make_path(length_unit="mm", max_width=70, grip_vel=10, tolerance=0.5,
                     stall_distance=0.5)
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
    path = make_path(length_unit="mm", max_width=70, grip_vel=10, tolerance=0.5,
                     stall_distance=0.5)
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


@settings(max_examples=500, deadline=None)
@given(values7, st.sampled_from(["m", "mm"]))
def test_the_fast_bounds_check_accepts_exactly_what_the_detailed_checks_accept(values, unit):
    path = make_path(length_unit=unit, max_width=70 if unit == "mm" else 0.07,
                     grip_vel=10 if unit == "mm" else 0.01, tolerance=0.5 if unit == "mm" else 0.0005,
                     stall_distance=0.5 if unit == "mm" else 0.0005)
    for port, sample in (("ThPos", values), ("JointVel", values[:N])):
        assert path._within_bounds(port, sample) == _detailed_checks_pass(path, port, sample)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(samples, samples), max_size=40))
def test_no_input_crashes_the_path_or_reaches_the_output_unchecked(cycles):
    path = make_path()
    path.take_thpos([0.0] * N + [0.04], 0.0)
    path.logic.close()
    now = 0.0
    for thpos, jointvel in cycles:
        now += DT
        before = list(path.th)
        width = path.width if path.take_thpos(thpos, now) else None
        if width is None:
            assert path.th == before
        else:
            assert path.th == thpos[:N]
        path.take_jointvel(jointvel, now)
        path.step(now, DT, width)
        path.status_due(now)
        out = path.joint_grip_vel
        assert len(out) == N + 1 and all(math.isfinite(v) for v in out)
        assert all(math.isfinite(v) for v in path.status)


@pytest.mark.parametrize("leave", ["onDeactivated", "onAborting", "onError", "onFinalize"])
def test_leaving_active_stops_the_gripper_and_writes_zeros_once(component, leave):
    writes = []
    component._jgv_out.write = lambda *a: writes.append(list(component._d_jgv.data)) or True
    component._status_out.write = lambda *a: True
    assert component.onActivated(0) == w.RTC.RTC_OK
    path = component._path
    path.take_thpos([0.0] * N + [0.05], 0.0)
    path.step(0.0, DT, path.width)
    assert component._logic.close() == gl.Result.OK
    path.take_jointvel([0.3] * N, 0.0)
    path.step(0.0, DT, None)
    assert path.joint_grip_vel == [0.3] * N + [-0.01]
    callback = getattr(component, leave)
    assert (callback() if leave == "onFinalize" else callback(0)) == w.RTC.RTC_OK
    component.onError(0)                         # ERROR's per-tick callback: nothing more
    assert writes == [[0.0] * (N + 1)]
    assert component._logic.get_mode() == gl.ERROR
    assert component._logic.status().reason == gl.Reason.DEACTIVATED
