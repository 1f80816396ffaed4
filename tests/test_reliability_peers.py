"""Stale and dying peers, with real processes: the RMRC stand-in stops writing (SIGSTOP)
and is killed -9; the simulated unit stops publishing ThPos in the middle of a motion; a
unit that creeps but never arrives; a connected peer killed -9 while the wrapper writes to
it; the naming service restarted under a running component; profile calls with both peers hung;
a unit held past the call timeout and wired again with stock rtcon (its stale half
replaced); a connection refused because a hung peer cannot confirm a stale half, and the
rtdis line that clears it.

Times are measured from the moment the fault is injected to the first sample on the wire
that shows the reaction (taps with ``flush`` subscriptions, arrival times on the test's
monotonic clock) and printed (``pytest -s``); docs/reliability.md quotes them."""
import os
import signal
import subprocess
import time

import omniORB
import pytest
from omniORB import CORBA
from rtctree.rtc import RTC

import gripper_logic as gl
import rtsupport
from corba_peer import (
    RMRC,
    UNIT,
    WRAPPER,
    Component,
    Feeder,
    N,
    Stopped,
    Tap,
    data_properties,
    link,
    nv,
    resolve,
    service,
    thpos,
)
from rtsupport import wait_until

TIMEOUT = 0.1     # s: the wrapper's default jointvel_timeout and width_timeout
SLACK = 0.25      # s: scheduling of three busy processes on a small, shared machine
TAP = {"dataport.corba_cdr.call_timeout": "2"}   # a slow test process is not a dead peer


def _first_after(samples, since, predicate):
    for at, data in samples.rows():
        if at >= since and predicate(data):
            return at
    return None


def _kill9(component):
    component.process.stop(signal.SIGKILL)
    assert not component.process.alive()


def test_a_stalled_then_killed_rmrc_gives_zero_joint_velocities_within_the_timeout(
        processes, naming, tmp_path):
    wrapper = Component(processes, tmp_path, naming, WRAPPER)
    rmrc = Component(processes, tmp_path, naming, RMRC,
                     params={"pattern": "constant", "velocity": "0.2"})
    link(rmrc.port("JointVel"), wrapper.port("JointVel"))
    out = Tap(wrapper.port("JointGripVel"), **TAP)
    moving, still = [0.2] * N, [0.0] * N
    try:
        assert rmrc.activate() == RTC.RTC_OK and wrapper.activate() == RTC.RTC_OK
        out.samples.wait_last(lambda data: data[:N] == moving, 5.0, "RMRC's velocities")
        wrapper.mark()
        with Stopped(rmrc) as stall:
            rmrc.mark()   # what it says when it wakes up
            zero_at, _ = out.samples.wait_last(lambda data: data[:N] == still, 5.0, "zeros")
        wrapper.wait_for(r"WARNING: RH_HandCtrlWrapper: JointVel: none for 0.100 s \(stale "
                         r"RMRC\?\): joint velocities are sent as 0")
        # Resumed. If SIGSTOP caught its put in flight, that call timed out on waking up and
        # RMRC dropped the connector (OpenRTM's CONNECTION_LOST); then it is wired again,
        # as rtcon would. Either way its velocities are taken again at once.
        back = lambda: out.samples.last()[:N] == moving   # noqa: E731
        wait_until(lambda: back() or "lost" in rmrc.since_mark(), 5.0, interval=0.005,
                   what="RMRC's velocities again, or its connector lost")
        if not back():
            rmrc.wait_for(r"WARNING: rtmlite.dataports: port RMRCStandIn0.JointVel: connector "
                          r"\S+ lost")
            wait_until(lambda: rmrc.connector_count("JointVel") == 0, 5.0, what="dropped")
            link(rmrc.port("JointVel"), wrapper.port("JointVel"))
            print("\n(RMRC dropped its connector after the stall; wired again)")
        out.samples.wait_last(lambda data: data[:N] == moving, 5.0, "velocities again")
        wrapper.wait_for(r"INFO: RH_HandCtrlWrapper: JointVel: receiving joint velocities")
        killed = time.monotonic()
        _kill9(rmrc)
        dead_at, _ = out.samples.wait_last(lambda data: data[:N] == still, 5.0, "zeros")
        wait_until(lambda: wrapper.connector_count("JointVel") == 0, 10.0,
                   what="the dead writer's connector dropped")
        assert wrapper.state() == RTC.ACTIVE_STATE
        assert all(data[:N] in (moving, still) for data in out.samples.values())
    finally:
        out.close()
    print("\nRMRC stopped (SIGSTOP): its last velocities kept, zeros %.3f s after; RMRC "
          "killed -9: zeros %.3f s after (jointvel_timeout %g s)"
          % (zero_at - stall.at, dead_at - killed, TIMEOUT))
    # The last velocities stay in use for the timeout (less RMRC's own last period and
    # scheduling), then zeros follow at once.
    assert TIMEOUT - 0.05 <= zero_at - stall.at <= TIMEOUT + SLACK
    assert dead_at - killed <= TIMEOUT + SLACK


