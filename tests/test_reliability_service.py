"""Service misuse: com_tool_ctrl called while the component is inactive, in ERROR, before
any ThPos arrived, and by many clients at once while the 1 kHz loop drives the simulated
unit. No call may dead-lock, raise anything but OpenRTM's "not active", or answer a code
outside the spec's; and nothing may move that was not asked to."""
import random
import threading
import time

import pytest
from omniORB import CORBA
from rtctree.rtc import RTC

import gripper_logic as gl
from corba_peer import FAULT_WIDTH, UNIT, WRAPPER, Component, Injector, Tap, link, service, thpos
from rtsupport import wait_until

OPS = ("gripper_open", "gripper_close", "gripper_stop", "get_cond", "get_mode")
ANSWERS = {  # what each operation may answer once the width is known, while ACTIVE
    "gripper_open": {gl.Result.OK}, "gripper_close": {gl.Result.OK},
    "gripper_stop": {gl.Result.OK},
    "get_cond": {int(c) for c in gl.Condition if c is not gl.Condition.UNKNOWN},
    "get_mode": {int(m) for m in gl.Mode},
}
THREADS, CALLS = 8, 1000


@pytest.fixture(scope="module")
def system(module_processes, naming, tmp_path_factory):
    """A fault-injecting wrapper and the simulated unit, not yet connected to each other."""
    directory = tmp_path_factory.mktemp("service")
    wrapper = Component(module_processes, directory, naming, WRAPPER, faulty=True,
                        params={"width_timeout": "0.5", "jointvel_timeout": "0.5"})
    unit = Component(module_processes, directory, naming, UNIT,
                     params={"width": "0.035", "command_timeout": "0.5"})
    return wrapper, unit


def _all_fail_not_active(svc):
    for op in OPS:
        with pytest.raises(CORBA.OBJECT_NOT_EXIST):
            getattr(svc, op)()


def test_calls_while_inactive_answer_object_not_exist(system):
    """As OpenRTM: the provider exists only while its component is ACTIVE (so a client
    can tell "not active" from a gripper answer); nothing is written meanwhile."""
    wrapper, _ = system
    out = Tap(wrapper.port("JointGripVel"))
    conn, svc = service(wrapper.port("ComRHHandWrap"))
    try:
        assert wrapper.state() == RTC.INACTIVE_STATE
        _all_fail_not_active(svc)
        assert out.samples.count() == 0
        assert wrapper.state() == RTC.INACTIVE_STATE
    finally:
        conn.close()
        out.close()


def test_calls_before_any_thpos_refuse_to_move(system):
    wrapper, _ = system
    out = Tap(wrapper.port("JointGripVel"))
    conn, svc = service(wrapper.port("ComRHHandWrap"))
    assert wrapper.activate() == RTC.RTC_OK
    try:
        assert svc.get_cond() == gl.ERROR                       # condition unknown
        assert svc.get_mode() == gl.Mode.STANDBY
        for _ in range(20):
            assert svc.gripper_open() == gl.Result.STATE_UNKNOWN
            assert svc.gripper_close() == gl.Result.STATE_UNKNOWN
            assert svc.gripper_stop() == gl.Result.OK           # stopping is always fine
        assert svc.get_mode() == gl.Mode.STANDBY
        out.samples.wait(lambda values: len(values) >= 50, 5.0, "JointGripVel samples")
        assert all(data == [0.0] * 7 for data in out.samples.values())
    finally:
        assert wrapper.deactivate() == RTC.RTC_OK
        conn.close()
        out.close()


def test_calls_in_error_answer_object_not_exist_and_reset_brings_it_back(system):
    wrapper, _ = system
    out = Tap(wrapper.port("JointGripVel"))
    feed = Injector(wrapper.port("ThPos"))
    conn, svc = service(wrapper.port("ComRHHandWrap"))
    assert wrapper.activate() == RTC.RTC_OK
    try:
        wait_until(lambda: feed.put(thpos(0.035)) is not None and svc.get_cond() == 3, 5.0,
                   interval=0.002, what="a first width")
        assert svc.gripper_close() == gl.Result.OK
        wait_until(lambda: feed.put(thpos(0.035)) is not None and (out.samples.last() or [0.0] * 7)[6] < 0,
                   5.0, interval=0.002, what="closing on JointGripVel")
        feed.put(thpos(FAULT_WIDTH))
        wait_until(lambda: wrapper.state() == RTC.ERROR_STATE, 5.0, what="ERROR")
        assert out.samples.wait_last(lambda data: data == [0.0] * 7, 2.0)
        _all_fail_not_active(svc)
        assert wrapper.reset() == RTC.RTC_OK
        assert wrapper.state() == RTC.INACTIVE_STATE
        assert wrapper.activate() == RTC.RTC_OK
        wait_until(lambda: feed.put(thpos(0.035)) is not None and svc.get_cond() == 3, 5.0,
                   interval=0.002, what="a first width after the reset")
        assert svc.get_mode() == gl.Mode.STANDBY   # the motion ended with the error
    finally:
        if wrapper.state() == RTC.ERROR_STATE:
            wrapper.reset()
        if wrapper.state() == RTC.ACTIVE_STATE:
            assert wrapper.deactivate() == RTC.RTC_OK
        conn.close()
        feed.close()
        out.close()


