"""RH_HandCtrlWrapper, the component class, without CORBA: its spec, the configuration
rules (a bad or conflicting value refused, the layout waiting for the next activation),
rtmlite's validator hook refusing a value over a bound at once and the apply point where
OpenRTM sets it, and what leaving the active state writes.

The parameters and the data path on their own: tests/pure/test_parameters.py and
tests/pure/test_data_path.py."""
import logging

import pytest

import gripper_logic as gl
import RH_HandCtrlWrapper as w
import rh_hardware as rh
import rh_parameters as params

N = 6
DT = 0.001
LIMIT = rh.GRIPPER_SPEED_LIMIT_M_S


# ---- the table and its derivations ------------------------------------------------------

def test_spec_defaults_are_the_tables_and_the_logics():
    spec = w.rh_handctrlwrapper_spec
    pairs = dict(zip(spec[0::2], spec[1::2], strict=False))   # the last "" unpaired
    for p in params.PARAMETERS:
        assert pairs["conf.default." + p.name] == p.default
        assert pairs["conf.__type__." + p.name] == p.type
    assert (pairs["conf.default.max_width"], pairs["conf.default.grip_vel"],
            pairs["conf.default.jointnum"]) == ("0.07", "0.01", "6")   # the spec's defaults
    assert spec[-1] == "" and len(spec) % 2 == 1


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


# ---- refused at once (rtmlite's hook) and where it applies (OpenRTM) -------------------------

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


# ---- leaving the active state ----------------------------------------------------------------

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


# ---- a port write that raises ----------------------------------------------------------------

def raising_writes(component, failures):
    """JointGripVel's write raises for the first ``failures`` calls (as OpenRTM's does when a
    connector is released during it), then records what it sends."""
    sent, calls = [], [0]

    def write(*_):
        calls[0] += 1
        if calls[0] <= failures:
            raise AttributeError("'NoneType' object has no attribute 'ports'")
        sent.append(list(component._d_jgv.data))
        return True
    component._jgv_out.write = write
    component._status_out.write = component._state_out.write = lambda *a: True
    return sent


def test_a_write_that_raises_once_is_counted_and_the_cycle_goes_on(component, caplog):
    sent = raising_writes(component, failures=1)
    assert component.onActivated(0) == w.RTC.RTC_OK
    with caplog.at_level(logging.WARNING, "RH_HandCtrlWrapper"):
        assert component.onExecute(0) == w.RTC.RTC_OK
        assert component.onExecute(0) == w.RTC.RTC_OK
    assert component.write_faults == 1 and len(sent) == 1
    warnings = [r.getMessage() for r in caplog.records if "write raised" in r.getMessage()]
    assert len(warnings) == 1 and warnings[0].startswith("JointGripVel: write raised "
                                                         "AttributeError"), warnings
    assert component._outputs_live


def test_writes_that_keep_raising_end_in_the_error_path(component):
    sent = raising_writes(component, failures=10 ** 9)
    assert component.onActivated(0) == w.RTC.RTC_OK
    results = [component.onExecute(0) for _ in range(w.MAX_FAILING_WRITE_CYCLES)]
    assert results[:-1] == [w.RTC.RTC_OK] * (w.MAX_FAILING_WRITE_CYCLES - 1)
    assert results[-1] == w.RTC.RTC_ERROR
    assert not component._outputs_live and component._logic.get_mode() == gl.ERROR
    assert sent == []          # nothing went out, and the stop's own zero write was tried
    assert component.write_faults == w.MAX_FAILING_WRITE_CYCLES + 1
