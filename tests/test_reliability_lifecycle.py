"""Lifecycle under load: 1 000 activate/deactivate (and error/reset) cycles while samples
stream in and the gripper is moving, at a high execution rate; every deactivation and
every error must leave an all-zero JointGripVel as the last sample on the wire, and the
cycles must leave no thread, file descriptor, port or connector behind. An exception in
a callback puts the component in ERROR with zero output; reset brings it back."""
import os
import time

import pytest
from rtctree.rtc import RTC

import gripper_logic as gl
from corba_peer import FAULT_WIDTH, WRAPPER, Component, Feeder, Injector, N, Tap, service, thpos
from rtsupport import wait_until

RATE = 2000.0          # Hz: fast cycles; the logic is rate-independent
CYCLES = 1000
ERROR_EVERY = 10       # every 10th cycle ends in ERROR and a reset instead of a deactivation
ZERO = [0.0] * (N + 1)
PORTS = ("JointVel", "ThPos", "Th", "JointGripVel", "GripperStatus", "ComRHHandWrap",
         "GripperState", "Gripper", "ManipulatorCommonInterface_Middle",
         "ManipulatorCommonInterface_Common")   # all interfaces


@pytest.fixture(scope="module")
def wrapper(module_processes, naming, tmp_path_factory):
    directory = tmp_path_factory.mktemp("lifecycle")
    fault_file = os.path.join(str(directory), "fail-onActivated")
    comp = Component(module_processes, directory, naming, WRAPPER, rate=RATE, faulty=True,
                     params={"width_timeout": "0.5", "jointvel_timeout": "0.5"},
                     env={"RELIABILITY_FAULT_FILE": fault_file})
    comp.fault_file = fault_file
    # flush: the zero sample of a deactivation is on our side before deactivate returns
    comp.out = Tap(comp.port("JointGripVel"), "flush", **{"dataport.corba_cdr.call_timeout": "2"})
    comp.thpos = Injector(comp.port("ThPos"))
    comp.service = service(comp.port("ComRHHandWrap"))
    yield comp
    for conn in (comp.out, comp.thpos, comp.service[0]):
        conn.close()


def _moving(comp, svc):
    """After an activation: give it a width, open, and wait for the velocity on the wire."""
    def opened():
        comp.thpos.put(thpos(0.035))
        return svc.gripper_open() == gl.Result.OK
    wait_until(opened, 5.0, interval=0.0005, what="gripper_open accepted")
    comp.out.samples.wait_last(lambda data: data[N] > 0.0 and data[:N] == [0.1] * N, 5.0,
                               "the opening velocity and the joint velocities on the wire")


def _snapshot(comp):
    threads, fds, rss = comp.proc_counts()
    ports = {p.get_port_profile().name: len(p.get_connector_profiles())
             for p in comp.rtc.get_ports()}
    return {"threads": threads, "fds": fds, "rss_kb": rss, "connectors": ports}


