"""rtmlite end to end: real omniNames, real component processes (rtmlite-rtcd with the Probe
module preloaded, and Probe.py started directly), driven by rtshell-aist as a user would."""
import os
import signal
import socket
import sys

import pytest

import rtsupport
from rh_lab import rtcconf
from rtmlite.managerconfig import OPENRTM_CORBA_ARGS
from rtsupport import rtshell, wait_until

HOST = os.uname()[1]
COMPONENTS = os.path.join(rtsupport.REPO, "tests", "components")
PROBE = os.path.join(COMPONENTS, "Probe.py")
EMBEDDED = rtsupport.child_env(RH_RTM_RUNTIME="embedded")   # rtmlite even where OpenRTM is installed


def rtc_conf(directory, naming_service, formats="%h.host_cxt/%n.rtc", rtcd=True, precreate="Probe",
             extra="", name="rtc.conf"):
    """An rtc.conf for a test process; rtcd=True preloads Probe and precreates `precreate`."""
    keys = rtcconf.loopback_keys(naming_service.address, formats, rate=50)
    if rtcd:
        keys.update(rtcconf.component_keys(PROBE, precreate, "test"))
    return rtcconf.write(os.path.join(str(directory), name), keys, lines=extra.splitlines())


class Watched:
    """A component process and a read position in its output."""

    def __init__(self, process):
        self.process = process
        self.mark()

    def mark(self):
        self.offset = len(self.process.output())

    def since_mark(self):
        return self.process.output()[self.offset:]

    def wait_for(self, text, timeout=20.0):
        return wait_until(lambda: text in self.since_mark() or self._dead(), timeout,
                          what="%r in the output of %s" % (text, self.process.argv)) and \
            self._check_alive(text)

    def _dead(self):
        return not self.process.alive()

    def _check_alive(self, text):
        if text not in self.since_mark():
            raise AssertionError("process ended before printing %r:\n%s" % (text, self.process.output()))
        return True


def start_rtcd(start, conf, registered=("Probe0",)):
    proc = Watched(start([sys.executable, "-m", "rtmlite.rtcd", "-f", conf], env=EMBEDDED))
    for name in registered:
        wait_for_output(proc, "%s registered as" % name)
    proc.mark()
    return proc


def start_direct(start, conf, registered="Probe0"):
    proc = Watched(start([sys.executable, PROBE, "-f", conf], env=EMBEDDED))
    wait_for_output(proc, "%s registered as" % registered)
    proc.mark()
    return proc


def wait_for_output(proc, text, timeout=15.0):
    proc.offset = 0
    proc.wait_for(text, timeout)


class ModuleProcesses:
    """Processes that live for the whole module (the `processes` fixture is per test)."""

    def __init__(self):
        self.started = []

    def start(self, argv, **kwargs):
        proc = rtsupport.Process(argv, **kwargs)
        self.started.append(proc)
        return proc

    def stop(self):
        for proc in reversed(self.started):
            proc.stop()


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    """One omniNames; an rtcd with Probe0 and Probe1 (%h.host_cxt/%n.rtc); a directly
    started Probe registered as %n.rtc. Tests that change them restore what they changed."""
    directory = tmp_path_factory.mktemp("system")
    service = rtsupport.NamingService().start()
    started = ModuleProcesses()
    try:
        rtcd_conf = rtc_conf(directory, service, precreate="Probe, Probe", name="rtcd.conf")
        rtcd = start_rtcd(started.start, rtcd_conf, registered=("Probe0", "Probe1"))
        direct = start_direct(started.start, rtc_conf(directory, service, formats="%n.rtc", rtcd=False,
                                                      name="direct.conf"))
        root = "/%s" % service.address
        yield {"ns": service, "rtcd": rtcd, "direct": direct, "root": root,
               "p0": "%s/%s.host_cxt/Probe0.rtc" % (root, HOST),
               "p1": "%s/%s.host_cxt/Probe1.rtc" % (root, HOST),
               "d0": "%s/Probe0.rtc" % root}
    finally:
        started.stop()
        service.stop()


def state(directory, name):
    """The state column of `rtls -l` for one entry."""
    line = lines_with(name, rtshell("rtls", "-l", directory).stdout)
    assert line, "%s not listed in %s" % (name, directory)
    return line[0].split()[0]


def lines_with(text, output):
    return [line for line in output.splitlines() if text in line]


# ---- read-only views -----------------------------------------------------------

