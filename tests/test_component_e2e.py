"""RH_HandCtrlWrapper end to end: real rtcd processes, a real omniNames, rtshell, the
simulated RH unit and the RMRC stand-in, observed through taps on the ports and driven
through com_tool_ctrl, the way a user's tools would."""
import math
import os
import sys
import time

import pytest
from rtctree.rtc import OpenRTM

import openrtm_mixed
import rtsupport
from rh_client import codes
from rh_client.errors import NotActiveError
from rh_client.ports import Injector, find_port
from rh_lab import system as rhsystem
from system_probes import (
    GRIP_VEL,
    MAX_WIDTH,
    OBJECT,
    RMRC,
    SLACK,
    STALL_TIME,
    UNIT,
    WRAPPER,
    N,
    component,
    grip_vel_speeds,
    service,
    tap,
    wait_standby,
)


def start(naming_service, tmp_path, object_width=OBJECT, pattern="zero", overrides=None,
          only=None, **kwargs):
    group = rhsystem.members(object_width=object_width, pattern=pattern, overrides=overrides)
    if only:
        group = [m for m in group if m.instance in only]
    return rhsystem.System(workdir=str(tmp_path), naming=naming_service.address,
                           start_naming=False, group=group, **kwargs).start()


@pytest.fixture
def running(request, naming_service, tmp_path, processes):
    """The whole system, active; parametrize indirectly with start()'s keyword arguments
    (``on_each_runtime`` adds the runtime)."""
    options = dict(getattr(request, "param", {}))
    if options.pop("runtime", "rtmlite") == "openrtm":
        if openrtm_mixed.problem():
            pytest.skip("opt-in run on real OpenRTM-aist-Python: %s" % openrtm_mixed.problem())
        system = openrtm_mixed.start_mixed(naming_service, tmp_path, processes, **options)
        try:
            system.activate()
            yield system
        finally:
            openrtm_mixed.stop_mixed(system)
    else:
        system = start(naming_service, tmp_path, **options)
        yield system
        system.stop()


def on_each_runtime(**options):
    """A scenario every runtime of the wrapper must pass (python-can's back-to-back
    pattern): on rtmlite, and with the wrapper on OpenRTM-aist-Python (the rest on rtmlite;
    opt-in, marked ``openrtm``); ``options`` for start()."""
    return pytest.mark.parametrize("running", [
        pytest.param(dict(options, runtime="rtmlite"), id="rtmlite"),
        pytest.param(dict(options, runtime="openrtm"), id="openrtm", marks=pytest.mark.openrtm),
    ], indirect=True)


# ---- the data path --------------------------------------------------------------------

VELOCITIES = [0.01, -0.02, 0.03, -0.04, 0.05, -0.06]


@pytest.mark.parametrize("running", [{"pattern": "constant", "overrides": {
    RMRC: {"velocity": ",".join(map(str, VELOCITIES))}}}], indirect=True)
def test_joint_velocities_pass_through_and_th_is_thposs_angles(orb, running):
    jgv_tap, jgv = tap(orb, running, WRAPPER, "JointGripVel")
    th_tap, th = tap(orb, running, WRAPPER, "Th")
    thpos_tap, thpos = tap(orb, running, UNIT, "ThPos")
    try:
        jgv.wait(lambda v: len(v) >= 50, what="JointGripVel")
        th.wait(lambda v: len(v) >= 50, what="Th")
    finally:
        for t in (jgv_tap, th_tap, thpos_tap):
            t.close()
    assert all(values[:N] == VELOCITIES and len(values) == N + 1 for _, _, values in jgv.values())
    by_stamp = {(sec, nsec): values for sec, nsec, values in thpos.values()}
    matched = 0
    for sec, nsec, angles in th.values():
        assert len(angles) == N
        if (sec, nsec) in by_stamp:
            matched += 1
            assert angles == by_stamp[(sec, nsec)][:N]
    assert matched >= 5
    moving = [a for _, _, a in th.values()]
    assert moving[0] != moving[-1]      # the arm does move under the constant velocities


# ---- the gripper against the simulated unit --------------------------------------------