def test_a_thousand_cycles_leave_zeros_on_the_wire_and_nothing_behind(wrapper):
    comp = wrapper
    _, svc = comp.service
    feeds = [Feeder(comp.port("JointVel"), [0.1] * N, rate=500.0)]
    try:
        assert comp.activate() == RTC.RTC_OK        # one cycle first: every lazy thing exists
        _moving(comp, svc)
        assert comp.deactivate() == RTC.RTC_OK
        before = _snapshot(comp)
        comp.mark()
        errors = 0
        started = time.monotonic()
        for cycle in range(1, CYCLES + 1):
            assert comp.activate() == RTC.RTC_OK, cycle
            _moving(comp, svc)
            if cycle % ERROR_EVERY:
                assert comp.deactivate() == RTC.RTC_OK, cycle
                assert comp.out.samples.last() == ZERO, cycle
            else:
                comp.thpos.put(thpos(FAULT_WIDTH))
                wait_until(lambda: comp.state() == RTC.ERROR_STATE, 5.0, interval=0.0005,
                           what="ERROR in cycle %d" % cycle)
                comp.out.samples.wait_last(lambda data: data == ZERO, 2.0, "zeros in ERROR")
                assert comp.reset() == RTC.RTC_OK, cycle
                assert comp.state() == RTC.INACTIVE_STATE
                assert comp.out.samples.last() == ZERO, cycle
                errors += 1
            if cycle % 100 == 0:
                comp.out.samples.clear()
        elapsed = time.monotonic() - started
        after = _snapshot(comp)
    finally:
        for feed in feeds:
            feed.stop()
    print("\n%d cycles (%d through ERROR and reset) in %.1f s (%.1f ms each) at %g Hz; "
          "before %s, after %s" % (CYCLES, errors, elapsed, elapsed / CYCLES * 1e3, RATE,
                                   before, after))
    assert errors == CYCLES // ERROR_EVERY
    assert after["connectors"] == before["connectors"]
    assert set(after["connectors"]) == {"%s.%s" % (comp.instance, p) for p in PORTS}
    assert after["threads"] <= before["threads"] + 2     # omniORB's pool may breathe
    assert after["fds"] <= before["fds"] + 2
    assert comp.state() == RTC.INACTIVE_STATE
    out = comp.since_mark()   # each failure logged once (with its traceback), not per tick
    assert out.count("execution cycle failed; stopping the outputs") == errors
    assert out.count("RuntimeError: injected fault: ThPos width") == errors


def test_an_exception_in_a_callback_means_error_zeros_and_reset_recovers(wrapper):
    comp = wrapper
    _, svc = comp.service
    feed = Feeder(comp.port("JointVel"), [0.1] * N, rate=500.0)
    try:
        _error_and_reset(comp, svc)
    finally:
        feed.stop()


def _error_and_reset(comp, svc):
    # onExecute failing (the cycle's own guard catches it and answers RTC_ERROR)
    assert comp.activate() == RTC.RTC_OK
    _moving(comp, svc)
    comp.mark()
    comp.thpos.put(thpos(FAULT_WIDTH))
    wait_until(lambda: comp.state() == RTC.ERROR_STATE, 5.0, what="ERROR")
    comp.out.samples.wait_last(lambda data: data == ZERO, 2.0, "zeros")
    comp.wait_for(r"ERROR: RH_HandCtrlWrapper: execution cycle failed; stopping the outputs")
    comp.wait_for(r"RuntimeError: injected fault")
    comp.wait_for(r"internal error: gripper stopped, zero velocity sent")
    count = comp.out.samples.count()
    assert comp.deactivate() == RTC.PRECONDITION_NOT_MET and comp.activate() == \
        RTC.PRECONDITION_NOT_MET   # ERROR leaves only by reset
    assert comp.out.samples.count() == count            # nothing written while in ERROR
    assert comp.reset() == RTC.RTC_OK
    assert comp.state() == RTC.INACTIVE_STATE
    assert comp.activate() == RTC.RTC_OK
    _moving(comp, svc)                                  # it works again
    assert comp.deactivate() == RTC.RTC_OK

    # onActivated raising out of the callback, into the runtime
    open(comp.fault_file, "w").close()
    try:
        comp.mark()
        assert comp.activate() == RTC.PRECONDITION_NOT_MET
        assert comp.state() == RTC.ERROR_STATE
        comp.wait_for(r"onActivated raised an exception: the component goes to ERROR")
        assert comp.out.samples.last() == ZERO          # still the deactivation's zeros
        assert comp.reset() == RTC.RTC_OK
    finally:
        os.remove(comp.fault_file)
    assert comp.activate() == RTC.RTC_OK
    _moving(comp, svc)
    assert svc.get_mode() == gl.Mode.OPENING
    assert comp.deactivate() == RTC.RTC_OK
    assert comp.out.samples.last() == ZERO
