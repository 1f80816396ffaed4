"""Bad configuration, through rtshell's ``rtconf``, through the SDO Configuration interface
directly, and in the component configuration file at start: every refused value leaves
the value in force as it was, and the message names the parameter, the value and why."""
import re

import pytest
from rtctree.rtc import RTC, SDOPackage

import RH_HandCtrlWrapper as w
import rh_hardware as rh
import rh_parameters as params
import rh_unit
from corba_peer import WRAPPER, Component, Injector, Tap, service, thpos
from rtsupport import rtshell, wait_until

BAD = [  # (parameter, value, why: a regular expression of how the message says it)
    ("max_width", "-0.01", "must be > 0"),
    ("max_width", "0", "must be > 0"),
    ("grip_vel", "-0.01", "must be > 0"),
    ("grip_vel", "0", "must be > 0"),
    ("max_width", "nan", "must be finite"),
    ("grip_vel", "NaN", "must be finite"),
    ("grip_vel", "inf", "must be finite"),
    ("max_width", "wide", "could not convert string to float"),
    ("grip_vel", "", "empty value|could not convert string to float"),
    ("jointnum", "0", "must be >= 1"),
    ("jointnum", "-3", "must be >= 1"),
    ("jointnum", "1000000000", r"must be <= %d" % rh.MAX_JOINTNUM),
    ("jointnum", "six", "invalid literal for int"),
    ("jointnum", "6.5", "invalid literal for int"),
    ("length_unit", "inch", "unknown length unit"),
    ("motion_timeout", "-1", "must be >= 0"),
    ("width_timeout", "0", "must be > 0"),
    ("jointvel_timeout", "nan", "must be finite"),
    ("status_rate", "0", "must be > 0"),
    ("stall_time", "1e308", r"must be <= 3600 s \(an hour\)"),
    ("status_rate", "1e308", r"must be <= 1000 Hz"),
]
BOUNDS = [  # values that parse but are over a bound in every length unit (the component
    # under test is inactive: the same set could change length_unit; the bounds that hold in
    # one unit only are refused at once while active, tests/test_reliability_speed.py)
    ("grip_vel", "1e308", r"1e\+308 m/s is above the gripper speed limit of 0.05 m/s"),
    ("grip_vel", "1e3", r"1000 m/s is above the gripper speed limit of 0.05 m/s"),
    ("hold_vel", "1e3", r"1000 m/s is above the gripper speed limit of 0.05 m/s"),
    ("max_width", "1e308", r"exceeds the hardware's stroke"),
    ("tolerance", "1e308", r"beyond the stroke of 0.07 m"),
    ("stall_distance", "1e308", r"beyond the stroke of 0.07 m"),
    ("speed_limit", "1e308", r"above the ceiling of 1 m/s"),
]


# ---- without CORBA ------------------------------------------------------------------------

@pytest.mark.parametrize("name, value, why", BAD)
def test_each_bad_value_is_refused_naming_it_and_why(name, value, why):
    with pytest.raises(params.SettingsError) as err:
        params.parse_value(name, value)
    assert err.value.name == name
    assert str(err.value).startswith("%s: %r refused: " % (name, value))
    assert re.search(why, str(err.value))


def test_the_largest_arm_is_accepted_and_bounded_everywhere():
    assert params.parse_value("jointnum", str(rh.MAX_JOINTNUM)) == rh.MAX_JOINTNUM
    assert len(rh.joints_for(rh.MAX_JOINTNUM)) == rh.MAX_JOINTNUM
    with pytest.raises(ValueError, match="jointnum must be <= %d" % rh.MAX_JOINTNUM):
        rh.joints_for(rh.MAX_JOINTNUM + 1)
    with pytest.raises(ValueError, match="jointnum must be <= "):
        rh_unit.SimulatedUnit(jointnum=10 ** 9)    # would otherwise allocate gigabytes
    spec = dict(zip(w.rh_handctrlwrapper_spec[0::2], w.rh_handctrlwrapper_spec[1::2],
                    strict=False))
    assert spec["conf.__constraints__.jointnum"] == "1<=x<=%d" % rh.MAX_JOINTNUM


# ---- a component process --------------------------------------------------------------

@pytest.fixture(scope="module")
def wrapper(module_processes, naming, tmp_path_factory):
    comp = Component(module_processes, tmp_path_factory.mktemp("config"), naming, WRAPPER,
                     params={"width_timeout": "0.5", "jointvel_timeout": "0.5"})
    comp.defaults = comp.values()
    return comp


def _in_force_unchanged(comp):
    assert comp.values() == comp.defaults
    assert comp.state() in (RTC.INACTIVE_STATE, RTC.ACTIVE_STATE)


@pytest.mark.parametrize("name, value, why", [b for b in BAD + BOUNDS if b[1]],  # rtconf needs
                         ids=["%s=%s" % (b[0], b[1]) for b in BAD + BOUNDS if b[1]])  # a value
def test_rtconf_set_of_a_bad_value_is_refused_with_the_reason(wrapper, name, value, why):
    wrapper.mark()
    result = rtshell("rtconf", wrapper.path(), "set", name, "--", value, check=False)
    assert result.returncode == 1, (result.stdout, result.stderr)
    assert "%s=%r refused: " % (name, value) in result.stderr and re.search(why, result.stderr)
    assert "SDOPackage.InvalidParameter" in result.stderr
    assert rtshell("rtconf", wrapper.path(), "get", name).stdout.strip() == \
        wrapper.defaults[name]
    wrapper.wait_for(r"ERROR: rtmlite.config: configuration set 'default' not changed: "
                     r"%s=%s refused: .*(%s)" % (name, re.escape(repr(value)), why))
    _in_force_unchanged(wrapper)