@on_each_runtime()
def test_close_grasps_the_object_and_open_completes(orb, running):
    status_tap, status = tap(orb, running, WRAPPER, "GripperStatus")
    gripper = service(orb, running)
    try:
        assert gripper.call("get_cond") == codes.Condition.OPEN
        assert gripper.call("gripper_close") == codes.Result.OK
        assert gripper.call("get_mode") == codes.Mode.CLOSING
        closing = wait_standby(gripper)
        assert gripper.call("get_cond") == codes.Condition.CLOSED
        grasp = status.wait(lambda v: [s for s in v if s[2][0] == codes.Mode.STANDBY
                                       and s[2][4] == codes.Reason.OBJECT_GRASPED],
                            what="the grasp on GripperStatus")[-1][2]
        assert grasp[2] == pytest.approx(OBJECT, abs=2e-4)   # width
        assert grasp[3] == pytest.approx(OBJECT, abs=2e-4)   # held width
        assert gripper.call("gripper_open") == codes.Result.OK
        opening = wait_standby(gripper)
        assert gripper.call("get_cond") == codes.Condition.OPEN
    finally:
        gripper.close()
        status_tap.close()
    expected_close = (MAX_WIDTH - OBJECT) / GRIP_VEL + STALL_TIME
    expected_open = (MAX_WIDTH - 0.0005 - OBJECT) / GRIP_VEL
    assert closing == pytest.approx(expected_close, abs=SLACK)
    assert opening == pytest.approx(expected_open, abs=SLACK)


def test_stop_interrupts_and_nothing_moves_after(orb, running):
    # flush taps: each sample reaches the test before the component's next cycle begins
    width_tap, width = tap(orb, running, UNIT, "ThPos", subscription="flush")
    jgv_tap, jgv = tap(orb, running, WRAPPER, "JointGripVel", subscription="flush")
    gripper = service(orb, running)
    try:
        assert gripper.call("gripper_close") == codes.Result.OK
        width.wait(lambda v: v and v[-1][2][N] < 0.065, what="the fingers closing")
        assert gripper.call("gripper_stop") == codes.Result.OK
        assert gripper.call("get_mode") == codes.Mode.STANDBY
        assert gripper.call("get_cond") == codes.Condition.INTERRUPTED
        jgv.clear()
        jgv.wait(lambda v: len(v) >= 20, what="JointGripVel after the stop")
        # the cycle in progress when the stop was answered may still send the velocity it
        # had computed before it (its write comes after; seen under load); every later one is 0
        velocities = [values[N] for _, _, values in jgv.values()]
        assert all(v == 0.0 for v in velocities[1:]), velocities
        stopped_at = width.last()[2][N]
        width.clear()
        width.wait(lambda v: len(v) >= 20, what="ThPos after the stop")
        assert all(values[N] == pytest.approx(stopped_at, abs=1e-4)
                   for _, _, values in width.values())
        assert gripper.call("gripper_stop") == codes.Result.OK     # stop when idle: fine
    finally:
        gripper.close()
        width_tap.close()
        jgv_tap.close()


@pytest.mark.parametrize("running", [{"object_width": 0.0}], indirect=True)
def test_rtconf_grip_vel_changes_the_closing_speed(orb, running):
    def refuse(path):
        refused = rtsupport.rtshell("rtconf", path, "set", "grip_vel", "fast", check=False)
        assert refused.returncode != 0 and "grip_vel" in refused.stdout + refused.stderr

    before, after, still = grip_vel_speeds(orb, running, refuse)
    assert before == pytest.approx(0.01, rel=0.05)
    assert after == pytest.approx(0.02, rel=0.05)
    assert still == pytest.approx(0.02, rel=0.05)


@on_each_runtime(pattern="constant", overrides={RMRC: {"velocity": "0.02"}})
def test_deactivation_leaves_zero_velocity_on_the_wire(orb, running):
    jgv_tap, jgv = tap(orb, running, WRAPPER, "JointGripVel", subscription="flush")
    status_tap, status = tap(orb, running, WRAPPER, "GripperStatus", subscription="flush")
    gripper = service(orb, running)
    try:
        assert gripper.call("gripper_close") == codes.Result.OK
        jgv.wait(lambda v: v and v[-1][2][N] < 0 and v[-1][2][0] == 0.02, what="motion")
        rtsupport.rtshell("rtdeact", running.path_of(WRAPPER))
        last = jgv.wait(lambda v: v and v[-1][2] == [0.0] * (N + 1) and v[-1],
                        what="the zero JointGripVel")
        count = len(jgv.values())
        final_status = status.wait(lambda v: v and v[-1][2][0] == codes.ERROR and v[-1],
                                   what="the final status")
        with pytest.raises(NotActiveError):
            gripper.call("get_mode")
    finally:
        gripper.close()
        jgv_tap.close()
        status_tap.close()
    assert len(jgv.values()) == count          # nothing written after the zeros
    assert last[2] == [0.0] * (N + 1)
    assert final_status[2][4] == codes.Reason.DEACTIVATED
    assert "deactivated: gripper stopped, zero velocity sent" in \
        running.children[WRAPPER].output()