@pytest.fixture
def loop(processes, naming, tmp_path):
    """The wrapper and the simulated unit wired both ways, both ACTIVE; taps on the
    wrapper's JointGripVel and GripperStatus."""
    wrapper = Component(processes, tmp_path, naming, WRAPPER)
    unit = Component(processes, tmp_path, naming, UNIT,
                     params={"width": "0.07", "command_timeout": "0.5"})
    link(unit.port("ThPos"), wrapper.port("ThPos"))
    link(wrapper.port("JointGripVel"), unit.port("JointGripVel"))
    taps = Tap(wrapper.port("JointGripVel"), **TAP), Tap(wrapper.port("GripperStatus"), **TAP)
    conn, svc = service(wrapper.port("ComRHHandWrap"))
    assert unit.activate() == RTC.RTC_OK and wrapper.activate() == RTC.RTC_OK
    wait_until(lambda: svc.get_cond() == gl.Condition.OPEN, 5.0, what="the unit's width")
    yield wrapper, unit, svc, taps[0].samples, taps[1].samples
    for closable in (conn,) + taps:
        closable.close()


def test_a_unit_that_stops_publishing_stops_the_motion_by_the_watchdog(loop):
    wrapper, unit, svc, out, status = loop
    assert svc.gripper_close() == gl.Result.OK
    out.wait_last(lambda data: data[N] < 0.0, 5.0, "closing")
    with Stopped(unit) as silence:
        stop_at, _ = out.wait_last(lambda data: data[N] == 0.0, 5.0, "the gripper stopped")
        status.wait_last(lambda data: data[4] == gl.Reason.WATCHDOG, 2.0, "reason WATCHDOG")
        assert svc.get_mode() == gl.Mode.STANDBY
        assert svc.get_cond() == gl.Condition.INTERRUPTED
    print("\nThPos stopped while closing: gripper velocity 0 after %.3f s (width_timeout %g s)"
          % (stop_at - silence.at, TIMEOUT))
    assert stop_at - silence.at <= TIMEOUT + SLACK
    # The unit publishes again: nothing moves unless asked.
    resumed = time.monotonic()
    status.wait_rows(lambda rows: rows[-1][0] > resumed + 0.5, 5.0, "half a second of status")
    assert all(data[N] == 0.0 for t, data in out.rows() if t > stop_at)
    assert svc.get_mode() == gl.Mode.STANDBY
    assert wrapper.state() == RTC.ACTIVE_STATE and unit.state() == RTC.ACTIVE_STATE


