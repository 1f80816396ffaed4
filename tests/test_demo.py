"""The main job: ``rh-demo`` (make demo) end to end as a user runs it, and its clean
shutdown on Ctrl-C."""
import csv
import os
import re
import signal
import subprocess
import time

import pytest

import rtsupport

DEMO = os.path.join(rtsupport.BIN, "rh-demo")


def demo(out, naming):
    return subprocess.Popen([DEMO, "--out", str(out), "--naming", naming],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=rtsupport.child_env(), cwd=rtsupport.REPO)


def gone(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def started_pids(output):
    return [int(pid) for pid in re.findall(r"\(pid (\d+)\)", output)]


@pytest.mark.timeout(180)   # past the demo's own deadline below (120 s), which says more
def test_demo_closes_on_the_object_opens_and_cleans_up(tmp_path):
    naming = "127.0.0.1:%d" % rtsupport.free_port()      # nothing there: it starts omniNames
    start = time.monotonic()
    proc = demo(tmp_path, naming)
    output, _ = proc.communicate(timeout=120)
    elapsed = time.monotonic() - start
    assert proc.returncode == 0, output
    assert elapsed < 60
    assert "started omniNames" in output and "rtresurrect" in output and "rtstart" in output
    assert re.search(r"close: 4\.\d\d s, ended CLOSED \(OBJECT_GRASPED\) at 30\.0 mm, "
                     r"holding 30\.0 mm", output), output
    assert re.search(r"open: 3\.\d\d s, ended OPEN \(COMPLETED\)", output), output
    assert re.search(r"STANDBY +CLOSED +30\.0 +OBJECT_GRASPED", output)   # the timeline
    pids = started_pids(output)
    assert len(pids) == 4 and all(gone(pid) for pid in pids)   # omniNames + 3 components
    with open(tmp_path / "run.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    widths = [float(r["width_m"]) for r in rows if r["width_m"]]
    velocities = [float(r["gripper_velocity_m_s"]) for r in rows if r["gripper_velocity_m_s"]]
    assert widths[0] == 0.07 and min(widths) == 0.03 and widths[-1] > 0.069
    assert min(velocities) == -0.01 and max(velocities) == 0.01
    assert [int(r["reason"]) for r in rows if r["reason"]][-1] == 1          # completed
    with open(tmp_path / "run.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_ctrl_c_stops_everything_it_started(tmp_path):
    naming = "127.0.0.1:%d" % rtsupport.free_port()
    proc = demo(tmp_path, naming)
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if "recording" in line:
            break
    proc.send_signal(signal.SIGINT)
    rest, _ = proc.communicate(timeout=60)
    output = "".join(lines) + rest
    assert proc.returncode == 130, output
    pids = started_pids(output)
    assert len(pids) == 4
    rtsupport.wait_until(lambda: all(gone(pid) for pid in pids), 10, what="the processes gone")


def test_committed_rtsprofile_is_the_generated_one():
    from rh_lab import system
    with open(os.path.join(rtsupport.REPO, "docs", "system.xml"), encoding="utf-8") as f:
        assert f.read() == system.profile_xml(), "run: python -m rh_lab.system > docs/system.xml"
