"""The installed product, as a new user gets it, step by step: a wheel
built by ``pip wheel . --no-deps`` from a copy of the tree as git sees it (no rh_idl/, no
build/), installed into a fresh venv with no checkout on its path, ``rh-handctrlwrapper
--init DIR``, then from ``/`` ``rtmlite-rtcd -f DIR/rtc.conf`` and ``rh-handctrlwrapper -f
DIR/rtc.conf``: each registers the component in a naming service of the test's own, and
rtact activates it. Opt-in: upstream OpenRTM-aist-Python's rtcd2_python, run in DIR and
from ``/``, runs the installed component (skipped when ``/opt/openrtm-venv`` or ``$RH_OPENRTM_PYTHON``
cannot import OpenRTM_aist).

The venv's third-party dependencies are those of the test's own environment, the same
versions: a folder of links to exactly the distributions the wheel requires (and theirs),
named by a .pth file, so the wheel is installed alone (``--no-deps --no-index``) and
nothing of the checkout, nor the project's own editable install, is reachable.
"""
import functools
import os
import re
import shutil
import subprocess
import sys
import time
from importlib import metadata

import pytest

import rtsupport
from openrtm_mixed import OPENRTM_PYTHON, RTCD

INSTANCE = "RH_HandCtrlWrapper0"
HOST_CONTEXT = os.uname().nodename + ".host_cxt"     # rtc.conf's %h.host_cxt/%n.rtc
_REQUIREMENT = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)")


def _run(argv, timeout=300, **kwargs):
    result = subprocess.run([str(a) for a in argv], capture_output=True, text=True,
                            timeout=timeout, **kwargs)
    assert result.returncode == 0, "%s failed (%d):\n%s%s" % (
        " ".join(map(str, argv)), result.returncode, result.stdout, result.stderr)
    return result


def _tree_copy(target):
    """The files git tracks or would track (untracked but not ignored), copied: a clean
    clone of the working tree."""
    listed = _run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                  cwd=rtsupport.REPO).stdout
    for name in filter(None, listed.split("\0")):
        source = os.path.join(rtsupport.REPO, name)
        if os.path.isfile(source):
            os.makedirs(os.path.dirname(os.path.join(target, name)), exist_ok=True)
            shutil.copy2(source, os.path.join(target, name))
    return target


def _dependencies(name="rh-handctrlwrapper"):
    """The installed distributions ``name`` requires, and theirs (extras left out)."""
    seen, todo = {}, [name]
    while todo:
        for requirement in metadata.requires(todo.pop()) or []:
            if ";" in requirement and "extra" in requirement.split(";", 1)[1]:
                continue
            dep = _REQUIREMENT.match(requirement).group(1)
            key = dep.lower().replace("_", "-")
            if key not in seen:
                seen[key] = metadata.distribution(dep)
                todo.append(dep)
    return list(seen.values())


def _link_dependencies(target):
    """Links in ``target`` to the top-level files and folders of each dependency (its
    packages, modules, extension libraries and .dist-info)."""
    os.makedirs(target)
    for dist in _dependencies():
        site = str(dist.locate_file(""))
        for entry in {str(f).split("/")[0] for f in dist.files or []}:
            source = os.path.join(site, entry)
            if entry != ".." and os.path.exists(source) and \
                    not os.path.exists(os.path.join(target, entry)):
                os.symlink(source, os.path.join(target, entry))
    return target


def _site_packages(venv):
    return os.path.join(venv, "lib", "python%d.%d" % sys.version_info[:2], "site-packages")


