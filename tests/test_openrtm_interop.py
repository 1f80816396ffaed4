"""Opt-in: the same Probe component on rtmlite and on OpenRTM-aist-Python, talking to each other.

The OpenRTM Probe runs under the OpenRTM interpreter of the other opt-in tests
(openrtm_mixed: ``$RH_OPENRTM_PYTHON`` or ``/opt/openrtm-venv/bin/python``), skipped with
the reason when there is none. Data goes both ways (rtcon out -> in in each direction,
values checked on arrival) and a com_tool_ctrl service call is made each way.
"""
import os
import sys

import pytest

import rtsupport
from openrtm_mixed import OPENRTM_PYTHON, env_for, opt_in_marks
from rh_lab import rtcconf
from rtsupport import rtshell, wait_until

pytestmark = opt_in_marks()

PROBE = os.path.join(rtsupport.REPO, "tests", "components", "Probe.py")
RUNTIMES = ("embedded", "openrtm")
INTERPRETERS = {"embedded": sys.executable, "openrtm": OPENRTM_PYTHON}


def conf_for(tmp_path, service, runtime):
    keys = rtcconf.loopback_keys(service.address, "%s.host_cxt/%%n.rtc" % runtime, rate=50)
    keys["manager.shutdown_auto"] = "NO"
    return rtcconf.write(tmp_path / ("%s.conf" % runtime), keys)


@pytest.fixture
def pair(tmp_path, fresh_naming_service, processes):
    procs, paths = {}, {}
    for runtime in RUNTIMES:
        procs[runtime] = processes.start([INTERPRETERS[runtime], PROBE,
                                          "-f", conf_for(tmp_path, fresh_naming_service, runtime)],
                                         env=env_for(runtime), name=runtime)
        paths[runtime] = "/%s/%s.host_cxt/Probe0.rtc" % (fresh_naming_service.address, runtime)
    for runtime in RUNTIMES:
        wait_until(lambda runtime=runtime: rtshell("rtcat", paths[runtime], check=False).returncode == 0, 30,
                   interval=0.5, what="%s Probe0 registered" % runtime)
    yield procs, paths
    for runtime in RUNTIMES:
        rtshell("rtdeact", paths[runtime], check=False)


def output_has(proc, text):
    return text in proc.output() or not proc.alive()


def connect_both_ways_and_activate(paths, source, target):
    """rtcon source->target from each runtime's Probe to the other's, then rtact both."""
    rtshell("rtcon", paths["embedded"] + ":" + source, paths["openrtm"] + ":" + target)
    rtshell("rtcon", paths["openrtm"] + ":" + source, paths["embedded"] + ":" + target)
    for runtime in RUNTIMES:
        rtshell("rtact", paths[runtime])


def test_data_both_ways(pair):
    procs, paths = pair
    connect_both_ways_and_activate(paths, "out", "in")
    for runtime in RUNTIMES:
        wait_until(lambda runtime=runtime: output_has(procs[runtime], "PROBE Probe0 received ["), 10,
                   what="data arriving at the %s Probe" % runtime)
        line = next(text for text in procs[runtime].output().splitlines()
                    if "PROBE Probe0 received [" in text)
        values = eval(line.split("received ")[1])
        assert len(values) == 2 and values[1] == 2.0 and values[0] >= 1.0, line


def test_service_call_each_way(pair):
    procs, paths = pair
    connect_both_ways_and_activate(paths, "req", "svc")
    for runtime in RUNTIMES:
        wait_until(lambda runtime=runtime: output_has(procs[runtime], "PROBE Probe0 called get_mode -> 1"),
                   10,
                   what="the %s Probe's service call" % runtime)
        assert "PROBE Probe0 served get_mode" in procs[runtime].output()
