"""rh-gripper against real component processes: finding the component under both of
OpenRTM's naming formats, the service reference through the service port, released
connectors, exit statuses, and ``watch``."""
import io
import os
import re
import signal
import subprocess
import sys
import threading

import pytest

import rtsupport
from rh_client import codes
from rh_client.orb import endpoint_for, get_orb
from rh_lab import system as rhsystem
from rh_tools import rh_gripper
from system_probes import connectors

WRAPPER = rhsystem.WRAPPER
EXIT = rh_gripper.EXIT


def gripper(naming, *args, component=WRAPPER):
    """rh-gripper in this process: (exit status, output)."""
    out = io.StringIO()
    status = rh_gripper.main(["--naming", naming, "--component", component] + list(args),
                      orb=get_orb(), out=out)
    return status, out.getvalue()


def gripper_process(naming, *args):
    return subprocess.Popen([sys.executable, "-m", "rh_tools.rh_gripper", "--naming", naming] +
                            list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env=rtsupport.child_env(), cwd=rtsupport.REPO)


@pytest.fixture
def wrapper_only(request, naming_service, tmp_path):
    """RH_HandCtrlWrapper alone, INACTIVE, bound with the naming format given by param."""
    group = [m for m in rhsystem.members() if m.instance == WRAPPER]
    system = rhsystem.System(workdir=str(tmp_path), naming=naming_service.address,
                             start_naming=False, group=group,
                             naming_format=getattr(request, "param", "%n.rtc"))
    system.launch()
    system.wait_registered()
    yield system
    system.stop()


@pytest.fixture
def whole(start_system):
    return start_system(rhsystem.members())


@pytest.mark.parametrize("wrapper_only", ["%n.rtc", "%h.host_cxt/%n.rtc"], indirect=True)
def test_found_under_both_naming_formats_and_not_active_is_told(orb, wrapper_only):
    naming = wrapper_only.naming
    status, _ = gripper(naming, "cond")
    assert status == EXIT["not_active"]
    path = wrapper_only.path_of(WRAPPER)            # /host:port/[host.host_cxt/]Name.rtc
    assert gripper(naming, "mode", component=path)[0] == EXIT["not_active"]
    assert gripper(naming, "mode", component=path.split("/", 2)[2])[0] == EXIT["not_active"]
    proc = gripper_process(naming, "close")
    output, _ = proc.communicate(timeout=30)
    assert proc.returncode == EXIT["not_active"] and "not active" in output
    rtsupport.rtshell("rtact", path)
    status, output = gripper(naming, "cond")
    assert (status, output.split()[:2]) == (EXIT["refused"], ["-1", "UNKNOWN"])
    status, output = gripper(naming, "close")                # no width yet: refused
    assert status == EXIT["refused"] and "2 STATE_UNKNOWN" in output
    assert gripper(naming, "stop") == (EXIT["ok"], "gripper_stop -> 0 OK\n")
    assert connectors(orb, naming, "ComRHHandWrap") == []    # every connector released


def test_not_found_and_usage_statuses(orb, wrapper_only):
    naming = wrapper_only.naming
    assert gripper(naming, "cond", component="NoSuchComponent0")[0] == EXIT["not_found"]
    assert gripper(naming, "--port", "Nope", "cond")[0] == EXIT["not_found"]
    dead = "127.0.0.1:%d" % rtsupport.free_port()
    assert gripper(dead, "cond")[0] == EXIT["not_found"]
    assert rh_gripper.main([], orb=orb, out=io.StringIO()) == EXIT["usage"]
    assert rh_gripper.main(["fly"], orb=orb, out=io.StringIO()) == EXIT["usage"]


def test_wait_reports_the_grasp_and_how_motions_end(orb, whole):
    naming = whole.naming
    status, output = gripper(naming, "close", "--wait", "--timeout", "0.3")
    assert status == EXIT["wait_timeout"] and "still CLOSING" in output
    status, output = gripper(naming, "close", "--wait")
    assert status == EXIT["ok"]
    assert re.search(r"CLOSED after \d\.\d\d s \(OBJECT_GRASPED, width 0\.03 m, holding an "
                     r"object of 0\.03 m\)", output), output
    result = {}
    waiter = threading.Thread(target=lambda: result.update(
        zip(("status", "output"), gripper(naming, "open", "--wait"), strict=True)))
    waiter.start()
    rtsupport.wait_until(lambda: gripper(naming, "mode")[1].startswith("1 OPENING"),
                         what="opening")
    assert gripper(naming, "stop")[0] == EXIT["ok"]
    waiter.join(30)
    assert result["status"] == EXIT["interrupted"] and "INTERRUPTED" in result["output"]
    assert "STOPPED" in result["output"]
    for port in ("ComRHHandWrap", "GripperStatus"):
        assert connectors(orb, naming, port) == []


def test_watch_prints_changes_and_releases_its_connector(orb, whole):
    naming = whole.naming
    watch = gripper_process(naming, "watch")
    try:
        assert watch.stdout.readline().startswith("watching ")
        first = watch.stdout.readline()
        assert re.match(r"\d\d:\d\d:\d\d\.\d{3}  STANDBY  OPEN +width 0\.07 m  held -  "
                        r"reason NONE", first), first
        assert len(connectors(orb, naming, "GripperStatus")) == 1
        assert gripper(naming, "close")[0] == EXIT["ok"]
        assert "CLOSING  MOVING" in watch.stdout.readline()
    finally:
        watch.send_signal(signal.SIGTERM)
        watch.communicate(timeout=20)
    assert watch.returncode == EXIT["ok"]
    assert connectors(orb, naming, "GripperStatus") == []


def test_a_killed_watcher_is_dropped_by_the_component(orb, whole):
    naming = whole.naming
    watch = gripper_process(naming, "watch")
    assert watch.stdout.readline().startswith("watching ")
    assert watch.stdout.readline()
    os.kill(watch.pid, signal.SIGKILL)
    watch.communicate(timeout=10)
    rtsupport.wait_until(lambda: connectors(orb, naming, "GripperStatus") == [], 10,
                         what="the component dropping the dead connector")


def test_reference_example_gets_the_reference_through_the_service_port(orb, whole):
    with open(os.path.join(rtsupport.REPO, "docs", "reference.md"), encoding="utf-8") as f:
        readme = f.read()
    example = readme.split("<!-- example: omniORBpy -->", 1)[1].split("```python", 1)[1]
    example = example.split("```", 1)[0]
    calls = [line for line in example.strip().splitlines()
             if not line.startswith(("import ", "from "))]
    assert len(calls) <= 10                                  # "in ten lines of omniORBpy"
    result = subprocess.run([sys.executable, "-c", example, whole.naming], capture_output=True,
                            text=True, env=rtsupport.child_env(), timeout=30)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [str(int(codes.Condition.OPEN))]
    assert connectors(orb, whole.naming, "ComRHHandWrap") == []


def test_watch_gives_up_after_five_status_periods_at_least_2s():
    assert rh_gripper.silence_limit("10") == 2.0           # 5 periods = 0.5 s: the floor
    assert rh_gripper.silence_limit("1") == 5.0
    assert rh_gripper.silence_limit("") == rh_gripper.MIN_SILENCE  # an older component: no status_rate
    assert rh_gripper.EXIT["no_samples"] == 8


def test_the_default_endpoint_is_loopback_for_a_local_naming_service():
    assert endpoint_for("127.0.0.1:2809") == "127.0.0.1"
    assert endpoint_for("localhost") == "127.0.0.1"
