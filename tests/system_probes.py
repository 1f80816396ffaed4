"""Watching and driving a running system (wrapper, simulated unit, RMRC stand-in) the way a
user's tools do: taps on its ports, com_tool_ctrl through rh-gripper's Gripper, the
connectors of a port. The same on every runtime the wrapper runs on (the system is an
rh_client System, or anything with its ``naming`` and ``path_of``)."""
import itertools
import statistics
import time

import rtsupport
from rh_client import codes
from rh_client.gripper import Gripper
from rh_client.naming import Naming
from rh_client.ports import Samples, Tap, find_port
from rh_lab import system as rhsystem

N = 6
WRAPPER, UNIT, RMRC = rhsystem.WRAPPER, rhsystem.UNIT, rhsystem.RMRC
GRIP_VEL, MAX_WIDTH, OBJECT = 0.01, 0.07, 0.03
STALL_TIME = 0.2
SLACK = 0.35   # s: polling and scheduling on a busy machine


def component(orb, system, instance):
    return Naming(orb, system.naming).find_component(instance)[1]


def tap(orb, system, instance, port, samples=None, subscription="new"):
    samples = samples or Samples()
    return Tap(orb, find_port(component(orb, system, instance), port), samples,
               subscription=subscription), samples


def service(orb, system):
    return Gripper(orb, system.naming, WRAPPER)


def connectors(orb, naming, port_name):
    """The connector profiles of one of the wrapper's ports."""
    rtc = Naming(orb, naming).find_component(WRAPPER)[1]
    return find_port(rtc, port_name).get_connector_profiles()


def wait_standby(gripper, timeout=15.0):
    """Seconds until get_mode answers STANDBY."""
    start_time = time.monotonic()
    rtsupport.wait_until(lambda: gripper.call("get_mode") == codes.Mode.STANDBY, timeout,
                         interval=0.005, what="STANDBY")
    return time.monotonic() - start_time


def closing_speed(orb, system, gripper, seconds=0.6):
    """The unit's closing speed [m/s] over ``seconds`` of free motion, from ThPos: the median
    of the speeds between successive samples.

    The median, not the mean over the window: under load the wrapper's cycles can be late
    enough for the unit to stop for its command_timeout (correctly), which took a mean
    5 % low with the wrapper on OpenRTM.
    """
    width_tap, width = tap(orb, system, UNIT, "ThPos")
    try:
        assert gripper.call("gripper_close") == codes.Result.OK
        width.wait(lambda v: v and v[-1][2][N] < MAX_WIDTH - 0.003, what="motion")
        width.clear()
        width.wait(lambda v: len(v) >= 2 and stamp(v[-1]) - stamp(v[0]) >= seconds,
                   what="%.1f s of closing" % seconds)
        assert gripper.call("gripper_stop") == codes.Result.OK
    finally:
        width_tap.close()
    rows = width.values()
    return statistics.median((a[2][N] - b[2][N]) / (stamp(b) - stamp(a))
                             for a, b in itertools.pairwise(rows) if stamp(b) > stamp(a))


def grip_vel_speeds(orb, system, refuse):
    """Closing speeds at the default grip_vel, after ``rtconf set grip_vel 0.02``, and after
    ``refuse(path)`` has tried bad values (how a refusal shows differs between the runtimes):
    (before, after, still). Ends with the gripper stopped, not open."""
    path = system.path_of(WRAPPER)
    gripper = service(orb, system)
    try:
        before = closing_speed(orb, system, gripper)
        assert gripper.call("gripper_open") == codes.Result.OK
        wait_standby(gripper)
        rtsupport.rtshell("rtconf", path, "set", "grip_vel", "0.02")
        assert "0.02" in rtsupport.rtshell("rtconf", path, "get", "grip_vel").stdout
        after = closing_speed(orb, system, gripper)
        assert gripper.call("gripper_open") == codes.Result.OK
        wait_standby(gripper)
        refuse(path)
        still = closing_speed(orb, system, gripper)
    finally:
        gripper.close()
    return before, after, still


def stamp(value):
    """A Samples value's timestamp (the sender's clock) in seconds."""
    return value[0] + value[1] / 1e9
