"""Shutdown while peers hang: SIGTERM or SIGINT ends the wrapper with exit
status 0 within 2 s, its zero JointGripVel sent and its name unbound, whichever way it
was started (rtcd, or the component file standalone); and the cause of the abort
("terminate called without an active exception") that such a shutdown risks.

Real processes: the wrapper, RHUnitSim and the RMRC stand-in, each in a process of its
own, wired both ways; both peers stopped with SIGSTOP (sockets open, nothing answers)."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from rtctree.rtc import RTC

import rtsupport
from corba_peer import RMRC, UNIT, WRAPPER, Component, N, Stopped, Tap, link, resolve

WITHIN = 2.0    # s: from the signal to the process's end
SCRIPT = os.path.join(rtsupport.REPO, "RH_HandCtrlWrapper.py")


@pytest.mark.parametrize("started_as,signum", [("rtcd", signal.SIGTERM),
                                               ("standalone", signal.SIGINT)])
def test_a_signal_with_both_peers_hung_ends_the_wrapper_with_0_within_2_s(
        processes, naming, tmp_path, started_as, signum):
    wrapper = Component(processes, tmp_path, naming, WRAPPER,
                        script=SCRIPT if started_as == "standalone" else None)
    unit = Component(processes, tmp_path, naming, UNIT, params={"width": "0.07"})
    rmrc = Component(processes, tmp_path, naming, RMRC)
    link(unit.port("ThPos"), wrapper.port("ThPos"))
    link(wrapper.port("JointGripVel"), unit.port("JointGripVel"))
    link(rmrc.port("JointVel"), wrapper.port("JointVel"))
    link(wrapper.port("Th"), rmrc.port("Th"))
    tap = Tap(wrapper.port("JointGripVel"))
    try:
        for component in (unit, rmrc, wrapper):
            assert component.activate() == RTC.RTC_OK
        tap.samples.wait_last(lambda data: len(data) == N + 1, 5.0, "JointGripVel samples")
        wrapper.mark()
        # Both peers hung, and the wrapper's flush writes to both timed out, so the
        # disconnect notifications to them are in flight (10 s bound) when the signal
        # comes. RMRC first: Th is written only when a ThPos arrives, so the unit must
        # still be sending when RMRC stops answering.
        with Stopped(rmrc):
            wrapper.wait_for(r"port RH_HandCtrlWrapper0.Th: connector \S+ lost")
            with Stopped(unit):
                wrapper.wait_for(r"port RH_HandCtrlWrapper0.JointGripVel: connector \S+ lost")
                wrapper.mark()
                sent = time.monotonic()
                os.kill(wrapper.process.pid, signum)
                status = wrapper.process.wait(10.0)
                took = time.monotonic() - sent
    finally:
        tap.close()
    output = wrapper.output()
    print("\n%s, %s with both peers hung: exit status %s after %.2f s"
          % (started_as, signal.Signals(signum).name, status, took))
    assert "terminate called" not in output and "Traceback" not in output, output
    assert status == 0, output[-3000:]
    assert took <= WITHIN, output[-3000:]
    wrapper.wait_for(r"deactivated: gripper stopped, zero velocity sent")
    after = [data for at, data in tap.samples.rows() if at >= sent]
    assert after and after[-1] == [0.0] * (N + 1), after[-3:]
    assert resolve(naming.address, wrapper.instance) is None     # the name unbound


# ---- the abort's cause ----------------------------------------------------------------------

HUNG_SERVER = """
from omniORB import CORBA
from rtctree.rtc import RTC__POA
orb = CORBA.ORB_init(["hung", "-ORBendPoint", "giop:tcp:127.0.0.1:"], CORBA.ORB_ID)
poa = orb.resolve_initial_references("RootPOA")
poa._get_the_POAManager().activate()
class Port(RTC__POA.PortService):
    pass
print(orb.object_to_string(poa.servant_to_reference(Port())), flush=True)
orb.run()
"""

CLIENT = """
import sys, time
from rtmlite import orb, portbase, rtcd
the_orb = orb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])
peer = the_orb.string_to_object(sys.argv[2])
portbase.set_call_timeout(peer, 1.0)
def probe():
    try:
        peer._non_existent()       # the peer hangs: this returns after 1 s, with TIMEOUT
    except Exception:
        pass
portbase.start_helper(probe, (), "rtmlite-probe-test")
class SlowTeardown:                # finalisation still running when the call returns
    def __del__(self):
        time.sleep(2.0)
import builtins
builtins.slow_teardown = SlowTeardown()
time.sleep(0.2)
if sys.argv[1] == "leave":
    rtcd.leave(0)
sys.exit(0)
"""


@pytest.mark.parametrize("ending", ["interpreter exit", "leave"])
def test_a_thread_still_in_an_omniorb_call_at_interpreter_exit_aborts_the_process(ending):
    """The abort a shutdown with hung peers risks: a Python thread inside an omniORB call
    (a notification to a hung peer, bounded by its call timeout) whose call returns while
    the interpreter finalises is ended by CPython with pthread_exit(); the forced
    unwinding through omniORB's C++ frames meets a noexcept frame and the process aborts
    with "terminate called without an active exception" (SIGABRT). rtcd and the
    standalone component files therefore end the process with rtcd.leave() once the
    manager has shut down: no interpreter teardown, the exit status kept."""
    env = rtsupport.child_env()
    server = subprocess.Popen([sys.executable, "-c", HUNG_SERVER], stdout=subprocess.PIPE,
                              text=True, env=env)
    try:
        ior = server.stdout.readline().strip()
        assert ior.startswith("IOR:")
        os.kill(server.pid, signal.SIGSTOP)
        result = subprocess.run([sys.executable, "-c", textwrap.dedent(CLIENT),
                                 "leave" if ending == "leave" else "exit", ior],
                                env=env, capture_output=True, text=True, timeout=30)
    finally:
        os.kill(server.pid, signal.SIGKILL)
        server.wait()
        server.stdout.close()
    if ending == "leave":
        assert result.returncode == 0, result
        assert "terminate called" not in result.stderr
    else:
        assert result.returncode == -signal.SIGABRT, result
        assert "terminate called without an active exception" in result.stderr, result
