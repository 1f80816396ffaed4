"""Opt-in: RH_HandCtrlWrapper itself on the real OpenRTM-aist-Python, in a mixed system.

The component file runs unchanged on upstream OpenRTM-aist-Python (``RH_RTM_RUNTIME=openrtm``),
started as a user would: ``python RH_HandCtrlWrapper.py -f rtc.conf`` and OpenRTM's own
``rtcd2_python -f rtc.conf`` with ``manager.modules.preload``. The simulated RH unit and the
RMRC stand-in run on the project's runtime (``python -m rtmlite.rtcd``), all bound as
``%h.host_cxt/%n.rtc`` in one omniNames on loopback; rtshell wires (``rtcon``), configures
(``rtconf``) and activates (``rtact``/``rtdeact``); rh-gripper drives the service.

OpenRTM is not installed in the project venv (CI never has it): the component runs under
another interpreter, ``$RH_OPENRTM_PYTHON`` or ``/opt/openrtm-venv/bin/python``, which must
import OpenRTM_aist and this project (e.g. ``pip install -e .`` there). Skipped otherwise.
The scenarios every runtime must pass (the grasp, rtdeact) are in test_component_e2e.py,
run there on both.
"""
import os
import re
import signal
import subprocess
import time
import warnings

import pytest

import rtsupport
from openrtm_mixed import LAUNCHERS, OPENRTM_PYTHON, env_for, opt_in_marks, start_mixed, stop_mixed
from rh_tools import rh_gripper as gripper_tool
from system_probes import WRAPPER, connectors, grip_vel_speeds

EXIT = gripper_tool.EXIT
TYPE_PREFIX = "RH_HandCtrlWrapper"
pytestmark = opt_in_marks()


@pytest.fixture
def mixed(request, naming_service, tmp_path, processes):
    """The mixed system, wired, not active; parametrize indirectly with start_mixed's
    keyword arguments."""
    system = start_mixed(naming_service, tmp_path, processes, **getattr(request, "param", {}))
    yield system
    stop_mixed(system)


def rh_gripper(system, *args, timeout=60):
    """The installed rh-gripper command, as a user runs it: (exit status, output)."""
    result = subprocess.run([os.path.join(rtsupport.BIN, "rh-gripper"), "--naming", system.naming]
                            + list(args), capture_output=True, text=True, timeout=timeout,
                            env=rtsupport.child_env(), cwd=rtsupport.REPO)
    return result.returncode, result.stdout + result.stderr


# OpenRTM-aist-Python 2.1.0's own race (docs/compatibility.md): its publisher thread is
# still in pushNew when disconnect tears the connector's buffer down under it
PUBLISHER_TEARDOWN = re.compile(
    r'Traceback \(most recent call last\):\n'
    r'  File "[^"\n]*/OpenRTM_aist/PublisherNew\.py", line \d+, in pushNew\n'
    r'    self\._buffer\.advanceRptr\(\)\n'
    r'(?: *\^+\n)?'
    r"AttributeError: 'NoneType' object has no attribute 'advanceRptr'\n")
UPSTREAM_RACE = "OpenRTM-aist-Python's PublisherNew teardown race"


def without_upstream_teardown_race(log):
    """The log with OpenRTM's known publisher teardown traceback taken out; each one taken
    out is reported as a warning (OpenRTM logs it twice, through both of its handlers)."""
    log, found = PUBLISHER_TEARDOWN.subn("", log)
    if found:
        warnings.warn("%s: %d copies of its traceback in the component's log (AttributeError "
                      "'advanceRptr' in PublisherNew.pushNew; docs/compatibility.md)"
                      % (UPSTREAM_RACE, found), UserWarning, stacklevel=2)
    return log


# ---- the tests -------------------------------------------------------------------------

@pytest.mark.parametrize("mixed", [{"launcher": "standalone"}, {"launcher": "rtcd2"}],
                         indirect=True, ids=["standalone", "rtcd2"])
@pytest.mark.filterwarnings("always:%s:UserWarning" % UPSTREAM_RACE)
def test_rh_gripper_grasps_the_object_and_opens(orb, mixed):
    status, output = rh_gripper(mixed, "cond")       # OpenRTM: no provider while INACTIVE
    assert status == EXIT["not_active"] and "not active" in output, output
    mixed.activate()
    status, output = rh_gripper(mixed, "cond")
    assert (status, output.split()[:2]) == (EXIT["ok"], ["1", "OPEN"]), output
    status, output = rh_gripper(mixed, "close", "--wait")
    assert status == EXIT["ok"], output
    assert re.search(r"CLOSED after \d\.\d\d s \(OBJECT_GRASPED, width 0\.03 m, holding an "
                     r"object of 0\.03 m\)", output), output
    status, output = rh_gripper(mixed, "open", "--wait")
    assert status == EXIT["ok"] and re.search(r"OPEN after \d\.\d\d s \(COMPLETED", output), output
    assert connectors(orb, mixed.naming, "ComRHHandWrap") == []   # released
    log = mixed.wrapper.output()
    if mixed.launcher == "standalone":
        # main() sets up Python logging; under rtcd2_python nobody does, so the
        # component's INFO lines are not shown there (warnings and errors reach stderr)
        assert "activated: jointnum 6, lengths in m" in log
    assert "execution cycle failed" not in log, log
    assert "Traceback" not in without_upstream_teardown_race(log), log