def _clean_env(venv, **extra):
    """A user's shell: the venv's bin first, no PYTHONPATH, a loopback rtshell ORB."""
    env = {key: value for key, value in os.environ.items()
           if key not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME", "RH_RTM_RUNTIME")}
    env["PATH"] = os.path.join(venv, "bin") + os.pathsep + env.get("PATH", "")
    env["PYTHONUNBUFFERED"] = "1"
    env["RTCTREE_ORB_ARGS"] = "-ORBendPoint;giop:tcp:127.0.0.1:"
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv, DIR, timings): the wheel built, installed, and ``--init DIR`` run."""
    base = tmp_path_factory.mktemp("wheel")
    timings = {}
    source = _tree_copy(str(base / "src"))
    started = time.monotonic()
    _run([sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "-q", "-w", base / "dist"],
         cwd=source)
    timings["pip wheel"] = time.monotonic() - started
    wheels = os.listdir(base / "dist")
    assert len(wheels) == 1 and wheels[0].endswith("-py3-none-any.whl"), wheels
    venv = str(base / "venv")
    started = time.monotonic()
    _run([sys.executable, "-m", "venv", "--without-pip", venv])
    deps = _link_dependencies(str(base / "deps"))
    with open(os.path.join(_site_packages(venv), "third_party_deps.pth"), "w") as pth:
        pth.write(deps + "\n")
    _run([sys.executable, "-m", "pip", "--python", os.path.join(venv, "bin", "python"),
          "install", "-q", "--no-deps", "--no-index", base / "dist" / wheels[0]])
    timings["venv + install"] = time.monotonic() - started
    python = os.path.join(venv, "bin", "python")
    where = _run([python, "-c", "import RH_HandCtrlWrapper, rh_idl; "
                  "print(RH_HandCtrlWrapper.__file__); print(rh_idl.__file__)"],
                 cwd="/", env=_clean_env(venv)).stdout.split()
    assert all(path.startswith(_site_packages(venv)) for path in where), where
    directory = str(base / "component")
    init = _run([os.path.join(venv, "bin", "rh-handctrlwrapper"), "--init", directory],
                cwd="/", env=_clean_env(venv))
    yield venv, directory, init.stdout, timings
    print("timings: %s" % ", ".join("%s %.1f s" % item for item in timings.items()))


def test_init_writes_the_component_directory(installed):
    venv, directory, output, _ = installed
    names = ["rtc.conf", "RH_HandCtrlWrapper.conf", "RTC.xml", "idl/ComToolCtrl.idl"]
    for name in names:
        assert "wrote %s" % os.path.join(directory, name) in output
    assert "rtmlite-rtcd -f %s" % os.path.join(directory, "rtc.conf") in output
    for name in ("RH_HandCtrlWrapper.conf", "RTC.xml"):
        with open(os.path.join(rtsupport.REPO, name), encoding="utf-8") as committed, \
                open(os.path.join(directory, name), encoding="utf-8") as written:
            assert written.read() == committed.read()
    with open(os.path.join(directory, "rtc.conf"), encoding="utf-8") as f:
        conf = dict(line.split(": ", 1) for line in f.read().splitlines()
                    if line and not line.startswith("#"))
    assert conf["manager.modules.load_path"] == _site_packages(venv)
    assert conf["manager.modules.Python.load_paths"] == _site_packages(venv)
    assert conf["Manipulator.RH_HandCtrlWrapper.config_file"] == \
        os.path.join(directory, "RH_HandCtrlWrapper.conf")
    again = subprocess.run([os.path.join(venv, "bin", "rh-handctrlwrapper"), "--init",
                            directory], capture_output=True, text=True, cwd="/",
                           env=_clean_env(venv), timeout=60)
    assert again.returncode == 1 and "nothing written (--force replaces them)" in again.stderr
    assert "wrote" not in again.stdout


def test_every_console_script_of_the_wheel_runs_from_it(installed):
    """Each command's --help (rtmlite-rtcd: a bad option, which its manager refuses with 2)
    runs from the venv alone: nothing it imports is missing from the wheel."""
    venv = installed[0]
    dist = next(metadata.distributions(name="rh-handctrlwrapper",
                                       path=[_site_packages(venv)]))
    scripts = [ep.name for ep in dist.entry_points if ep.group == "console_scripts"]
    assert "rh-handctrlwrapper" in scripts and "rtmlite-rtcd" in scripts
    for name in scripts:
        argv = [os.path.join(venv, "bin", name), "-Z" if name == "rtmlite-rtcd" else "--help"]
        result = subprocess.run(argv, capture_output=True, text=True, cwd="/", timeout=60,
                                env=_clean_env(venv))
        assert result.returncode == (2 if name == "rtmlite-rtcd" else 0), \
            (name, result.stdout, result.stderr)
        assert "Traceback" not in result.stderr, (name, result.stderr)


def _active(naming, path, timeout=30.0):
    """Wait until the component is bound at ``path``, rtact it, and wait until ACTIVE."""
    from rtctree.rtc import RTC

    from rh_client.naming import Naming
    from rh_client.orb import get_orb

    names = Naming(get_orb(), naming)

    def bound():
        obj = names.resolve(path)
        try:
            return obj is not None and obj._narrow(RTC.RTObject)
        except Exception:          # a stale binding of an earlier run
            return None
    rtc = rtsupport.wait_until(bound, timeout, interval=0.1, what="%s registered" % path)
    rtsupport.rtshell("rtact", "/%s/%s" % (naming, path))
    context = rtc.get_owned_contexts()[0]
    rtsupport.wait_until(lambda: context.get_component_state(rtc) == RTC.ACTIVE_STATE, 10,
                         what="%s active" % path)
    return rtc


def _serve(processes, argv, naming, env, cwd):
    proc = processes.start(argv + ["-o", "corba.nameservers:" + naming], env=env, cwd=cwd,
                           name=os.path.basename(argv[0]))
    try:
        rtc = _active(naming, "%s/%s.rtc" % (HOST_CONTEXT, INSTANCE))
    except Exception:
        print(proc.output())
        raise
    assert proc.alive(), proc.output()
    return proc, rtc


@pytest.mark.parametrize("command", ["rtmlite-rtcd", "rh-handctrlwrapper"])
def test_the_installed_component_runs_from_the_root_directory(installed, command,
                                                              fresh_naming_service, processes):
    venv, directory, _, _ = installed
    naming = fresh_naming_service.address
    started = time.monotonic()
    proc, rtc = _serve(processes, [os.path.join(venv, "bin", command), "-f",
                                   os.path.join(directory, "rtc.conf")],
                       naming, _clean_env(venv), "/")
    print("%s: registered and active after %.1f s" % (command, time.monotonic() - started))
    assert {p.get_port_profile().name.split(".", 1)[1] for p in rtc.get_ports()} >= \
        {"JointVel", "ThPos", "Th", "JointGripVel", "ComRHHandWrap"}
    assert "component configuration file %s loaded" % os.path.join(
        directory, "RH_HandCtrlWrapper.conf") in proc.output()
    proc.stop()


@functools.cache
def _openrtm_paths():
    """sys.path entries of OpenRTM-aist-Python's interpreter under OpenRTM_aist's own
    folder (its source tree: OpenRTM_aist, RTM_IDL, utils), or a reason it has none."""
    if not os.path.exists(OPENRTM_PYTHON):
        return "no %s (set RH_OPENRTM_PYTHON to an interpreter with OpenRTM_aist)" % OPENRTM_PYTHON
    result = subprocess.run(
        [OPENRTM_PYTHON, "-c", "import os, sys, OpenRTM_aist; root = os.path.dirname("
         "os.path.dirname(OpenRTM_aist.__file__)); print(os.pathsep.join(p for p in sys.path"
         " if p.startswith(root)))"], capture_output=True, text=True, timeout=60, cwd="/")
    if result.returncode:
        return "%s cannot import OpenRTM_aist: %s" % (
            OPENRTM_PYTHON, (result.stderr.strip().splitlines() or ["?"])[-1])
    return result.stdout.strip().split(os.pathsep)


@pytest.mark.openrtm
@pytest.mark.parametrize("where", ["DIR", "/"])
def test_upstream_rtcd_runs_the_installed_component(installed, where, fresh_naming_service,
                                                    processes):
    """rtcd2_python -f rtc.conf in DIR (as an OpenRTM user runs it), and -f DIR/rtc.conf from /: the
    module is found directly in manager.modules.Python.load_paths, before OpenRTM would
    walk the working directory."""
    paths = _openrtm_paths()
    if isinstance(paths, str) or not RTCD:
        pytest.skip("opt-in test of upstream OpenRTM-aist-Python's rtcd: %s" % (
            paths if isinstance(paths, str) else "no rtcd2_python beside " + OPENRTM_PYTHON))
    venv, directory, _, _ = installed
    with open(os.path.join(_site_packages(venv), "openrtm_aist.pth"), "w") as pth:
        pth.write("\n".join(paths) + "\n")     # OpenRTM installed in the user's venv
    naming = fresh_naming_service.address
    python = os.path.join(venv, "bin", "python")
    env = _clean_env(venv)
    started = time.monotonic()
    conf, cwd = ("rtc.conf", directory) if where == "DIR" else \
        (os.path.join(directory, "rtc.conf"), "/")
    proc, rtc = _serve(processes, [python, RTCD, "-f", conf], naming, env, cwd)
    print("rtcd2_python in %s: registered and active after %.1f s"
          % (where, time.monotonic() - started))
    assert "ComRHHandWrap" in {p.get_port_profile().name.split(".", 1)[1]
                               for p in rtc.get_ports()}
    rtsupport.rtshell("rtexit", "/%s/%s/%s.rtc" % (naming, HOST_CONTEXT, INSTANCE),
                      check=False)
    proc.wait(20)
