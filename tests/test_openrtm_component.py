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
"""
import os
import re
import signal
import subprocess
import time

import pytest

import rtsupport
import test_client as client_tests
import test_component_e2e as e2e
from rh_client import codes
from rh_client import rtc as rtclib
from rh_client import system as rhsystem
from test_openrtm_interop import env_for

WRAPPER, UNIT, RMRC = rhsystem.WRAPPER, rhsystem.UNIT, rhsystem.RMRC
EXIT = client_tests.EXIT
OPENRTM_PYTHON = os.environ.get("RH_OPENRTM_PYTHON") or "/opt/openrtm-venv/bin/python"
COMPONENT = os.path.join(rtsupport.REPO, "RH_HandCtrlWrapper.py")
COMPONENT_CONF = os.path.join(rtsupport.REPO, "RH_HandCtrlWrapper.conf")
TYPE_PREFIX = "RH_HandCtrlWrapper"


def _openrtm_problem():
    """Why the OpenRTM interpreter cannot run the component (None: it can)."""
    if not os.path.exists(OPENRTM_PYTHON):
        return "no %s (set RH_OPENRTM_PYTHON to an interpreter with OpenRTM_aist)" % OPENRTM_PYTHON
    try:
        result = subprocess.run(
            [OPENRTM_PYTHON, "-c", "import OpenRTM_aist, rtmlite.runtime as r, RH_HandCtrlWrapper;"
             "assert r.NAME == 'openrtm', r.NAME"],
            capture_output=True, text=True, timeout=60, cwd=rtsupport.REPO,
            env=env_for("openrtm"))
    except (OSError, subprocess.TimeoutExpired) as err:
        return "%s does not run: %s" % (OPENRTM_PYTHON, err)
    if result.returncode:
        return "%s cannot import OpenRTM_aist and RH_HandCtrlWrapper: %s" % (
            OPENRTM_PYTHON, (result.stderr.strip().splitlines() or ["?"])[-1])
    return None


PROBLEM = _openrtm_problem()
pytestmark = [
    pytest.mark.openrtm,
    pytest.mark.skipif(PROBLEM is not None, reason="opt-in test of the component on real "
                       "OpenRTM-aist-Python: %s" % PROBLEM),
]


def _rtcd():
    """OpenRTM's rtcd beside the interpreter (2.x, else 1.x), or None."""
    for name in ("rtcd2_python", "rtcd_python"):
        path = os.path.join(os.path.dirname(OPENRTM_PYTHON), name)
        if os.path.exists(path):
            return path
    return None


RTCD = _rtcd()
LAUNCHERS = {
    # main() registers and creates the component: no preload / precreate keys
    "standalone": ([OPENRTM_PYTHON, COMPONENT], []),
    "rtcd2": ([RTCD], ["manager.modules.load_path: %s" % rtsupport.REPO,
                       "manager.modules.preload: RH_HandCtrlWrapper.py",
                       "manager.components.precreate: RH_HandCtrlWrapper"]),
}


def wrapper_conf(tmp_path, naming, extra):
    """The wrapper's rtc.conf. It is named rtc.conf and the process starts in its directory:
    at interpreter exit OpenRTM-aist-Python 2.1.0 makes a new default Manager (a
    CorbaPort provider holder's __del__ calls Manager.instance()), which reads ./rtc.conf;
    so that one also stays on 127.0.0.1."""
    lines = ["corba.nameservers: %s" % naming, "corba.endpoints: 127.0.0.1:",
             "naming.formats: %h.host_cxt/%n.rtc", "logger.enable: YES",
             "logger.file_name: stdout", "logger.log_level: INFO",
             "exec_cxt.periodic.rate: 1000", "manager.shutdown_auto: NO",
             "Manipulator.RH_HandCtrlWrapper.config_file: %s" % COMPONENT_CONF]
    lines += ["Manipulator.RH_HandCtrlWrapper.conf.default.%s: %s" % item
              for item in sorted(rhsystem.TOLERANT[WRAPPER].items())]
    directory = tmp_path / "openrtm"
    directory.mkdir()
    (directory / "rtc.conf").write_text("\n".join(lines + extra) + "\n")
    return str(directory)


class Mixed:
    """RH_HandCtrlWrapper on OpenRTM + RHUnitSim and RMRCStandIn on rtmlite (``sim``, a
    rh_client System, whose ``naming``/``path_of`` the e2e helpers use)."""

    def __init__(self, sim, wrapper, launcher):
        self.sim, self.wrapper, self.launcher = sim, wrapper, launcher
        self.naming = sim.naming

    def path_of(self, instance):
        return self.sim.path_of(instance)

    def wire(self):
        for src, sport, dst, dport in rhsystem.LINKS:
            rtsupport.rtshell("rtcon", "%s:%s" % (self.path_of(src), sport),
                              "%s:%s" % (self.path_of(dst), dport))

    def activate(self, *instances):
        rtsupport.rtshell("rtact", *[self.path_of(i) for i in instances or (WRAPPER, UNIT, RMRC)])