def test_a_command_and_the_queries_after_it_agree(system):
    """One client alone: what a command returns is what the queries answer next."""
    wrapper, unit = system
    ids = [link(unit.port("ThPos"), wrapper.port("ThPos")),
           link(wrapper.port("JointGripVel"), unit.port("JointGripVel"))]
    conn, svc = service(wrapper.port("ComRHHandWrap"))
    assert unit.activate() == RTC.RTC_OK and wrapper.activate() == RTC.RTC_OK
    try:
        wait_until(lambda: svc.get_cond() != gl.ERROR, 5.0, what="a first width")
        for op, mode, cond in (("gripper_open", gl.Mode.OPENING, gl.Condition.MOVING),
                               ("gripper_stop", gl.Mode.STANDBY, gl.Condition.INTERRUPTED),
                               ("gripper_close", gl.Mode.CLOSING, gl.Condition.MOVING),
                               ("gripper_open", gl.Mode.OPENING, gl.Condition.MOVING),
                               ("gripper_stop", gl.Mode.STANDBY, gl.Condition.INTERRUPTED)):
            assert getattr(svc, op)() == gl.Result.OK
            assert (svc.get_mode(), svc.get_cond()) == (mode, cond), op
    finally:
        assert wrapper.deactivate() == RTC.RTC_OK and unit.deactivate() == RTC.RTC_OK
        conn.close()
        wrapper.port("ThPos").disconnect(ids[0])
        wrapper.port("JointGripVel").disconnect(ids[1])


def test_many_clients_at_once_neither_deadlock_nor_disagree(system):
    """8 clients, each with a connection of its own, 1 000 mixed calls each, while the
    loop runs the simulated unit; then the loop still runs and the state is coherent."""
    wrapper, unit = system
    ids = [link(unit.port("ThPos"), wrapper.port("ThPos")),
           link(wrapper.port("JointGripVel"), unit.port("JointGripVel"))]
    out = Tap(wrapper.port("JointGripVel"), "new")
    status = Tap(wrapper.port("GripperStatus"), "new")
    baseline = wrapper.connector_count("ComRHHandWrap")
    clients = [service(wrapper.port("ComRHHandWrap")) for _ in range(THREADS)]
    assert unit.activate() == RTC.RTC_OK and wrapper.activate() == RTC.RTC_OK
    errors, answers = [], {op: set() for op in OPS}
    lock = threading.Lock()

    def client(svc, seed):
        rng = random.Random(seed)
        seen = {op: set() for op in OPS}
        try:
            for _ in range(CALLS):
                op = rng.choice(OPS)
                seen[op].add(int(getattr(svc, op)()))
        except Exception as err:   # noqa: BLE001  (reported below, with the thread)
            with lock:
                errors.append(repr(err))
        with lock:
            for op in OPS:
                answers[op] |= seen[op]

    try:
        wait_until(lambda: clients[0][1].get_cond() != gl.ERROR, 5.0, what="a first width")
        stats = wrapper.ec_stats()
        ticks, skipped = stats["ticks"], stats["skipped"]
        threads = [threading.Thread(target=client, args=(svc, i), name="client-%d" % i)
                   for i, (_, svc) in enumerate(clients)]
        started = time.monotonic()
        for t in threads:
            t.start()
        for t in threads:
            t.join(120.0)
        elapsed = time.monotonic() - started
        assert not any(t.is_alive() for t in threads), "a client is stuck (dead-lock?)"
        assert errors == []
        for op in OPS:
            assert answers[op] <= ANSWERS[op], (op, answers[op])
        stats = wrapper.ec_stats()
        ticked, skipped = stats["ticks"] - ticks, stats["skipped"] - skipped
        print("\n%d x %d mixed calls: %.2f s (%.0f calls/s); EC ticks meanwhile %d = %.0f%% "
              "of the nominal %.0f (%d slots skipped)" % (
                  THREADS, CALLS, elapsed, THREADS * CALLS / elapsed, ticked,
                  100 * ticked / (elapsed * 1000), elapsed * 1000, skipped))
        # The loop kept running all along (on a 2-core machine shared with the unit's
        # process and these 8 clients it keeps 55-100 % of its slots, docs/reliability.md).
        assert ticked >= 0.25 * elapsed * 1000
        # Afterwards: stopped means stopped, everywhere one looks.
        svc = clients[0][1]
        assert svc.gripper_stop() == gl.Result.OK
        assert svc.get_mode() == gl.Mode.STANDBY
        assert svc.get_cond() in (gl.Condition.CLOSED, gl.Condition.OPEN,
                                  gl.Condition.INTERRUPTED)
        out.samples.wait_last(lambda data: data[6] == 0.0, 2.0, "a still gripper")
        expected = (float(svc.get_mode()), float(svc.get_cond()))
        status.samples.wait_last(lambda data: tuple(data[:2]) == expected, 2.0,
                                 "GripperStatus agreeing with get_mode/get_cond")
        assert wrapper.state() == RTC.ACTIVE_STATE
    finally:
        for conn, _ in clients:
            conn.close()
        out.close()
        status.close()
        assert wrapper.deactivate() == RTC.RTC_OK and unit.deactivate() == RTC.RTC_OK
        wrapper.port("ThPos").disconnect(ids[0])
        wrapper.port("JointGripVel").disconnect(ids[1])
    assert wrapper.connector_count("ComRHHandWrap") == baseline