def test_rtls_lists_both_formats(system):
    host_dir = rtshell("rtls", "-l", "%s/%s.host_cxt/" % (system["root"], HOST)).stdout
    for name in ("Probe0.rtc", "Probe1.rtc"):
        line = lines_with(name, host_dir)
        assert line and line[0].split()[0] == "Inactive", host_dir
        assert "4/0" in line[0], host_dir              # 4 ports, none connected
    root = rtshell("rtls", system["root"] + "/").stdout
    assert "Probe0.rtc" in root and "%s.host_cxt/" % HOST in root, root


def test_rtcat_shows_profile_ports_and_context(system):
    out = rtshell("rtcat", "-l", system["p1"]).stdout
    for expected in ("Probe1", "Type name", "Probe", "rtmlite test probe", "Vendor", "rtmlite",
                     "Category", "test", "Execution Context 0", "DataInPort: in", "DataOutPort: out",
                     "TimedDoubleSeq", "Inactive"):
        assert expected in out, out
    props = rtshell("rtcat", "-ll", system["p1"]).stdout       # -ll expands "Extra properties"
    assert "naming.names" in props and "%s.host_cxt/Probe1.rtc" % HOST in props, props


def test_rtconf_list_and_get(system):
    out = rtshell("rtconf", system["p0"], "-l", "list").stdout
    assert "default" in out and "fast" in out and "gain" in out and "label" in out, out
    assert rtshell("rtconf", system["p0"], "get", "gain").stdout.strip() == "2.0"


# ---- data flow, lifecycle, configuration on the shared processes -------------------

def test_rtcon_data_arrives_and_rtdis_stops_it(system):
    p0, p1, rtcd = system["p0"], system["p1"], system["rtcd"]
    rtshell("rtcon", p0 + ":out", p1 + ":in")
    try:
        line = lines_with("Probe0.rtc", rtshell("rtls", "-l", "%s/%s.host_cxt/" % (system["root"], HOST)).stdout)
        assert "4/1" in line[0], line
        rtcd.mark()
        rtshell("rtact", p1)
        rtshell("rtact", p0)
        rtcd.wait_for("PROBE Probe1 received [")
        received = [line.split("received ")[1] for line in lines_with("PROBE Probe1 received", rtcd.since_mark())]
        first = eval(received[0])                        # "[count, gain]" as sent by Probe0
        assert len(first) == 2 and first[1] == 2.0 and first[0] >= 1.0, received
        counts = [eval(r)[0] for r in received]
        assert counts == sorted(counts), received        # in order, as sent
    finally:
        rtshell("rtdis", p0 + ":out", p1 + ":in")
    line = lines_with("Probe0.rtc", rtshell("rtls", "-l", "%s/%s.host_cxt/" % (system["root"], HOST)).stdout)
    assert "4/0" in line[0], line
    rtcd.mark()
    rtshell("rtdeact", p0)
    rtshell("rtdeact", p1)
    rtcd.wait_for("PROBE Probe1 onDeactivated")
    # at most the one sample that was already in Probe1's buffer when rtdis returned
    assert len(lines_with("PROBE Probe1 received", rtcd.since_mark())) <= 1, rtcd.since_mark()


def test_service_port_call_through_rtcon(system):
    p0, p1, rtcd = system["p0"], system["p1"], system["rtcd"]
    out = rtshell("rtcat", "-l", p1).stdout
    assert "CorbaPort: svc" in out and "CorbaPort: req" in out and "com_tool_ctrl" in out, out
    rtshell("rtcon", p0 + ":req", p1 + ":svc")
    rtcd.mark()
    try:
        rtshell("rtact", p1)                  # a provider answers only while its RTC is ACTIVE
        rtshell("rtact", p0)
        rtcd.wait_for("PROBE Probe0 called get_mode -> 1")
        assert "PROBE Probe1 served get_mode" in rtcd.since_mark()
    finally:
        rtshell("rtdeact", p0)
        rtshell("rtdeact", p1)
        rtshell("rtdis", p0 + ":req", p1 + ":svc")


