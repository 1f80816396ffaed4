"""Checks with the JARA MCI client components (tests/components/MciClient.py) on a running
system: rtcon's direction, and both clients moving, closing and opening the gripper through
MCI Middle and reading MCI Common. Shared by the rtmlite and the OpenRTM-aist-Python tests
(any system with ``naming``, ``path_of``, ``rtshell`` and ``children``)."""
import json
import os
import signal
import time

import pytest

import rh_hardware as rh
import rtsupport
from rh_client import codes
from rh_lab import system as rhsystem
from system_probes import MAX_WIDTH, OBJECT, WRAPPER, tap

BUILDER, PLAIN = "MciBuilderClient0", "MciPlainClient0"
GRIP_VEL = 0.03              # 3 x the default: the motions take a third of the time
ANGLES = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
TOLERANCE = 0.0005
HOLD = 2.5                   # s the unit is held: beyond the client's pause (1.5 s), then
                             # the close comes while no width has come for > width_timeout
MOTION_STEPS = ["move50", "close", "open"]
ALARM_STEPS = ["state", "move50", "pause", "open", "alarms", "clear", "alarms",  # obstruction
               "pause", "close", "alarms", "clear"]                            # watchdog
MOVING, ALARMED = 0x02, 0x04


def client(type_name, steps):
    return rhsystem.Member("components.MciClient", type_name, "Test", type_name + "0", [], [],
                           ["manipMiddle", "manipCommon"], config={"steps": ",".join(steps)},
                           rate=200.0)


OVERRIDES = {rhsystem.WRAPPER: {"grip_vel": str(GRIP_VEL)},
             rhsystem.UNIT: {"joint_angles": ",".join(map(str, ANGLES))}}
"""The demo system's changes: grip_vel 30 mm/s, the unit's joints at ANGLES."""


def clients():
    """Both clients: the builder-named one only moves, the plain one also sees an alarm."""
    return [client("MciBuilderClient", ["info", "feedback"] + MOTION_STEPS),
            client("MciPlainClient", ["info"] + MOTION_STEPS + ALARM_STEPS)]


def group():
    """The demo system with OVERRIDES, and both clients."""
    return rhsystem.members(object_width=OBJECT, pattern="zero", overrides=OVERRIDES) + clients()


def rtcon(system, first, first_port, second, second_port, check=True):
    return rtsupport.rtshell("rtcon", "%s:%s" % (system.path_of(first), first_port),
                             "%s:%s" % (system.path_of(second), second_port), check=check)


def connect(system, instance):
    """rtcon CLIENT:manipMiddle W:ManipulatorCommonInterface_Middle, and Common: client first."""
    rtcon(system, instance, "manipMiddle", WRAPPER, rh.MCI_PORT)
    rtcon(system, instance, "manipCommon", WRAPPER, rh.MCI_COMMON_PORT)


def check_rtcon_direction(system):
    """The wrapper first is refused for a builder-named client: rtctree wants every
    interface of the first port (the wrapper's two instance names) on the second."""
    result = rtcon(system, WRAPPER, rh.MCI_PORT, BUILDER, "manipMiddle", check=False)
    assert result.returncode != 0, result
    assert "Interfaces do not match" in result.stdout + result.stderr, result


def lines(system, instance):
    """The client's ``MCI`` lines, parsed."""
    prefix = "MCI %s " % instance
    return [json.loads(line[len(prefix):]) for line in system.children[instance].output()
            .splitlines() if line.startswith(prefix)]


def wait_step(system, instance, step, timeout=60.0, n=None):
    """The client's (first) line for ``step``, of step number ``n`` if given (waits for
    it); fails at a ``failed`` line."""
    def found():
        for line in lines(system, instance):
            assert "failed" not in line, line
            if line["step"] == step and n in (None, line["n"]):
                return line
        return None
    return rtsupport.wait_until(found, timeout, interval=0.02, what="%s: %s" % (instance, step))


def hold(pid, seconds=HOLD, meanwhile=None):
    """SIGSTOP one of our child processes, wait ``seconds`` or run ``meanwhile``, SIGCONT."""
    os.kill(pid, signal.SIGSTOP)
    try:
        if meanwhile is None:
            time.sleep(seconds)
        else:
            meanwhile()
    finally:
        os.kill(pid, signal.SIGCONT)