@on_each_runtime()
def test_a_pull_connection_to_an_input_is_warned_of_by_name(running):
    """The inputs are read as they are pushed (isNew): a pull connector would never be
    read, so connecting one is logged with the port and connector; the component keeps
    running."""
    system = running
    ports = "%s:ThPos" % system.path_of(UNIT), "%s:ThPos" % system.path_of(WRAPPER)
    rtsupport.rtshell("rtdis", *ports)                 # one connector between two ports
    rtsupport.rtshell("rtcon", *ports, "-n", "pulled", "-p", "dataport.dataflow_type=pull")
    log = system.children[WRAPPER]
    rtsupport.wait_until(lambda: "ThPos: connector pulled uses dataflow_type pull"
                         in log.output(), what="the warning")
    assert "JointVel: connector" not in log.output()        # push connectors: no warning
    assert rtsupport.rtshell("rtls", "-l", system.path_of(WRAPPER)).stdout.startswith("Active")


# ---- bad input ---------------------------------------------------------------------

@pytest.fixture
def wrapper_alone(naming_service, tmp_path):
    system = start(naming_service, tmp_path, only=[WRAPPER])
    yield system
    system.stop()


def test_bad_port_data_is_dropped_counted_and_moves_nothing(orb, wrapper_alone):
    system = wrapper_alone
    rtc = component(orb, system, WRAPPER)
    thpos = Injector(orb, find_port(rtc, "ThPos"))
    jointvel = Injector(orb, find_port(rtc, "JointVel"))
    # flush: every sample written before the watchdog's cycle has arrived when get_mode says so
    jgv_tap, jgv = tap(orb, system, WRAPPER, "JointGripVel", subscription="flush")
    gripper = service(orb, system)
    try:
        bad_thpos = [[0.0] * N, [0.0] * (N + 2), [0.0] * N + [math.nan],
                     [math.inf] + [0.0] * (N - 1) + [0.05]]
        bad_jointvel = [[0.1] * (N - 1), [math.nan] * N, [0.1] * (N + 1)]
        for values in bad_thpos:
            assert thpos.put(values) == OpenRTM.PORT_OK
        for values in bad_jointvel:
            assert jointvel.put(values) == OpenRTM.PORT_OK
        assert thpos.put_raw(b"\x01\x02\x03") == OpenRTM.PORT_ERROR   # not a TimedDoubleSeq
        jgv.clear()
        jgv.wait(lambda v: len(v) >= 20, what="JointGripVel")
        assert all(values == [0.0] * (N + 1) for _, _, values in jgv.values())
        assert gripper.call("get_cond") == codes.ERROR            # no valid width yet
        assert gripper.call("gripper_close") == codes.Result.STATE_UNKNOWN
        assert gripper.call("gripper_open") == codes.Result.STATE_UNKNOWN
        log = system.children[WRAPPER]
        rtsupport.wait_until(lambda: "JointVel: dropped" in log.output(), what="the warning")
        assert "ThPos: dropped a sample" in log.output()
        # a valid width, then a closing motion whose width turns into NaNs: the watchdog
        assert thpos.put([0.0] * N + [0.05]) == OpenRTM.PORT_OK
        rtsupport.wait_until(lambda: gripper.call("get_cond") == codes.Condition.INTERRUPTED,
                             what="the width taken")
        assert gripper.call("gripper_close") == codes.Result.OK
        jgv.wait(lambda v: v and v[-1][2][N] == -GRIP_VEL, what="closing velocity")
        deadline = time.monotonic() + 5
        while gripper.call("get_mode") != codes.Mode.STANDBY and time.monotonic() < deadline:
            thpos.put([0.0] * N + [math.nan])
        assert gripper.call("get_cond") == codes.Condition.INTERRUPTED
        jgv.clear()
        jgv.wait(lambda v: len(v) >= 10, what="JointGripVel after the watchdog")
        assert all(values[N] == 0.0 for _, _, values in jgv.values())
        assert rtsupport.rtshell("rtls", "-l", system.path_of(WRAPPER)).stdout.startswith("Active")
    finally:
        gripper.close()
        thpos.close()
        jointvel.close()
        jgv_tap.close()
    assert system.children[WRAPPER].alive()


