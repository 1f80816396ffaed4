"""rh_config_policy: which bound values become the configuration in force, and when,
without the component (and so without omniORB): a refused value keeps the one in force,
the activation parameters wait for an activation, the init ones for a creation, the
culprit of a conflict, and the judgement of rtmlite's validator hook."""
import logging

import pytest

import rh_hardware as rh
import rh_parameters as params
from configurations import MM_LENGTHS
from rh_config_policy import ConfigPolicy

LOGGER = "RH_HandCtrlWrapper"


def bound(**values):
    """What the bound variables hold: the defaults and ``values`` (as their str)."""
    return dict(params.DEFAULT_RAW, **{k: str(v) for k, v in values.items()})


@pytest.fixture
def policy():
    """A policy past its first activation, on the defaults."""
    p = ConfigPolicy()
    p.take_init(bound())
    assert p.take(bound(), activation=True) is None
    return p


def messages(caplog, word):
    return [r.getMessage() for r in caplog.records if word in r.getMessage()]


def stored(**values):
    """The active configuration set as stored: ``values``, else what the policy passes."""
    return lambda name, default: values.get(name, default)


# ---- a refused value ----------------------------------------------------------------------

def test_a_refused_value_keeps_the_one_in_force_and_is_logged_once(policy, caplog):
    with caplog.at_level(logging.INFO, LOGGER):
        settings = policy.take(bound(grip_vel="abc", max_width="0.05"), activation=False)
        assert policy.take(bound(grip_vel="abc", max_width="0.05"), activation=False) is None
    assert settings is policy.settings
    assert (settings.gripper.grip_vel, settings.gripper.max_width) == (0.01, 0.05)
    assert policy.in_force["grip_vel"] == "0.01"
    assert messages(caplog, "refused") == [
        "configuration refused, grip_vel=0.01 stays in force: grip_vel: 'abc' refused: "
        "could not convert string to float: 'abc'"]
    assert messages(caplog, "applied") == ["configuration applied: max_width=0.05"]
    assert policy.take(bound(grip_vel="0.02", max_width="0.05"), activation=False) \
        .gripper.grip_vel == 0.02


def test_another_refused_value_is_logged_again_and_a_taken_one_forgets_the_refusal(policy,
                                                                                  caplog):
    with caplog.at_level(logging.ERROR, LOGGER):
        for text in ("abc", "abc", "-1", "0.01", "-1"):
            policy.take(bound(grip_vel=text), activation=False)
    assert [m.split(": ")[2] for m in messages(caplog, "refused")] == ["'abc' refused",
                                                                        "'-1' refused",
                                                                        "'-1' refused"]


# ---- parameters that wait -----------------------------------------------------------------

def test_activation_parameters_wait_for_the_activation_and_are_logged_once(policy, caplog):
    raw = bound(jointnum=7, length_unit="mm", **MM_LENGTHS)
    with caplog.at_level(logging.INFO, LOGGER):
        policy.take(raw, activation=False)
        policy.take(raw, activation=False)
    assert policy.settings.jointnum == 6 and policy.settings.unit is rh.LengthUnit.METRE
    assert messages(caplog, "will apply") == [
        "jointnum=7 will apply at the next activation",
        "length_unit=mm will apply at the next activation"]
    # the lengths in mm are refused meanwhile: in m they are over their bounds
    assert policy.settings.gripper.max_width == 0.07
    settings = policy.take(raw, activation=True)
    assert (settings.jointnum, settings.unit) == (7, rh.LengthUnit.MILLIMETRE)
    assert settings.gripper.max_width == pytest.approx(0.07)
    assert "configuration applied" not in caplog.text.split("will apply")[-1]


def test_a_pending_value_is_logged_again_after_the_activation_took_another(policy, caplog):
    with caplog.at_level(logging.INFO, LOGGER):
        policy.take(bound(speed_limit="0.1"), activation=False)
        policy.take(bound(), activation=True)                 # back to the default
        policy.take(bound(speed_limit="0.1"), activation=False)
    assert len(messages(caplog, "speed_limit=0.1 will apply")) == 2
    assert policy.settings.speed_limit == rh.GRIPPER_SPEED_LIMIT_M_S


def test_init_parameters_apply_only_at_creation(caplog):
    assert ConfigPolicy().take_init(bound(interfaces="mci")).interfaces == {"mci"}
    p = ConfigPolicy()
    with caplog.at_level(logging.INFO, LOGGER):
        assert p.take_init(bound(interfaces="ros")).interfaces == {"gripper", "mci"}
        assert p.take(bound(interfaces="none"), activation=True) is None
        assert p.take(bound(interfaces="none"), activation=True) is None
    assert messages(caplog, "refused") == [
        "configuration refused, interfaces=gripper,mci stays in force: interfaces: "
        "'ros' refused: unknown interface ros; expected a comma list of gripper, mci, or none"]
    assert messages(caplog, "created") == [    # once per activation, as long as it waits
        "interfaces=none applies only when the component is created"] * 2
    with caplog.at_level(logging.INFO, LOGGER):
        assert p.take(bound(interfaces="none"), activation=False) is None
        assert p.take(bound(interfaces="none"), activation=False) is None
    assert len(messages(caplog, "created")) == 3
    assert p.in_force["interfaces"] == "gripper,mci"
    assert p.settings.interfaces == {"gripper", "mci"}