def check_motions(found, status):
    """moveGripper(50), closeGripper, openGripper: each accepted, moving right after, at rest
    after; GripperStatus: 35 mm reached, the object grasped, open."""
    for step in MOTION_STEPS:
        line = found(step)
        assert line["answer"]["id"] == 0, line
        assert line["moving_state"] & MOVING, line
        assert found(step + " settled")["state"] == 0
    ends = [lambda r: (r[4] == codes.Reason.COMPLETED and r[1] == codes.Condition.INTERRUPTED
                       and r[2] == pytest.approx(0.035, abs=TOLERANCE)),
            lambda r: (r[4] == codes.Reason.OBJECT_GRASPED
                       and r[3] == pytest.approx(OBJECT, abs=2e-4)),
            lambda r: (r[4] == codes.Reason.COMPLETED and r[1] == codes.Condition.OPEN
                       and r[2] >= MAX_WIDTH - TOLERANCE)]

    def missing():
        """The first motion whose end is not (yet) among the STANDBY samples, in order."""
        rows = [s[2] for s in status.values() if s[2][0] == codes.Mode.STANDBY]
        at = 0
        for number, end in enumerate(ends):      # the three ends, in this order
            at = next((i for i in range(at, len(rows)) if end(rows[i])), None)
            if at is None:
                return MOTION_STEPS[number], rows
        return None

    # The client sees the end through MCI Common's getState; the GripperStatus sample that
    # says so reaches the tap on its own connector, which may come later under load.
    try:
        rtsupport.wait_until(lambda: missing() is None, 5.0, what="the three motions' ends")
    except TimeoutError:
        raise AssertionError(missing()) from None


def check_info(line):
    assert line["answer"]["id"] == 0, line
    assert (line["manufactur"], line["type"]) == (rh.MANIPULATOR_MANUFACTURER,
                                                  rh.MANIPULATOR_TYPE)
    assert (line["axisNum"], line["cmdCycle"], line["isGripper"]) == (6, 1, True)


def check_both_clients(orb, system, unit_pid):
    """The builder-named client, then the plain one (connected while the first stays
    connected: one provider serves both). In the plain one's first pause the unit's
    JointGripVel connector is removed (rtdis), so its opening from 35 mm stalls: the
    obstruction's alarm, until clearAlarms. The unit is held (SIGSTOP) from its second
    pause on, so its close ends at once in the watchdog (no valid width for
    width_timeout): the watchdog's alarm. Returns the seconds taken."""
    status_tap, status = tap(orb, system, WRAPPER, "GripperStatus")
    started = time.monotonic()
    try:
        connect(system, BUILDER)
        wait_step(system, BUILDER, "done")
        found = lambda step: wait_step(system, BUILDER, step, timeout=1.0)  # noqa: E731
        check_info(found("info"))
        assert found("feedback")["angles"] == pytest.approx(ANGLES)
        check_motions(found, status)

        status.clear()
        connect(system, PLAIN)
        first = 1 + len(MOTION_STEPS)                    # the index of ALARM_STEPS[0]
        wait_step(system, PLAIN, "pause", n=first + 2)
        # the unit loses its commands (the client held meanwhile, so that its next step,
        # the opening, comes after): its fingers stay at 35 mm, an obstruction
        hold(system.children[PLAIN].pid, meanwhile=lambda: rtsupport.rtshell(
            "rtdis", "%s:JointGripVel" % system.path_of(WRAPPER),
            "%s:JointGripVel" % system.path_of(rhsystem.UNIT)))
        wait_step(system, PLAIN, "pause", n=first + 7)
        hold(unit_pid)                                   # no widths: the watchdog
        wait_step(system, PLAIN, "done")
        plain = lines(system, PLAIN)
        check_info(plain[0])
        check_motions(lambda step: next(line for line in plain if line["step"] == step),
                      status)
        step = {}          # the lines of each step, by its index in ``steps``
        for line in plain:
            step.setdefault(line["n"], []).append(line)
        ((state,), _, _, (blocked, blocked_end), (alarms2,), (clear2,), (after,), _,
         (held, held_end), (alarms,), (clear,)) = (step[first + i]
                                                   for i in range(len(ALARM_STEPS)))
        assert state["state"] == 0, state          # at rest, no alarm
        # the obstruction
        assert blocked["answer"]["id"] == 0 and blocked["moving_state"] == MOVING, blocked
        assert blocked_end["state"] == ALARMED, blocked_end
        (alarm,) = alarms2["alarms"]
        assert (alarm["code"], alarm["type"]) == (codes.Reason.OBSTRUCTION, "WARNING"), alarm
        assert "obstruction" in alarm["description"]
        assert clear2["answer"]["id"] == 0, clear2
        assert "alarm %d cleared" % codes.Reason.OBSTRUCTION in clear2["answer"]["comment"]
        assert after["alarms"] == [], after
        # the watchdog: the close is accepted (the width is known) and ended at the
        # wrapper's next cycle, so getState right after the call finds it moving or alarmed
        assert held["answer"]["id"] == 0 and held["moving_state"] in (MOVING, ALARMED), held
        assert held_end["state"] == ALARMED, held_end
        (alarm,) = alarms["alarms"]
        assert (alarm["code"], alarm["type"]) == (codes.Reason.WATCHDOG, "FAULT"), alarm
        assert "watchdog" in alarm["description"]
        assert "alarm %d cleared" % codes.Reason.WATCHDOG in clear["answer"]["comment"]
    finally:
        status_tap.close()
    return time.monotonic() - started