def start_mixed(naming_service, tmp_path, processes, launcher="standalone", pattern="zero",
                overrides=None):
    """Start, register and wire the mixed system (not activated)."""
    argv, extra = LAUNCHERS[launcher]
    if argv[0] is None:
        pytest.skip("no rtcd2_python / rtcd_python beside %s" % OPENRTM_PYTHON)
    cwd = wrapper_conf(tmp_path, naming_service.address, extra)
    wrapper = processes.start(argv + ["-f", os.path.join(cwd, "rtc.conf")], cwd=cwd,
                              env=env_for("openrtm"), name="wrapper-openrtm")
    group = [m for m in rhsystem.members(object_width=e2e.OBJECT, pattern=pattern,
                                         overrides=overrides) if m.instance != WRAPPER]
    # their configuration as inline rtc.conf keys (rtmlite reads OpenRTM's)
    extra_conf = {m.instance: {"%s.%s.conf.default.%s" % (m.category, m.type_name, k): v
                               for k, v in m.config.items()} for m in group}
    sim = rhsystem.System(workdir=str(tmp_path / "sim"), naming=naming_service.address,
                          start_naming=False, group=group, extra_conf=extra_conf,
                          naming_format="%h.host_cxt/%n.rtc")
    system = Mixed(sim, wrapper, launcher)
    try:
        sim.launch()
        sim.wait_registered()
        rtsupport.wait_until(
            lambda: not wrapper.alive() or rtsupport.rtshell(
                "rtcat", "/%s/%s.host_cxt/%s.rtc" % (naming_service.address, os.uname().nodename,
                                                    WRAPPER), check=False).returncode == 0,
            30, interval=0.3, what="RH_HandCtrlWrapper0 on OpenRTM registered")
        assert wrapper.alive(), wrapper.output()
        system.wire()
    except BaseException:
        sim.stop()
        raise
    return system


def stop_mixed(system):
    """rtexit the OpenRTM wrapper (its process ends by itself, checked), then the rest."""
    try:
        if system.wrapper.alive():
            rtsupport.rtshell("rtdeact", system.path_of(WRAPPER), check=False)
            rtsupport.rtshell("rtexit", system.path_of(WRAPPER), check=False)
            system.wrapper.popen.wait(20)
    finally:
        system.sim.stop()


@pytest.fixture(scope="module")
def orb():
    return rtclib.get_orb()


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


# ---- the tests -------------------------------------------------------------------------

@pytest.mark.parametrize("mixed", [{"launcher": "standalone"}, {"launcher": "rtcd2"}],
                         indirect=True, ids=["standalone", "rtcd2"])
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
    assert client_tests.connectors(orb, mixed.naming, "ComRHHandWrap") == []   # released
    log = mixed.wrapper.output()
    if mixed.launcher == "standalone":
        # main() sets up Python logging; under rtcd2_python nobody does, so the
        # component's INFO lines are not shown there (warnings and errors reach stderr)
        assert "activated: jointnum 6, lengths in m" in log
    assert "execution cycle failed" not in log and "Traceback" not in log, log


def test_grasp_timing_and_status_as_on_rtmlite(orb, mixed):
    """The e2e test of the all-rtmlite system, unchanged, against the mixed one."""
    mixed.activate()
    e2e.test_close_grasps_the_object_and_open_completes(orb, mixed)


@pytest.mark.parametrize("mixed", [{"launcher": "standalone"}, {"launcher": "rtcd2"}],
                         indirect=True, ids=["standalone", "rtcd2"])
def test_rtconf_grip_vel_changes_the_speed_and_a_bad_value_is_refused(orb, mixed):
    mixed.activate()
    path = mixed.path_of(WRAPPER)
    gripper = e2e.service(orb, mixed)
    try:
        before = e2e.closing_speed(orb, mixed, gripper)
        assert gripper.call("gripper_open") == codes.Result.OK
        e2e.wait_standby(gripper)
        rtsupport.rtshell("rtconf", path, "set", "grip_vel", "0.02")
        assert "0.02" in rtsupport.rtshell("rtconf", path, "get", "grip_vel").stdout
        after = e2e.closing_speed(orb, mixed, gripper)
        assert gripper.call("gripper_open") == codes.Result.OK
        e2e.wait_standby(gripper)
        # OpenRTM stores any string (rtconf exits 0, and reads it back); the component
        # refuses it at its apply point, logs it, and keeps 0.02
        refused = rtsupport.rtshell("rtconf", path, "set", "grip_vel", "fast", check=False)
        assert refused.returncode == 0, refused.stdout + refused.stderr
        assert "fast" in rtsupport.rtshell("rtconf", path, "get", "grip_vel").stdout
        rtsupport.wait_until(lambda: "configuration refused, grip_vel=0.02 stays in force: "
                             "grip_vel: 'fast' refused" in mixed.wrapper.output(),
                             what="the refusal in the log")
        # so is a speed over the unit's limit (issue 10: 1e308 made a close jump)
        rtsupport.rtshell("rtconf", path, "set", "grip_vel", "1e308")
        rtsupport.wait_until(lambda: "configuration refused, grip_vel=0.02 stays in force: "
                             "grip_vel: 1e+308 m/s is above the gripper speed limit of "
                             "0.05 m/s" in mixed.wrapper.output(),
                             what="the refusal of 1e308 in the log")
        still = e2e.closing_speed(orb, mixed, gripper)
    finally:
        gripper.close()
    assert before == pytest.approx(0.01, rel=0.05)
    assert after == pytest.approx(0.02, rel=0.05)
    assert still == pytest.approx(0.02, rel=0.05)


@pytest.mark.parametrize("mixed", [{"pattern": "constant", "overrides": {
    RMRC: {"velocity": "0.02"}}}], indirect=True)
def test_rtdeact_leaves_zero_velocity_on_the_wire(orb, mixed):
    """The e2e test, unchanged: one all-zero JointGripVel, nothing after, the final
    GripperStatus, and the provider gone (rh-gripper: not active)."""
    mixed.activate()
    e2e.test_deactivation_leaves_zero_velocity_on_the_wire(orb, mixed)
    assert "deactivated: gripper stopped, zero velocity sent" in mixed.wrapper.output()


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