def test_rtact_rtdeact_rtreset_callbacks(system):
    d0, direct = system["d0"], system["direct"]
    direct.mark()
    rtshell("rtact", d0)
    direct.wait_for("PROBE Probe0 onActivated")
    assert state(system["root"] + "/", "Probe0.rtc") == "Active"
    rtshell("rtdeact", d0)
    direct.wait_for("PROBE Probe0 onDeactivated")
    # drive it into ERROR (fail=1 makes onExecute return RTC_ERROR), then reset it
    rtshell("rtconf", d0, "set", "fail", "1")
    rtshell("rtact", d0, check=False)            # lands in ERROR: rtact may report the failure
    direct.wait_for("PROBE Probe0 onAborting")
    direct.wait_for("PROBE Probe0 onError")
    assert state(system["root"] + "/", "Probe0.rtc") == "Error"
    rtshell("rtconf", d0, "set", "fail", "0")
    rtshell("rtreset", d0)
    direct.wait_for("PROBE Probe0 onReset")
    out = direct.since_mark()
    order = [line.split()[2] for line in lines_with("PROBE Probe0 on", out)]
    assert order == ["onActivated", "onDeactivated", "onActivated", "onDeactivated", "onAborting",
                     "onError", "onReset"], order          # ACTIVE -> ERROR runs onDeactivated
    assert state(system["root"] + "/", "Probe0.rtc") == "Inactive"


def test_rtconf_set_and_act_change_the_bound_variables(system):
    p1, rtcd = system["p1"], system["rtcd"]
    rtshell("rtconf", p1, "set", "gain", "3.5")
    assert rtshell("rtconf", p1, "get", "gain").stdout.strip() == "3.5"
    rtcd.mark()
    rtshell("rtact", p1)
    try:
        rtcd.wait_for("PROBE Probe1 config gain=3.5 label=probe")   # seen in onActivated
        rtshell("rtconf", "-s", "fast", p1, "act")
        rtcd.wait_for("PROBE Probe1 config gain=10.0 label=fast")   # seen by the next onExecute
        rtshell("rtconf", "-s", "default", p1, "act")
        rtshell("rtconf", p1, "set", "gain", "2.0")
        rtcd.wait_for("PROBE Probe1 config gain=2.0 label=probe")
    finally:
        rtshell("rtdeact", p1)


# ---- processes of their own ---------------------------------------------------------

def test_rtexit_and_sigterm_remove_the_names(tmp_path, fresh_naming_service, processes):
    root = "/%s" % fresh_naming_service.address
    rtcd = start_rtcd(processes.start, rtc_conf(tmp_path, fresh_naming_service, name="a.conf"))
    direct = start_direct(processes.start, rtc_conf(tmp_path, fresh_naming_service, formats="%n.rtc",
                                                    rtcd=False, name="b.conf",
                                                    extra="manager.components.preactivation: Probe0\n"))
    wait_until(lambda: state(root + "/", "Probe0.rtc") == "Active", 20, interval=0.2,
               what="Probe0 activated by manager.components.preactivation")
    rtshell("rtexit", "%s/%s.host_cxt/Probe0.rtc" % (root, HOST))
    rtcd.wait_for("PROBE Probe0 onFinalize")
    assert rtcd.process.popen.wait(10) == 0           # the last component gone: the manager exits
    assert "Probe0.rtc" not in rtshell("rtls", "%s/%s.host_cxt/" % (root, HOST)).stdout
    os.kill(direct.process.pid, signal.SIGTERM)
    assert direct.process.popen.wait(10) == 0
    assert "PROBE Probe0 onFinalize" in direct.since_mark()
    assert "Probe0.rtc" not in rtshell("rtls", root + "/").stdout


def test_rtcryo_then_rtresurrect_restores_connections_and_configuration(tmp_path, fresh_naming_service,
                                                                       processes):
    root = "/%s" % fresh_naming_service.address
    p0, p1 = ("%s/%s.host_cxt/Probe%d.rtc" % (root, HOST, i) for i in (0, 1))
    conf = rtc_conf(tmp_path, fresh_naming_service, precreate="Probe, Probe")
    first = start_rtcd(processes.start, conf, registered=("Probe0", "Probe1"))
    rtshell("rtcon", p0 + ":out", p1 + ":in", "-p", "dataport.subscription_type=flush")
    rtshell("rtconf", p1, "set", "gain", "4.25")
    rtshell("rtconf", p0, "set", "label", "saved")
    saved = str(tmp_path / "system.rtsys")
    rtshell("rtcryo", fresh_naming_service.address, "-o", saved)
    text = (tmp_path / "system.rtsys").read_text()
    assert "Probe0" in text and "4.25" in text and "subscription_type" in text
    first.process.stop()
    second = start_rtcd(processes.start, conf, registered=("Probe0", "Probe1"))
    assert rtshell("rtconf", p1, "get", "gain").stdout.strip() == "2.0"        # a fresh process
    rtshell("rtresurrect", saved)
    assert rtshell("rtconf", p1, "get", "gain").stdout.strip() == "4.25"
    assert rtshell("rtconf", p0, "get", "label").stdout.strip() == "saved"
    line = lines_with("Probe0.rtc", rtshell("rtls", "-l", "%s/%s.host_cxt/" % (root, HOST)).stdout)
    assert "4/1" in line[0], line
    rtshell("rtact", p1)
    rtshell("rtact", p0)
    second.wait_for("PROBE Probe1 received [")