def test_a_motion_that_never_arrives_ends_at_the_motion_timeout(processes, naming, tmp_path):
    """The fingers creep (fast enough not to look stalled, too slow to arrive): the motion
    ends at motion_timeout with reason TIMEOUT."""
    motion_timeout = 0.5
    wrapper = Component(processes, tmp_path, naming, WRAPPER, params={
        "max_width": "0.02", "grip_vel": "0.05", "motion_timeout": motion_timeout})
    out, status = Tap(wrapper.port("JointGripVel"), **TAP), Tap(wrapper.port("GripperStatus"), **TAP)
    creep = Feeder(wrapper.port("ThPos"), lambda t: thpos(0.005 + 0.005 * t), rate=500.0)
    conn, svc = service(wrapper.port("ComRHHandWrap"))
    try:
        assert wrapper.activate() == RTC.RTC_OK
        wait_until(lambda: svc.get_cond() == gl.Condition.INTERRUPTED, 5.0, what="a width")
        assert svc.gripper_open() == gl.Result.OK
        opened = time.monotonic()
        out.samples.wait_last(lambda data: data[N] > 0.0, 5.0, "opening")
        stop_at, _ = out.samples.wait_last(lambda data: data[N] == 0.0, 5.0, "the timeout")
        status.samples.wait_last(lambda data: data[4] == gl.Reason.TIMEOUT, 2.0, "reason TIMEOUT")
        assert svc.get_cond() == gl.Condition.INTERRUPTED
    finally:
        creep.stop()
        for closable in (conn, out, status):
            closable.close()
    print("\nmotion_timeout %g s: the motion stopped %.3f s after gripper_open"
          % (motion_timeout, stop_at - opened))
    assert motion_timeout - 0.01 <= stop_at - opened <= motion_timeout + SLACK


def test_a_peer_killed_9_neither_blocks_nor_crashes_the_writer(loop):
    wrapper, unit, svc, out, status = loop
    assert svc.gripper_close() == gl.Result.OK
    out.wait_last(lambda data: data[N] < 0.0, 5.0, "closing")
    wrapper.mark()
    before = wrapper.ec_stats()
    killed = time.monotonic()
    _kill9(unit)
    # The writer goes on: a second of samples arrives, the motion ends (no width any
    # more) and the dead reader's connector is dropped without anybody's help.
    out.wait_rows(lambda rows: rows[-1][0] > killed + 1.0, 5.0, "a second of samples after the kill")
    wrapper.wait_for(r"WARNING: rtmlite.dataports: port RH_HandCtrlWrapper0.JointGripVel: "
                     r"connector \S+ lost")
    after = wrapper.ec_stats()
    ticks_per_s = (after["ticks"] - before["ticks"]) / (time.monotonic() - killed)
    wait_until(lambda: wrapper.connector_count("JointGripVel") == 1, 5.0,
               what="only our tap left on JointGripVel")
    wait_until(lambda: wrapper.connector_count("ThPos") == 0, 10.0,
               what="the dead writer's connector dropped from ThPos")
    status.wait_last(lambda data: data[4] == gl.Reason.WATCHDOG, 2.0, "the motion stopped")
    assert wrapper.state() == RTC.ACTIVE_STATE and wrapper.process.alive()
    assert "Traceback" not in wrapper.output()
    print("\nunit killed -9: the wrapper's EC ran %.0f ticks/s after it (longest tick ever "
          "%.1f ms)" % (ticks_per_s, after["max_tick_us"] / 1000))
    assert ticks_per_s >= 500


