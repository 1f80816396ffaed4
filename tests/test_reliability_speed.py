"""Absurd speeds on the running system: RH_HandCtrlWrapper and the simulated
unit in rtcd processes of their own, wired to each other; ``rtconf set`` of grip_vel and
hold_vel values over the speed limit or over grip_vel is refused, and a close afterwards
never puts more than the grip_vel in force on the wire. JointGripVel is recorded by a tap
in the test's own omniORBpy process (every sample: subscription flush)."""
import re

import pytest
from rtctree.rtc import RTC

from corba_peer import UNIT, WRAPPER, Component, N, Tap, link, service
from rtsupport import rtshell, wait_until

GRIP_VEL, HOLD_VEL, OBJECT = 0.01, 0.005, 0.03
PATIENT = {"dataport.corba_cdr.call_timeout": "5"}   # s, for every connector of the test
REFUSED = [  # (parameter, value, how the refusal says why)
    ("grip_vel", "1e308", r"1e\+308 m/s is above the gripper speed limit of 0.05 m/s"),
    ("grip_vel", "1e3", r"1000 m/s is above the gripper speed limit of 0.05 m/s"),
    ("grip_vel", "0.06", r"0.06 m/s is above the gripper speed limit of 0.05 m/s"),
    ("hold_vel", "0.02", r"hold_vel: 0.02 exceeds grip_vel=0.01"),
    ("hold_vel", "0.06", r"0.06 m/s is above the gripper speed limit of 0.05 m/s"),
]


@pytest.fixture(scope="module")
def system(module_processes, naming, tmp_path_factory):
    directory = tmp_path_factory.mktemp("speed")
    # timeouts wide enough for a loaded machine, where a process may get no CPU for
    # seconds: the close is to end in the grasp, not in a watchdog or a motion timeout
    wrapper = Component(module_processes, directory, naming, WRAPPER,
                        params={"width_timeout": "10", "jointvel_timeout": "10",
                                "motion_timeout": "120"})
    unit = Component(module_processes, directory, naming, UNIT,
                     params={"object_width": repr(OBJECT), "width": "0.07",
                             "command_timeout": "10"})
    # and pushes that may wait that long: a flush connector whose call times out is
    # dropped (OpenRTM's rule), which would end the close in the watchdog
    link(unit.port("ThPos"), wrapper.port("ThPos"), **PATIENT)
    link(wrapper.port("JointGripVel"), unit.port("JointGripVel"), **PATIENT)
    assert unit.activate() == RTC.RTC_OK
    assert wrapper.activate() == RTC.RTC_OK
    yield wrapper, unit
    wrapper.deactivate()
    unit.deactivate()


def rtconf_get(comp, name):
    return rtshell("rtconf", comp.path(), "get", name).stdout.strip()


def test_absurd_speeds_are_refused_and_a_close_never_exceeds_grip_vel(system):
    wrapper, _ = system
    tap = Tap(wrapper.port("JointGripVel"), **PATIENT)
    conn, svc = service(wrapper.port("ComRHHandWrap"))
    try:
        wait_until(lambda: svc.get_cond() == 1, 10.0, what="the gripper open (width known)")
        wrapper.mark()
        for name, value, why in REFUSED[:3]:
            result = rtshell("rtconf", wrapper.path(), "set", name, value, check=False)
            assert result.returncode == 1, (result.stdout, result.stderr)
            assert "%s=%r refused" % (name, value) in result.stderr
            assert re.search(why, result.stderr), result.stderr
            assert rtconf_get(wrapper, name) == repr(GRIP_VEL)
        rtshell("rtconf", wrapper.path(), "set", "hold_vel", repr(HOLD_VEL))   # accepted
        wrapper.wait_for(r"configuration applied: hold_vel=%r" % HOLD_VEL)
        for name, value, why in REFUSED[3:]:
            result = rtshell("rtconf", wrapper.path(), "set", name, value, check=False)
            assert result.returncode == 1, (result.stdout, result.stderr)
            assert re.search(why, result.stderr), result.stderr
            assert rtconf_get(wrapper, name) == repr(HOLD_VEL)
        assert not re.search(r"configuration applied: grip_vel", wrapper.since_mark())

        tap.samples.clear()
        assert svc.gripper_close() == 0
        wait_until(lambda: svc.get_mode() == 0, 150.0, interval=0.01, what="the close ending")
        assert svc.get_cond() == 0, wrapper.since_mark()[-2000:]   # CLOSED: the object grasped
        tap.samples.wait_rows(lambda rows: sum(1 for _, v in rows if v[N] == -HOLD_VEL) >= 100,
                         30.0, what="the hold squeeze on the wire")
        assert svc.gripper_stop() == 0
    finally:
        tap.close()
        conn.close()
    sent = [values[N] for values in tap.samples.values()]
    assert all(abs(v) <= GRIP_VEL for v in sent), max(sent, key=abs)
    assert sent.count(-GRIP_VEL) >= 100        # closing at the grip_vel in force
    assert min(sent) == -GRIP_VEL
    assert rtconf_get(wrapper, "grip_vel") == repr(GRIP_VEL)
    assert wrapper.count(r"clamped since start") == 0