def test_naming_service_started_late_and_restarted(tmp_path, processes):
    service = rtsupport.NamingService()                 # port chosen, not started yet
    root = "/%s" % service.address
    conf = rtc_conf(tmp_path, service, formats="%n.rtc", rtcd=False,
                    extra="naming.update.interval: 0.5\n")
    proc = Watched(processes.start([sys.executable, PROBE, "-f", conf], env=EMBEDDED))
    proc.wait_for("without this registration")
    assert "naming service %s" % service.address in proc.since_mark()
    assert proc.process.alive()
    service.start()
    try:
        proc.wait_for("registered Probe0.rtc at naming service %s again" % service.address)
        assert "Probe0.rtc" in rtshell("rtls", root + "/").stdout
        service.stop()
        proc.mark()
        service = rtsupport.NamingService(port=service.port).start()    # restarted, empty
        proc.wait_for("registered Probe0.rtc at naming service %s again" % service.address)
        assert "Probe0.rtc" in rtshell("rtls", root + "/").stdout
    finally:
        service.stop()


@pytest.mark.parametrize("unix_line", [
    "corba.args: %s %s" % (OPENRTM_CORBA_ARGS, rtcconf.UNIX_ENDPOINT_ARGS),   # the project's
    "corba.endpoints: 127.0.0.1:, giop:unix:",                                # the 2.x form
])
def test_a_unix_endpoint_that_cannot_be_made_is_left_out(tmp_path, processes, naming_service,
                                                         unix_line):
    """giop:unix: with a socket directory omniORB cannot create: a warning, and the
    component serves over TCP."""
    conf = rtc_conf(tmp_path, naming_service, extra=unix_line + "\n")
    env = dict(EMBEDDED, ORBunixTransportDirectory=str(tmp_path / "missing" / "omni"))
    proc = Watched(processes.start([sys.executable, "-m", "rtmlite.rtcd", "-f", conf], env=env))
    proc.wait_for("Probe0 registered as")
    assert "cannot create the Unix-domain endpoint giop:unix:" in proc.process.output()
    cat = rtshell("rtcat", "/%s/%s.host_cxt/Probe0.rtc" % (naming_service.address, HOST))
    assert "Probe0" in cat.stdout


def test_an_endpoint_in_use_gives_a_clear_message(tmp_path, processes, naming_service):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        conf = rtc_conf(tmp_path, naming_service, extra="corba.endpoints: 127.0.0.1:%d\n" % port)
        proc = processes.start([sys.executable, "-m", "rtmlite.rtcd", "-f", conf], env=EMBEDDED)
        assert proc.popen.wait(20) == 2
    assert ("rtmlite-rtcd: corba.endpoints/corba.args: the ORB cannot open its endpoints "
            "(-ORBclientCallTimeOutPeriod 10000 -ORBinConScanPeriod 0 -ORBendPoint "
            "giop:tcp:127.0.0.1:%d)" % port) in proc.output()
    assert "Traceback" not in proc.output()


def test_bad_rtc_conf_gives_a_clear_message(tmp_path, processes):
    conf = tmp_path / "rtc.conf"
    conf.write_text("exec_cxt.periodic.rate: fast\n")
    proc = processes.start([sys.executable, "-m", "rtmlite.rtcd", "-f", str(conf)])
    assert proc.popen.wait(20) == 2
    assert "rtmlite-rtcd: %s: exec_cxt.periodic.rate: 'fast' is not a positive number" % conf in proc.output()
    missing = processes.start([os.path.join(rtsupport.BIN, "rtmlite-rtcd"),     # the console script
                               "-f", str(tmp_path / "nope.conf")])
    assert missing.popen.wait(20) == 2
    assert "configuration file %s not found" % (tmp_path / "nope.conf") in missing.output()