def test_a_hung_reader_holds_the_writer_once_for_the_call_timeout_then_is_dropped(loop):
    """A reader that stops answering (SIGSTOP, its socket still open) holds a flush
    writer for one call timeout (0.1 s), then its connector is dropped as lost."""
    wrapper, unit, svc, out, status = loop
    assert svc.gripper_close() == gl.Result.OK
    out.wait_last(lambda data: data[N] < 0.0, 5.0, "closing")
    wrapper.mark()
    with Stopped(unit) as hang:
        # (the profile calls on a port with a hung peer: the test below)
        wrapper.wait_for(r"WARNING: rtmlite.dataports: port RH_HandCtrlWrapper0.JointGripVel: "
                         r"connector \S+ lost \(CORBA.TIMEOUT\(omniORB.TIMEOUT_CallTimedOutOnClient")
        before, since = wrapper.ec_stats(), time.monotonic()
        out.wait_rows(lambda rows: rows[-1][0] > hang.at + 1.0, 5.0, "a second of samples")
        after = wrapper.ec_stats()
        rate = (after["ticks"] - before["ticks"]) / (time.monotonic() - since)
        status.wait_last(lambda data: data[4] == gl.Reason.WATCHDOG, 2.0, "the motion stopped")
        assert wrapper.state() == RTC.ACTIVE_STATE
    wait_until(lambda: wrapper.connector_count("JointGripVel") == 1, 15.0,
               what="only our tap left on JointGripVel")
    rows = out.rows()
    gap = max(b[0] - a[0] for a, b in zip(rows, rows[1:], strict=False) if b[0] > hang.at)
    print("\nreader hung: the writer's longest tick %.1f ms, longest gap between its samples "
          "%.3f s, %.0f ticks/s once the connector was dropped"
          % (after["max_tick_us"] / 1000, gap, rate))
    assert after["max_tick_us"] / 1e6 <= 0.1 + SLACK     # held once, for the call timeout
    assert gap <= 0.1 + SLACK and rate >= 500


def test_a_hung_peer_does_not_hold_the_ports_profile_calls(loop):
    """rtcat/rtls -l stay responsive while a connected peer hangs: the dead-peer check runs
    in the background, and the calls answer with the connectors known."""
    wrapper, unit, svc, out, status = loop
    port = wrapper.port("ThPos")           # connected to the unit's ThPos
    omniORB_timeout_ms = 2000
    omniORB.setClientCallTimeout(port, omniORB_timeout_ms)
    took = []
    with Stopped(unit):
        for _ in range(2):
            started = time.monotonic()
            try:
                profiles = port.get_connector_profiles()
            finally:
                took.append(time.monotonic() - started)
            assert len(profiles) == 1           # the hung peer's connector is still listed
    print("\nget_connector_profiles with a hung peer: %.3f s, then %.3f s" % tuple(took))
    assert max(took) <= 1.0


def _wired(a, b):
    """The connector ids both ports list (a working connection), from each side's lists."""
    ids = lambda port: {prof.connector_id for prof in port.get_connector_profiles()}  # noqa: E731
    return ids(a) & ids(b)


def _the_system(processes, naming, tmp_path, extra=(), rmrc_active=True):
    """The wrapper, the unit (30 mm object) and the RMRC stand-in, each in an rtcd of its
    own, wired both ways with stock rtcon; the unit and the wrapper active."""
    wrapper = Component(processes, tmp_path, naming, WRAPPER, extra=extra)
    unit = Component(processes, tmp_path, naming, UNIT, extra=extra,
                     params={"width": "0.07", "object_width": "0.03"})
    rmrc = Component(processes, tmp_path, naming, RMRC, extra=extra)
    for line in _RTCON_LINES:
        _rtcon(line, wrapper, unit, rmrc, check=True)
    for component in (unit, wrapper) + ((rmrc,) if rmrc_active else ()):
        assert component.activate() == RTC.RTC_OK
    return wrapper, unit, rmrc


_RTCON_LINES = ["U:ThPos W:ThPos", "W:JointGripVel U:JointGripVel", "R:JointVel W:JointVel",
                "W:Th R:Th"]


def _rtcon(line, wrapper, unit, rmrc, check=False):
    """``rtcon`` of a line such as ``U:ThPos W:ThPos`` (W wrapper, U unit, R RMRC)."""
    named = {"W": wrapper, "U": unit, "R": rmrc}
    paths = ["%s:%s" % (named[c].path(), port)
             for c, port in (item.split(":") for item in line.split())]
    return rtsupport.rtshell("rtcon", *paths, check=check)


def _gripper(naming, *args):
    return subprocess.run([os.path.join(rtsupport.BIN, "rh-gripper"), "--naming", naming.address]
                          + list(args), env=rtsupport.child_env(), cwd=rtsupport.REPO,
                          capture_output=True, text=True, timeout=60)