def test_the_first_activation_fails_without_a_valid_layout():
    p = ConfigPolicy()
    with pytest.raises(params.SettingsError) as err:
        p.take(bound(jointnum="zero"), activation=True)
    assert err.value.name == "jointnum" and p.in_force == params.DEFAULT_RAW
    assert p.take(bound(jointnum=3), activation=True).jointnum == 3
    assert p.take(bound(jointnum=-2), activation=True) is None   # a later one keeps it
    assert p.settings.jointnum == 3


def test_a_bad_layout_while_active_waits_and_is_then_refused(policy, caplog):
    with caplog.at_level(logging.INFO, LOGGER):
        policy.take(bound(jointnum="zero"), activation=False)
        assert policy.take(bound(jointnum="zero"), activation=True) is None
    assert messages(caplog, "will apply") == ["jointnum=zero will apply at the next activation"]
    assert messages(caplog, "refused")[0].startswith(
        "configuration refused, jointnum=6 stays in force: jointnum: 'zero' refused")


# ---- the culprit of a conflict --------------------------------------------------------------

def test_a_conflict_naming_a_changed_parameter_refuses_only_that_one(policy, caplog):
    """A 14 s stroke at grip_vel 0.005 against a 10 s timeout: the logic names
    motion_timeout, which changed; grip_vel is taken."""
    with caplog.at_level(logging.ERROR, LOGGER):
        settings = policy.take(bound(grip_vel="0.005", motion_timeout="10"), activation=False)
    assert (settings.gripper.grip_vel, settings.gripper.motion_timeout) == (0.005, 0.0)
    assert [m.split(",")[1].split(" stays")[0] for m in messages(caplog, "refused")] == \
        [" motion_timeout=0.0"]


def test_a_conflict_naming_an_unchanged_parameter_refuses_every_change(policy, caplog):
    """grip_vel 0.002 is too slow for the stall distance in force: the logic names
    stall_distance, which did not change, so neither change is taken."""
    with caplog.at_level(logging.ERROR, LOGGER):
        assert policy.take(bound(grip_vel="0.002", max_width="0.05"), activation=False) is None
    assert (policy.settings.gripper.grip_vel, policy.settings.gripper.max_width) == (0.01, 0.07)
    refusals = messages(caplog, "refused")
    assert [m.split(",")[1].split(" stays")[0] for m in refusals] == \
        [" max_width=0.07", " grip_vel=0.01"]
    assert all(m.endswith("a free motion would look like a stall") for m in refusals)
    assert "stall_distance: " in refusals[0]


def test_a_conflict_naming_an_unchanged_parameter_is_taken_when_it_changes_too(policy):
    settings = policy.take(bound(grip_vel="0.002", stall_distance="0.0002"), activation=False)
    assert (settings.gripper.grip_vel, settings.gripper.stall_distance) == (0.002, 0.0002)


# ---- rtmlite's validator hook -----------------------------------------------------------------

@pytest.mark.parametrize("name, value, why", [
    ("grip_vel", "0.06", "above the gripper speed limit of 0.05 m/s"),
    ("hold_vel", "0.02", "exceeds grip_vel=0.01"),
    ("max_width", "70", "exceeds the hardware's stroke"),
    ("speed_limit", "2e3", "above the ceiling of 1 m/s"),
])
def test_while_active_a_value_over_a_bound_in_the_unit_in_force_is_refused(policy, name,
                                                                          value, why):
    message = policy.judge(name, value, stored(), active=True)
    assert message.startswith(name + ": ") and why in message
    assert policy.judge(name, params.DEFAULT_RAW[name], stored(), active=True) is None


@pytest.mark.parametrize("name, value", [("grip_vel", "0.06"), ("max_width", "70"),
                                         ("tolerance", "0.5"), ("stall_distance", "0.5")])
def test_while_inactive_a_length_right_in_another_unit_is_left_to_the_activation(policy,
                                                                               name, value):
    assert policy.judge(name, value, stored(), active=False) is None


@pytest.mark.parametrize("name, value", [("grip_vel", "60"), ("grip_vel", "1e308"),
                                         ("max_width", "1e308"), ("speed_limit", "2e3")])
def test_while_inactive_a_value_wrong_in_every_unit_is_refused(policy, name, value):
    assert policy.judge(name, value, stored(), active=False).startswith(name + ": ")


def test_a_value_is_judged_among_the_stored_set_it_joins(policy):
    assert policy.judge("hold_vel", "0.02", stored(grip_vel="0.03"), active=True) is None
    assert "exceeds grip_vel=0.01" in policy.judge(       # a stored value that does not
        "hold_vel", "0.02", stored(grip_vel="fast"), active=True)   # parse: the one in force


def test_while_active_the_stored_unit_waits_and_inactive_it_counts(policy):
    mm = stored(length_unit="mm")
    assert "10 m/s is above" in policy.judge("grip_vel", "10", mm, active=True)
    assert policy.judge("grip_vel", "10", mm, active=False) is None
    assert policy.judge("length_unit", "mm", stored(), active=True) is None
    # an activation parameter joins the stored set: judged in every unit while active too
    assert policy.judge("speed_limit", "1.5", stored(), active=True) is None  # 1.5 mm/s


def test_what_the_hook_leaves_alone(policy):
    assert policy.judge("not_ours", "whatever", stored(), active=True) is None
    assert policy.judge("grip_vel", "0.002", stored(), active=True) is None  # names another
    assert "grip_vel: 'fast' refused" in policy.judge("grip_vel", "fast", stored(), active=False)
    assert policy.judge("jointnum", "0", stored(), active=True).startswith("jointnum: ")