# ---- as a user runs it: rtcd with the committed rtc.conf --------------------------------

def _launch(naming_service, processes, launcher, *options):
    """The component launched as a user does, with the committed rtc.conf and ``-o``
    options; (process, its rtshell path) once it is in the naming service."""
    argv = [sys.executable, *launcher, "-f", "rtc.conf", "-o",
            "corba.nameservers:" + naming_service.address]
    proc = processes.start(argv + [arg for option in options for arg in ("-o", option)],
                           name="wrapper")
    host_cxt = "%s.host_cxt" % os.uname().nodename
    path = "/%s/%s/%s.rtc" % (naming_service.address, host_cxt, WRAPPER)
    rtsupport.wait_until(lambda: rtsupport.rtshell("rtls", path, check=False).returncode == 0
                         or not proc.alive(), 20, what="the component in the naming service")
    assert proc.alive(), proc.output()
    return proc, path


@pytest.mark.parametrize("launcher", [["-m", "rtmlite.rtcd"], ["RH_HandCtrlWrapper.py"]],
                         ids=["rtcd", "standalone"])
def test_committed_rtc_conf_starts_an_inactive_component(orb, naming_service, processes,
                                                           launcher):
    proc, path = _launch(naming_service, processes, launcher)
    listing = rtsupport.rtshell("rtls", "-l", path).stdout
    # ports/inports/outports/service ports: the spec's, GripperStatus, and (interfaces
    # default) GripperState, Gripper and ManipulatorCommonInterface_Middle and _Common
    assert listing.startswith("Inactive") and "10/0  2/0  4/0  4/0" in listing
    cat = rtsupport.rtshell("rtcat", "-l", path).stdout
    for port in ("JointVel", "ThPos", "Th", "JointGripVel", "GripperStatus", "ComRHHandWrap"):
        assert port in cat
    assert "Instance name  com_tool_ctrl" in cat and "Type name      com_tool_ctrl" in cat
    # as OpenRTM, the address the ORB listens on in place of rtc.conf's "127.0.0.1:"
    extra = dict(line.split(None, 1) for line in
                 rtsupport.rtshell("rtcat", "-ll", path).stdout.splitlines()
                 if line.strip().startswith("corba.endpoints"))
    host, port = extra["corba.endpoints"].strip().rsplit(":", 1)
    assert host == "127.0.0.1" and rtsupport.port_open(int(port))
    assert extra["corba.endpoints_ipv4"] == extra["corba.endpoints"]
    conf = rtsupport.rtshell("rtconf", path, "-l", "list").stdout
    assert "max_width" in conf and "0.07" in conf and "jointnum" in conf
    rtsupport.rtshell("rtexit", path)
    proc.popen.wait(20)


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs to tell a bound process")
def test_manager_cpu_affinity_binds_every_thread_of_rtcd(orb, naming_service, processes):
    """OpenRTM's manager.cpu_affinity: the whole process, the ORB's threads serving calls too."""
    cpu = max(os.sched_getaffinity(0))
    proc, path = _launch(naming_service, processes, ["-m", "rtmlite.rtcd"],
                         "manager.cpu_affinity:%d" % cpu)
    rtsupport.rtshell("rtact", path)
    bound = {}
    for tid in map(int, os.listdir("/proc/%d/task" % proc.pid)):
        try:
            bound[tid] = os.sched_getaffinity(tid)
        except ProcessLookupError:      # ended meanwhile (the thread of a closed connection)
            pass
    assert len(bound) >= 3                         # main, EC, ORB threads
    assert bound == {tid: {cpu} for tid in bound}
    assert "manager.cpu_affinity: bound to CPU %d" % cpu in proc.output()
    rtsupport.rtshell("rtexit", path)
    proc.popen.wait(20)