@pytest.mark.parametrize("mixed", [{"launcher": "standalone"}, {"launcher": "rtcd2"}],
                         indirect=True, ids=["standalone", "rtcd2"])
def test_rtconf_grip_vel_changes_the_speed_and_a_bad_value_is_refused(orb, mixed):
    mixed.activate()

    def refuse(path):
        # OpenRTM stores any string (rtconf exits 0, and reads it back); the component
        # refuses it at its apply point, logs it, and keeps 0.02
        refused = rtsupport.rtshell("rtconf", path, "set", "grip_vel", "fast", check=False)
        assert refused.returncode == 0, refused.stdout + refused.stderr
        assert "fast" in rtsupport.rtshell("rtconf", path, "get", "grip_vel").stdout
        rtsupport.wait_until(lambda: "configuration refused, grip_vel=0.02 stays in force: "
                             "grip_vel: 'fast' refused" in mixed.wrapper.output(),
                             what="the refusal in the log")
        # so is a speed over the unit's limit (1e308 would make a close jump)
        rtsupport.rtshell("rtconf", path, "set", "grip_vel", "1e308")
        rtsupport.wait_until(lambda: "configuration refused, grip_vel=0.02 stays in force: "
                             "grip_vel: 1e+308 m/s is above the gripper speed limit of "
                             "0.05 m/s" in mixed.wrapper.output(),
                             what="the refusal of 1e308 in the log")

    before, after, still = grip_vel_speeds(orb, mixed, refuse)
    assert before == pytest.approx(0.01, rel=0.05)
    assert after == pytest.approx(0.02, rel=0.05)
    assert still == pytest.approx(0.02, rel=0.05)


def test_rtexit_ends_the_openrtm_process_and_unbinds_it(mixed):
    path = mixed.path_of(WRAPPER)
    mixed.activate(WRAPPER)
    rtsupport.rtshell("rtexit", path)
    started = time.monotonic()
    mixed.wrapper.popen.wait(20)
    assert time.monotonic() - started < 10
    assert rtsupport.rtshell("rtls", path, check=False).returncode != 0
    # OpenRTM-aist-Python 2.1.0 itself, not the component: at interpreter exit a CorbaPort
    # provider holder's __del__ calls Manager.instance(), which builds a new default Manager
    # and ORB during finalization (Probe.py does the same); now and then (about 1 in 20
    # here) the process then ends in "terminate called without an active exception"
    # (SIGABRT) after everything was unbound
    status = mixed.wrapper.popen.returncode
    assert status == 0 or (status == -signal.SIGABRT and "terminate called without an active "
                           "exception" in mixed.wrapper.output()), (status, mixed.wrapper.output())


@pytest.mark.parametrize("launcher", ["standalone", "rtcd2"])
def test_committed_rtc_conf_makes_one_instance(naming_service, processes, launcher):
    """The committed rtc.conf (preload + precreate) under OpenRTM: rtcd2_python creates the
    component from precreate; standalone, main()'s init proc sees the preloaded factory and
    the precreate entry and creates nothing more: one RH_HandCtrlWrapper0, no ...1."""
    argv = LAUNCHERS[launcher][0]
    if argv[0] is None:
        pytest.skip("no rtcd2_python / rtcd_python beside %s" % OPENRTM_PYTHON)
    proc = processes.start(argv + ["-f", "rtc.conf", "-o", "corba.nameservers:" +
                                   naming_service.address], env=env_for("openrtm"),
                           name="wrapper-openrtm")
    host_cxt = "/%s/%s.host_cxt/" % (naming_service.address, os.uname().nodename)
    path = host_cxt + WRAPPER + ".rtc"
    rtsupport.wait_until(lambda: rtsupport.rtshell("rtls", path, check=False).returncode == 0
                         or not proc.alive(), 30, interval=0.3, what="the component")
    assert proc.alive(), proc.output()
    time.sleep(1.0)            # a second instance would be created right after the first
    listing = rtsupport.rtshell("rtls", host_cxt).stdout.split()
    assert [n for n in listing if n.startswith(TYPE_PREFIX)] == [WRAPPER + ".rtc"], listing
    assert rtsupport.rtshell("rtls", "-l", path).stdout.startswith("Inactive")
    rtsupport.rtshell("rtexit", path)
    proc.popen.wait(20)