def test_one_profile_sweep_with_both_peers_hung_answers_at_once(processes, naming, tmp_path):
    """RTSystemEditor's poll and rtls -l: get_port_profile and get_connector_profiles on
    each of the wrapper's ports (ten, with both MCI ports) while RMRC and the
    unit are both stopped (SIGSTOP).
    OpenRTM makes the dead-peer check inside each call, so a hung peer holds it; here the
    check runs in the background and every call answers at once."""
    wrapper, unit, rmrc = _the_system(processes, naming, tmp_path)
    ports = wrapper.rtc.get_ports()
    assert len(ports) >= 9
    for port in ports:
        omniORB.setClientCallTimeout(port, 5000)
    took = []
    with Stopped(unit), Stopped(rmrc):
        for _ in range(3):
            started = time.monotonic()
            for port in ports:
                port.get_port_profile()
                port.get_connector_profiles()
            took.append(time.monotonic() - started)
    print("\nprofile sweep of %d ports, both peers hung: %s s"
          % (len(ports), ", ".join("%.3f" % t for t in took)))
    assert max(took) <= 1.0


HOLD_PAST_THE_CALL_TIMEOUT = 12.0
"""s: longer than the ORB's call timeout (OpenRTM's default 10 s): the
wrapper's disconnect notification times out and the unit, when it wakes, never gets it."""


def test_a_unit_held_past_the_call_timeout_is_wired_again_by_the_same_rtcon(
        processes, naming, tmp_path):
    """RHUnitSim stopped (SIGSTOP) for 12 s: the wrapper drops its JointGripVel connector
    (the flush put times out) but its notify_disconnect to the unit times out too, so the
    unit's InPort keeps its half. OpenRTM's rule refuses the same rtcon line after that
    (already connected); now the unit asks the wrapper's port whether it still lists that
    connector, drops the stale half and accepts the connection."""
    wrapper, unit, rmrc = _the_system(processes, naming, tmp_path)
    jgv_w, jgv_u = wrapper.port("JointGripVel"), unit.port("JointGripVel")
    thpos_u, thpos_w = unit.port("ThPos"), wrapper.port("ThPos")
    assert _wired(jgv_w, jgv_u)
    wrapper.mark()
    with Stopped(unit) as held:
        wait_until(lambda: time.monotonic() >= held.at + HOLD_PAST_THE_CALL_TIMEOUT,
                   HOLD_PAST_THE_CALL_TIMEOUT + 5, interval=0.1, what="the hold")
    wrapper.wait_for(r"port RH_HandCtrlWrapper0.JointGripVel: notify_disconnect\(\S+\) on a "
                     r"peer failed: CORBA.TIMEOUT")
    stale = {p.connector_id for p in jgv_u.get_connector_profiles()}
    assert stale and not _wired(jgv_w, jgv_u), "the trap: a half on the unit only"
    unit.mark()
    again = _rtcon("W:JointGripVel U:JointGripVel", wrapper, unit, rmrc)
    assert again.returncode == 0, again
    unit.wait_for(r"WARNING: rtmlite.portbase: port RHUnitSim0.JointGripVel: connector %s "
                  r"\(.*\) is no longer listed by its peer" % stale.pop())
    assert len(_wired(jgv_w, jgv_u)) == 1 and len(jgv_u.get_connector_profiles()) == 1
    if not _wired(thpos_u, thpos_w):       # the unit's own put, caught by the stop, timed out
        assert _rtcon("U:ThPos W:ThPos", wrapper, unit, rmrc).returncode == 0
    closed = _gripper(naming, "close", "--wait")
    assert closed.returncode == 0 and "OBJECT_GRASPED" in closed.stdout, closed


