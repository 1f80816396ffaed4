"""The wrapper on real OpenRTM-aist-Python in a mixed system, for the opt-in tests.

OpenRTM is not installed in the project venv (CI never has it): the component runs under
another interpreter, ``$RH_OPENRTM_PYTHON`` or ``/opt/openrtm-venv/bin/python``, which must
import OpenRTM_aist and this project (e.g. ``pip install -e .`` there); ``problem()`` says
why it cannot, for the skip. The simulated RH unit and the RMRC stand-in run on the
project's runtime (``python -m rtmlite.rtcd``), all bound as ``%h.host_cxt/%n.rtc`` in one
omniNames on loopback, wired with rtshell (``rtcon``). ``env_for``: a child process's
environment on either runtime.
"""
import functools
import os
import subprocess

import pytest

import rtsupport
from rh_lab import rtcconf, system as rhsystem
from system_probes import OBJECT, RMRC, UNIT, WRAPPER

OPENRTM_PYTHON = os.environ.get("RH_OPENRTM_PYTHON") or "/opt/openrtm-venv/bin/python"
COMPONENT = os.path.join(rtsupport.REPO, "RH_HandCtrlWrapper.py")
COMPONENT_CONF = os.path.join(rtsupport.REPO, "RH_HandCtrlWrapper.conf")


@functools.cache
def problem():
    """Why the OpenRTM interpreter cannot run the component (None: it can); asked once."""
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


@functools.cache
def openrtm_version():
    """The version of OpenRTM-aist-Python under the OpenRTM interpreter, e.g. (2, 1, 0)."""
    result = subprocess.run([OPENRTM_PYTHON, "-c", "from OpenRTM_aist import version;"
                             "print(version.openrtm_version)"], capture_output=True, text=True,
                            timeout=60, check=True, env=env_for("openrtm"))
    return tuple(int(part) for part in result.stdout.strip().split("."))


def opt_in_marks():
    """The marks of an opt-in test module (its ``pytestmark``): ``openrtm``, and skipped
    with :func:`problem`'s reason when the OpenRTM interpreter cannot run the component."""
    return [pytest.mark.openrtm,
            pytest.mark.skipif(problem() is not None, reason="opt-in test of the component "
                               "on real OpenRTM-aist-Python: %s" % problem())]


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
    "standalone": ([OPENRTM_PYTHON, COMPONENT], {}),
    "rtcd2": ([RTCD], rtcconf.component_keys(COMPONENT, "RH_HandCtrlWrapper", "Manipulator")),
}


def env_for(runtime):
    """OpenRTM brings its own RTC stubs: keep rtctree's top-level copy off its path."""
    env = rtsupport.child_env(RH_RTM_RUNTIME=runtime)
    if runtime == "openrtm":
        env["PYTHONPATH"] = os.pathsep.join(p for p in env["PYTHONPATH"].split(os.pathsep)
                                            if p != rtsupport.RTCTREE_STUBS)
    return env


def wrapper_conf(tmp_path, naming, extra):
    """The wrapper's rtc.conf. It is named rtc.conf and the process starts in its directory:
    at interpreter exit OpenRTM-aist-Python 2.1.0 makes a new default Manager (a
    CorbaPort provider holder's __del__ calls Manager.instance()), which reads ./rtc.conf;
    so that one also stays on 127.0.0.1. Its ORB arguments are the committed rtc.conf's:
    OpenRTM 1.2's default has no call timeout, so a call to a stopped peer would never
    return."""
    keys = rtcconf.loopback_keys(naming, "%h.host_cxt/%n.rtc")
    keys["corba.args"] = rtcconf.read(os.path.join(rtsupport.REPO, "rtc.conf"))["corba.args"]
    keys.update({"manager.shutdown_auto": "NO",
                 "Manipulator.RH_HandCtrlWrapper.config_file": COMPONENT_CONF})
    keys.update(("Manipulator.RH_HandCtrlWrapper.conf.default.%s" % name, value)
                for name, value in sorted(rhsystem.TOLERANT[WRAPPER].items()))
    directory = tmp_path / "openrtm"
    directory.mkdir()
    rtcconf.write(directory / "rtc.conf", keys, extra)
    return str(directory)


class Mixed:
    """RH_HandCtrlWrapper on OpenRTM + RHUnitSim and RMRCStandIn on rtmlite (``sim``, a
    rh_client System): ``naming``, ``path_of`` and ``children`` as a System's, for the
    scenarios every runtime runs."""

    def __init__(self, sim, wrapper, launcher):
        self.sim, self.wrapper, self.launcher = sim, wrapper, launcher
        self.naming = sim.naming

    @property
    def children(self):
        """Each component's process (its ``output()``), by instance name."""
        return dict(self.sim.children, **{WRAPPER: self.wrapper})

    def path_of(self, instance):
        return self.sim.path_of(instance)

    def wire(self):
        for src, sport, dst, dport in rhsystem.LINKS:
            rtsupport.rtshell("rtcon", "%s:%s" % (self.path_of(src), sport),
                              "%s:%s" % (self.path_of(dst), dport))

    def activate(self, *instances):
        rtsupport.rtshell("rtact", *[self.path_of(i) for i in instances or (WRAPPER, UNIT, RMRC)])


def start_mixed(naming_service, tmp_path, processes, launcher="standalone", pattern="zero",
                overrides=None, clients=()):
    """Start, register and wire the mixed system (not activated); ``clients``: more
    rtmlite members (rh_lab Members), started beside the unit and RMRC, not wired."""
    argv, extra = LAUNCHERS[launcher]
    if argv[0] is None:
        pytest.skip("no rtcd2_python / rtcd_python beside %s" % OPENRTM_PYTHON)
    cwd = wrapper_conf(tmp_path, naming_service.address, extra)
    wrapper = processes.start(argv + ["-f", os.path.join(cwd, "rtc.conf")], cwd=cwd,
                              env=env_for("openrtm"), name="wrapper-openrtm")
    group = [m for m in rhsystem.members(object_width=OBJECT, pattern=pattern,
                                         overrides=overrides) if m.instance != WRAPPER]
    group += list(clients)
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