@pytest.mark.parametrize("name, value, why", BAD + BOUNDS,
                         ids=["%s=%r" % (b[0], b[1]) for b in BAD + BOUNDS])
def test_configuration_interface_refuses_a_bad_value(wrapper, name, value, why):
    with pytest.raises(SDOPackage.InvalidParameter) as err:
        wrapper.set_values({name: value}, activate=False)
    assert "%s=%r refused" % (name, value) in err.value.description
    assert re.search(why, err.value.description)
    with pytest.raises(SDOPackage.InvalidParameter):   # nor as a new set
        wrapper.configuration().add_configuration_set(SDOPackage.ConfigurationSet(
            "bad", "", [SDOPackage.NameValue(name, _any(value))]))
    assert [s.id for s in wrapper.configuration().get_configuration_sets()
            if s.id == "bad"] == []
    _in_force_unchanged(wrapper)


def _any(text):
    from omniORB import CORBA
    return CORBA.Any(CORBA.TC_string, text)


def test_one_bad_value_refuses_the_whole_change(wrapper):
    with pytest.raises(SDOPackage.InvalidParameter, match="grip_vel='-1' refused"):
        wrapper.set_values({"max_width": "0.05", "grip_vel": "-1"}, activate=False)
    _in_force_unchanged(wrapper)


def test_refused_values_leave_the_motion_as_it_was(wrapper):
    """What the gripper does proves the value in force: it opens at grip_vel."""
    comp = wrapper
    out = Tap(comp.port("JointGripVel"))
    feed = Injector(comp.port("ThPos"))
    conn, svc = None, None
    assert comp.activate() == RTC.RTC_OK
    try:
        conn, svc = service(comp.port("ComRHHandWrap"))
        widths = iter(0.01 + 0.00002 * i for i in range(10 ** 6))   # a gripper that moves

        def fed(then):
            feed.put(thpos(next(widths)))
            return then()
        wait_until(lambda: fed(lambda: svc.get_cond() == 3), 5.0, interval=0.002,
                   what="a first width")
        for name, value, _ in BAD:
            if name in ("grip_vel", "max_width"):
                with pytest.raises(SDOPackage.InvalidParameter):
                    comp.set_values({name: value})
        assert svc.gripper_open() == 0

        def gripper_velocity():
            last = out.samples.last()
            return last[6] if last else 0.0
        velocity = wait_until(lambda: fed(gripper_velocity), 5.0, interval=0.002,
                              what="the opening velocity")
        assert velocity == pytest.approx(0.01)   # grip_vel in force: the default
        comp.set_values({"grip_vel": "0.02"})   # a good change is taken while moving
        wait_until(lambda: fed(gripper_velocity) == pytest.approx(0.02), 5.0, interval=0.002,
                   what="the new grip_vel on JointGripVel")
        assert svc.gripper_stop() == 0
    finally:
        comp.set_values({"grip_vel": comp.defaults["grip_vel"]})
        assert comp.deactivate() == RTC.RTC_OK
        out.close()
        feed.close()
        if conn is not None:
            conn.close()
    assert comp.values() == comp.defaults


def test_a_conflict_naming_another_parameter_is_refused_where_it_is_applied(wrapper):
    """grip_vel 0.002 parses and is within every bound of its own, but with the stall
    distance in force a free motion would look like a stall: the set takes the string
    (the conflict names stall_distance, which may change in the same set), the component
    keeps its value and says why."""
    comp = wrapper
    comp.mark()
    comp.set_values({"grip_vel": "0.002"})
    assert comp.activate() == RTC.RTC_OK
    try:
        # the grip_vel in force is 0.01, or 0.02 when the previous test's reset to the default
        # was still pending as it deactivated (it is taken at this activation, too)
        comp.wait_for(r"ERROR: RH_HandCtrlWrapper: configuration refused, grip_vel=0.0[12] "
                      r"stays in force: stall_distance: .*a free motion would look like a stall")
    finally:
        comp.set_values({"grip_vel": comp.defaults["grip_vel"]})
        assert comp.deactivate() == RTC.RTC_OK


def test_bad_values_in_the_configuration_file_leave_the_defaults(module_processes, naming,
                                                                  tmp_path):
    """A component started with bad values in rtc.conf names each one, and runs on the
    defaults (what OpenRTM also does, silently)."""
    comp = Component(module_processes, tmp_path, naming, WRAPPER, conf_name="bad.conf",
                     params={"grip_vel": "-1", "max_width": "nan", "jointnum": "0"},
                     extra=["naming.formats: bad_%n.rtc"], wait=False)
    comp.instance = "bad_" + comp.instance
    comp.wait_for(r"registered as bad_RH_HandCtrlWrapper0.rtc")
    out = comp.output()
    for name, value in (("grip_vel", "-1"), ("max_width", "nan"), ("jointnum", "0")):
        assert re.search(r"ERROR: rtmlite.config: configuration parameter %r: value %r refused "
                         r"\(.*\); keeping" % (name, value), out), out
    comp.lookup()
    assert comp.activate() == RTC.RTC_OK
    comp.wait_for(r"activated: jointnum 6, lengths in m")
    assert comp.deactivate() == RTC.RTC_OK
