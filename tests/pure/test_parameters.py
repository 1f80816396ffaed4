"""rh_parameters: the parameter table and what is derived from it (the .conf file, the
README table), parsing and the configuration rules, and the bounds of every parameter
(grip_vel and hold_vel at most the unit's gripper speed limit)."""
import os
import re

import pytest

import gripper_logic as gl
import rh_hardware as rh
import rh_parameters as params
from configurations import settings_for

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LIMIT = rh.GRIPPER_SPEED_LIMIT_M_S


def refused(name, overrides):
    with pytest.raises(params.SettingsError) as err:
        settings_for(**overrides)
    assert err.value.name == name, str(err.value)
    return str(err.value)


# ---- the table and its derivations ------------------------------------------------------

def test_the_default_settings_are_the_logics_defaults():
    assert params.parse_settings(params.DEFAULT_RAW).gripper == gl.GripperConfig().validated()


def test_committed_conf_file_is_the_generated_one():
    with open(os.path.join(REPO, "RH_HandCtrlWrapper.conf"), encoding="utf-8") as f:
        assert f.read() == params.conf_text(), "run: python docs/gen_params.py"


def test_reference_table_is_the_generated_one():
    with open(os.path.join(REPO, "docs", "reference.md"), encoding="utf-8") as f:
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
    assert message.startswith(name + ": ") and message.count(name + ":") == 1, message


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