def test_a_connect_the_peer_cannot_confirm_is_refused_naming_the_command_that_clears_it(
        processes, naming, tmp_path):
    """The wrapper's JointVel holds a connector to RMRC's, and RMRC hangs (SIGSTOP): a new
    connection between the two ports (rtcon, the wrapper's port first) is refused, since
    RMRC cannot say whether the old one is stale; the wrapper logs the connector and the
    rtdis line that clears it. That line works while RMRC still hangs (it takes the
    wrapper one call timeout, set to 2 s here through corba.args), and afterwards RMRC's
    leftover half is replaced by the next rtcon."""
    extra = ["corba.args: -ORBclientCallTimeOutPeriod 2000 -ORBinConScanPeriod 0"]
    wrapper, unit, rmrc = _the_system(processes, naming, tmp_path, extra=extra,
                                      rmrc_active=False)   # an inactive RMRC writes nothing
    jv_r, jv_w = rmrc.port("JointVel"), wrapper.port("JointVel")
    (old,) = _wired(jv_r, jv_w)
    wrapper.mark()
    with Stopped(rmrc):
        # (rtcon itself would hang on RMRC's component; RTSystemEditor's drop from the
        # wrapper's port is one connect call, as here)
        profile = RTC.ConnectorProfile("JointVel_JointVel", "", [jv_w, jv_r], [
            nv(k, v) for k, v in data_properties("new").items()])
        omniORB.setClientCallTimeout(jv_w, 10000)
        started = time.monotonic()
        code, _ = jv_w.connect(profile)
        took = time.monotonic() - started
        assert code == RTC.PRECONDITION_NOT_MET
        line = wrapper.wait_for(r"ERROR: rtmlite.portbase: port RH_HandCtrlWrapper0.JointVel: "
                                r"refusing connector \S+: connector %s .* did not say within "
                                r"1.0 s whether it still lists it \(TIMEOUT_CallTimedOutOnClient"
                                r"\).*clear it: (rtdis -i %s \S+:JointVel) -- then connect again"
                                % (old, old))
        command = line.group(1).split()
        assert command[-1] == "%s:JointVel" % wrapper.path(), command
        cleared = rtsupport.rtshell(*command, check=False)
        assert cleared.returncode == 0, cleared
        assert jv_w.get_connector_profiles() == []
    unit_side = {p.connector_id for p in jv_r.get_connector_profiles()}
    again = _rtcon("R:JointVel W:JointVel", wrapper, unit, rmrc)
    assert again.returncode == 0, again
    assert len(_wired(jv_r, jv_w)) == 1 and len(jv_r.get_connector_profiles()) == 1
    print("\nrefused in %.2f s; after rtdis RMRC kept %d stale half (replaced by the next rtcon)"
          % (took, len(unit_side)))


def test_a_restarted_naming_service_gets_the_component_back(processes, client_orb, tmp_path):
    """The component keeps running and serving while the naming service is away, and is
    bound again within naming.update.interval (0.5 s here, OpenRTM's default 10 s)."""
    service_ = rtsupport.NamingService().start()
    try:
        wrapper = Component(processes, tmp_path, service_, WRAPPER)
        conn, svc = service(wrapper.port("ComRHHandWrap"))
        assert wrapper.activate() == RTC.RTC_OK
        service_.stop()
        assert svc.get_mode() == gl.Mode.STANDBY        # served meanwhile
        assert wrapper.state() == RTC.ACTIVE_STATE
        service_ = rtsupport.NamingService(port=service_.port).start()
        restarted = time.monotonic()
        def bound():
            try:
                return resolve(service_.address, wrapper.instance) is not None
            except (CORBA.TRANSIENT, CORBA.COMM_FAILURE):   # our connection to the old one
                return False
        wait_until(bound, 10.0, interval=0.05, what="the component bound again")
        back = time.monotonic() - restarted
        wrapper.lookup()
        assert wrapper.state() == RTC.ACTIVE_STATE
        listing = rtsupport.rtshell("rtls", "/%s/" % service_.address).stdout
        assert "RH_HandCtrlWrapper0.rtc" in listing
        conn.close()
    finally:
        service_.stop()
    print("\nnaming service restarted: the component bound again after %.2f s" % back)
    assert back <= 0.5 + 2.0
