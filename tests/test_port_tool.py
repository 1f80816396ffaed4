"""rh-port against real components: the demo system on rtmlite, a component with ports of
several types (tests/components/Typed.py) on rtmlite and, opt-in, on OpenRTM-aist-Python.
Connectors are counted with the real ``rtcat -l`` before and after each command."""
import contextlib
import csv
import io
import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

import openrtm_mixed
import rtsupport
from openrtm_mixed import OPENRTM_PYTHON, env_for
from rh_client import datatypes
from rh_client.naming import Naming
from rh_client.ports import Samples, Tap, find_port, nv_dict
from rh_lab import system as rhsystem
from rh_lab.processes import omninames_binary
from rh_tools import rh_port as port_tool

WRAPPER, UNIT = rhsystem.WRAPPER, rhsystem.UNIT
EXIT = port_tool.EXIT
CATIOR = os.path.join(os.path.dirname(omninames_binary()), "catior")
TYPED = os.path.join(rtsupport.REPO, "tests", "components", "Typed.py")
ANGLES = ["0.125", "-0.25", "0.375", "-0.5", "0.625", "-0.75"]


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """The demo system, active, with an omniNames of its own (its names stay its own)."""
    naming = rtsupport.NamingService().start()
    system = rhsystem.System(workdir=str(tmp_path_factory.mktemp("whole")),
                             naming=naming.address, start_naming=False).start()
    yield system
    system.stop()
    naming.stop()


@pytest.fixture
def without_unit(fresh_naming_service, tmp_path):
    """RH_HandCtrlWrapper and the RMRC stand-in, active; nothing feeds ThPos."""
    group = [m for m in rhsystem.members() if m.instance != UNIT]
    system = rhsystem.System(workdir=str(tmp_path), naming=fresh_naming_service.address,
                             start_naming=False, group=group).start()
    yield system
    system.stop()


def start_typed(naming, tmp_path, processes, argv, env):
    """Typed0 bound as Typed0.rtc, active; (process, rtshell path)."""
    conf = tmp_path / "typed.conf"
    conf.write_text("\n".join([
        "corba.nameservers: %s" % naming.address, "corba.endpoints: 127.0.0.1:",
        "naming.formats: %n.rtc", "logger.file_name: stdout", "exec_cxt.periodic.rate: 100",
        "manager.shutdown_auto: NO"]) + "\n")
    proc = processes.start(argv + [TYPED, "-f", str(conf)], env=env, name="typed",
                           cwd=str(tmp_path))
    path = "/%s/Typed0.rtc" % naming.address
    rtsupport.wait_until(lambda: not proc.alive() or rtsupport.rtshell(
        "rtcat", path, check=False).returncode == 0, 30, interval=0.3, what="Typed0 registered")
    assert proc.alive(), proc.output()
    rtsupport.rtshell("rtact", path)
    return proc, path


@pytest.fixture
def typed(fresh_naming_service, tmp_path, processes):
    proc, path = start_typed(fresh_naming_service, tmp_path, processes, [sys.executable],
                             rtsupport.child_env(RH_RTM_RUNTIME="embedded"))
    yield proc, path
    rtsupport.rtshell("rtdeact", path, check=False)


def connections(path_port):
    """How many connectors the real ``rtcat -l`` shows on one port."""
    text = rtsupport.rtshell("rtcat", "-l", path_port).stdout
    others = re.search(r"\((\d+) other connections?\)", text)
    return text.count("Connected to") + (int(others.group(1)) if others else 0)


def rh_port(*args, timeout=60):
    """The installed console script, as a user runs it: CompletedProcess."""
    return subprocess.run([os.path.join(rtsupport.BIN, "rh-port")] + [str(a) for a in args],
                          capture_output=True, text=True, timeout=timeout,
                          env=rtsupport.child_env(), cwd=rtsupport.REPO)


def rh_port_process(*args):
    return subprocess.Popen([os.path.join(rtsupport.BIN, "rh-port")] + [str(a) for a in args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=rtsupport.child_env(), cwd=rtsupport.REPO)


def lines(path):
    """The lines of a file (which may not exist yet)."""
    try:
        with open(path, encoding="utf-8") as f:
            return f.read().splitlines()
    except FileNotFoundError:
        return []


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def in_process(orb, *args):
    """rh-port's main in this process: (exit status, stdout)."""
    out = io.StringIO()
    status = port_tool.main([str(a) for a in args], orb=orb, out=out)
    return status, out.getvalue()


# ---- the demo system ----------------------------------------------------------------

def test_print_shows_th_at_its_rate_and_every_sample(whole):
    th = "%s:Th" % whole.path_of(WRAPPER)
    before = connections(th)
    result = rh_port("print", th, "--rate", "--duration", "3.6")
    assert result.returncode == EXIT["ok"], result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) >= 3, result.stdout
    for line in lines:
        match = re.match(r"RH_HandCtrlWrapper0\.Th +([\d.]+) Hz +(\d+) samples in [\d.]+ s  "
                         r"gaps mean [\d.]+ ms, max [\d.]+ ms$", line)
        assert match, line
        # Th follows ThPos at the 1 kHz cycle: far above GripperStatus's 10 Hz even when
        # this busy machine delays the system
        assert float(match.group(1)) > 100.0, line
    result = rh_port("--naming", whole.naming, "print", WRAPPER + ":Th", "--count", "5")
    lines = result.stdout.splitlines()
    assert result.returncode == EXIT["ok"] and len(lines) == 5, result.stdout + result.stderr
    for line in lines:
        assert re.match(r"\d\d:\d\d:\d\d\.\d{6}  (-?[\d.e-]+ ){5}-?[\d.e-]+$", line), line
    result = rh_port("--naming", whole.naming, "print", WRAPPER + ":GripperStatus", "--count",
                     "2", "--format", "json")
    records = [json.loads(line) for line in result.stdout.splitlines()]
    assert [r["port"] for r in records] == ["RH_HandCtrlWrapper0.GripperStatus"] * 2
    assert records[0]["data"][:3] == [0.0, 1.0, 0.07]          # STANDBY, OPEN, 70 mm
    assert connections(th) == before
    assert connections("%s:GripperStatus" % whole.path_of(WRAPPER)) == 0


def published_hosts(orb, system, port):
    """The hosts in the IORs that the connectors on ``port`` name as their InPort (what
    the component pushes to), read by omniORB's catior."""
    wrapper = Naming(orb, system.naming).find_component(WRAPPER)[1]
    hosts = set()
    for profile in find_port(wrapper, port).get_connector_profiles():
        ior = nv_dict(profile.properties).get("dataport.corba_cdr.inport_ior", "")
        listing = subprocess.run([CATIOR, ior], capture_output=True, text=True, timeout=30,
                                 check=True).stdout
        hosts.update(re.findall(r"IIOP [\d.]+ ([\d.]+) \d+", listing))
    return hosts


def test_periodic_subscription_and_the_endpoint_option(orb, whole):
    """--subscription periodic sends at --push-rate; --endpoint is the one address the
    tool's ORB publishes (127.0.0.2: loopback too, but not the default 127.0.0.1)."""
    proc = rh_port_process("--endpoint", "127.0.0.2", "print",
                           "%s:Th" % whole.path_of(WRAPPER), "--subscription", "periodic",
                           "--push-rate", "50", "--rate", "--duration", "4.6")
    first = proc.stdout.readline()
    assert "127.0.0.2" in published_hosts(orb, whole, "Th")
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == EXIT["ok"], err
    rates = [float(line.split()[1]) for line in (first + out).splitlines()]
    assert len(rates) >= 3 and all(20.0 < rate < 60.0 for rate in rates[1:]), out
    assert "127.0.0.2" not in published_hosts(orb, whole, "Th")      # released


LOGGED = ("JointGripVel", "Th")


@contextlib.contextmanager
def reference_taps(orb, system):
    """{label: Samples of tm texts}: flush taps in this process on the logged ports, so
    every sample the ports write reaches them in order. Their call timeout is long: a
    slow test process holds the wrapper's cycle rather than losing its tap (a flush
    writer drops a peer that keeps it waiting longer than that)."""
    wrapper = Naming(orb, system.naming).find_component(WRAPPER)[1]
    recorded = {}
    with contextlib.ExitStack() as taps:
        for port in LOGGED:
            samples = Samples(pick=lambda sample: datatypes.stamp_text(sample.tm))
            taps.enter_context(Tap(orb, find_port(wrapper, port), samples, name="test_reference",
                                   subscription="flush",
                                   extra={"dataport.corba_cdr.call_timeout": "60"}))
            recorded["%s.%s" % (WRAPPER, port)] = samples
        yield recorded


def log_2_s(system, out, *options):
    """``rh-port log`` of JointGripVel and Th for 2 s, checked row by row; {port: rows}."""
    started = time.monotonic()
    result = rh_port("--naming", system.naming, "log", *[WRAPPER + ":" + p for p in LOGGED],
                     "--duration", "2", "--out", out, *options)
    elapsed = time.monotonic() - started
    assert result.returncode == EXIT["ok"], result.stderr
    assert "rows of RH_HandCtrlWrapper0.Th" in result.stdout
    rows = read_csv(out)
    assert rows[0] == ["arrival_s", "port", "tm", "values"]
    arrivals = [float(r[0]) for r in rows[1:]]
    backwards = [(a, b) for a, b in zip(arrivals, arrivals[1:], strict=False) if b < a]
    assert not backwards, "arrivals out of order: %s" % backwards[:5]
    assert 0.0 <= arrivals[0] and arrivals[-1] < elapsed, (arrivals[0], arrivals[-1], elapsed)
    by_port = {}
    for row in rows[1:]:
        by_port.setdefault(row[1], []).append(row)
    assert sorted(by_port) == ["%s.%s" % (WRAPPER, p) for p in LOGGED]
    for port, mine in by_port.items():
        assert {len(r) - 3 for r in mine} == {7 if port.endswith("JointGripVel") else 6}
        assert all(re.match(r"\d+\.\d{9}$", r[2]) for r in mine)
    for port in LOGGED:
        assert connections("%s:%s" % (system.path_of(WRAPPER), port)) == 2   # system's, ours
    return by_port


def against_reference(by_port, reference, complete):
    """Each port's logged tms against what it sent (the reference): only samples it sent,
    in its order, none twice; with ``complete`` every sample between the first and the
    last logged one, over 2 s but for the port's own pauses. {label: (rows logged,
    samples sent in that window)}."""
    seen = {}
    for label, rows in by_port.items():
        logged = [row[2] for row in rows]
        sent = reference[label].values()
        order = {tm: number for number, tm in enumerate(sent)}
        assert len(order) == len(sent), "%s stamped two writes alike" % label
        unknown = [tm for tm in logged if tm not in order]
        assert not unknown, "%s: logged samples it never sent: %s" % (label, unknown[:5])
        places = [order[tm] for tm in logged]
        assert all(a < b for a, b in zip(places, places[1:], strict=False)), "%s out of order" % label
        window = sent[places[0]:places[-1] + 1]
        seen[label] = (len(logged), len(window))
        if not complete:
            continue
        missing = sorted(set(window) - set(logged))
        assert not missing, "%s: %d of %d samples sent are not in the log, e.g. %s" % (
            label, len(missing), len(window), missing[:5])
        # 2 s of recording: ~2 s of samples, less the port's own pauses at the window's
        # edges (a busy machine stalls the system now and then), 0.1 s for transit
        before = sent[places[0] - 1] if places[0] else logged[0]
        after = sent[places[-1] + 1] if places[-1] + 1 < len(sent) else logged[-1]
        span, pauses = (float(logged[-1]) - float(logged[0]),
                        float(logged[0]) - float(before) + float(after) - float(logged[-1]))
        assert span + pauses >= 1.9, (label, logged[0], logged[-1], before, after)
    return seen


def test_log_of_jointgripvel_and_th_for_2_s_and_its_plot(orb, whole, tmp_path):
    """With ``--subscription flush`` the component puts every sample to the log before
    its next one, so the log holds each sample the ports wrote in its window: the 1800
    rows per port of 2 s at 1 kHz whenever the system kept its rate. The default ``new``
    sends only the newest sample when the log's side is slow (it may skip, never repeat
    or reorder), so that log is checked for that."""
    flush, default = tmp_path / "flush.csv", tmp_path / "run.csv"
    with reference_taps(orb, whole) as reference:
        seen_flush = against_reference(log_2_s(whole, flush, "--subscription", "flush"),
                                       reference, complete=True)
        seen_new = against_reference(log_2_s(whole, default), reference, complete=False)
    print("rows logged / samples sent in the log's window: flush %s, new %s" % (
        seen_flush, seen_new))
    png = tmp_path / "run.png"
    result = rh_port("plot", default)
    assert result.returncode == EXIT["ok"] and "2 ports" in result.stdout, result.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10000


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_connector_released_on_ctrl_c_and_sigterm(whole, tmp_path, sig):
    status_port = "%s:GripperStatus" % whole.path_of(WRAPPER)
    for command in (["print", status_port], ["log", status_port, "--out", tmp_path / "s.csv"]):
        proc = rh_port_process(*command)
        try:
            if command[0] == "print":
                assert proc.stdout.readline()
            else:
                rtsupport.wait_until(lambda: len(lines(tmp_path / "s.csv")) > 2, 20,
                                     what="the log's first rows")
            assert connections(status_port) == 1
        finally:
            proc.send_signal(sig)
            _, err = proc.communicate(timeout=30)
        assert proc.returncode == EXIT["ok"], err
        assert connections(status_port) == 0
    thpos = "%s:ThPos" % whole.path_of(WRAPPER)
    proc = rh_port_process("inject", thpos, *(["0"] * 6 + ["0.07"]), "--rate", "50")
    try:
        rtsupport.wait_until(lambda: connections(thpos) == 2, 20, what="the inject connector")
    finally:
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == EXIT["ok"] and out.startswith("sent "), out + err
    assert connections(thpos) == 1                                  # the unit's


def test_wrong_type_and_unknown_type_are_refused(whole, orb, capsys):
    thpos = "%s:ThPos" % whole.path_of(WRAPPER)
    status, _ = in_process(orb, "inject", thpos, "0.1", "abc")
    assert status == EXIT["usage"]
    assert "value 2 (data[1]): 'abc' is not a number (double); nothing sent" in \
        capsys.readouterr().err
    status, _ = in_process(orb, "print", thpos)
    assert status == EXIT["usage"] and "is a DataInPort" in capsys.readouterr().err
    status, _ = in_process(orb, "print", "%s:Th" % whole.path_of(WRAPPER), "--type",
                           "IDL:Nowhere/Thing:1.0")
    assert status == EXIT["unknown_type"]
    assert "unknown data type IDL:Nowhere/Thing:1.0" in capsys.readouterr().err
    status, _ = in_process(orb, "--naming", whole.naming, "print", "NoSuch0:Th")
    assert status == EXIT["not_found"]
    assert connections(thpos) == 1                                # the unit's, nothing else


# ---- a wrapper with no unit -----------------------------------------------------------

def test_inject_on_thpos_makes_th_carry_the_injected_angles(orb, without_unit):
    path = without_unit.path_of(WRAPPER)
    wrapper = Naming(orb, without_unit.naming).find_component(WRAPPER)[1]
    samples = Samples()
    with Tap(orb, find_port(wrapper, "Th"), samples, name="test_th"):
        status, out = in_process(orb, "inject", path + ":ThPos", *(ANGLES + ["0.05"]))
        assert status == EXIT["ok"] and out.startswith("RH_HandCtrlWrapper0.ThPos <- 0.125")
        expected = [float(a) for a in ANGLES]
        samples.wait(lambda values: any(v[2] == expected for v in values), what="Th")
        assert connections(path + ":ThPos") == 0
        samples.clear()
        moved = ["0.5"] * 6 + ["0.05"]
        result = rh_port("inject", path + ":ThPos", *moved, "--rate", "100", "--count", "20")
        assert result.returncode == EXIT["ok"], result.stderr
        assert re.match(r"sent 20 samples to RH_HandCtrlWrapper0\.ThPos in 0\.\d\d s",
                        result.stdout), result.stdout
        samples.wait(lambda values: sum(v[2] == [0.5] * 6 for v in values) >= 15,
                     what="the repeated Th")
    assert connections(path + ":ThPos") == 0


def test_a_silent_port_is_reported(orb, without_unit, capsys):
    th = "%s:Th" % without_unit.path_of(WRAPPER)                    # no ThPos, no Th
    status, out = in_process(orb, "print", th, "--silence", "1.5")
    assert status == EXIT["silent"] and out == ""
    assert "nothing from RH_HandCtrlWrapper0.Th for 1.5 s" in capsys.readouterr().err
    assert connections(th) == 1                                     # RMRC's


# ---- ports of other types ---------------------------------------------------------------

def check_typed(orb, proc, path, tmp_path, capsys):
    count, pose, echo, text = (path + ":" + p for p in ("count", "pose", "pose_echo", "text"))
    status, out = in_process(orb, "print", count, "--count", "3")
    values = [int(line.split()[1]) for line in out.splitlines()]
    assert status == EXIT["ok"] and len(values) == 3 and values == sorted(values), out
    status, out = in_process(orb, "print", count, "--count", "1", "--format", "csv")
    assert out.splitlines()[0] == "arrival_s,port,tm,values"
    assert out.splitlines()[1].split(",")[1] == "Typed0.count"

    status, _ = in_process(orb, "inject", pose, "1", "2", "3", "4", "5")        # one short
    assert status == EXIT["usage"]
    err = capsys.readouterr().err
    assert "Typed0.pose: TimedPose3D takes 6 values (data.position.x data.position.y " \
           "data.position.z data.orientation.r data.orientation.p data.orientation.y), " \
           "got 5; nothing sent" in err, err
    assert connections(pose) == 0
    status, _ = in_process(orb, "inject", count, "1")
    assert status == EXIT["usage"] and "is a DataOutPort" in capsys.readouterr().err
    status, _ = in_process(orb, "inject", text, "hello, world")
    assert status == EXIT["ok"]
    rtsupport.wait_until(lambda: "TYPED received text 'hello, world'" in proc.output(),
                         what="the string at Typed0")

    log = tmp_path / "echo.csv"
    logger = rh_port_process("log", echo, "--duration", "30", "--out", log)
    try:
        rtsupport.wait_until(lambda: connections(echo) == 1, 20, what="the log's connector")
        result = rh_port("inject", pose, "0.5", "1", "1.5", "0", "0", "0.25", "--rate", "20",
                         "--count", "10")
        assert result.returncode == EXIT["ok"], result.stderr
        rtsupport.wait_until(lambda: proc.output().count("TYPED received pose") >= 10,
                             what="ten poses at Typed0")
        rtsupport.wait_until(lambda: len(lines(log)) >= 11, 20,
                             what="ten echoes in the log")
    finally:
        logger.send_signal(signal.SIGINT)
        logger.communicate(timeout=30)
    received = proc.output().count("TYPED received pose")
    assert received == 10                    # the refused inject sent nothing
    assert "TYPED received pose [0.5, 1.0, 1.5, 0.0, 0.0, 0.25]" in proc.output()
    rows = read_csv(log)[1:]
    assert rows[0][3:] == ["0.5", "1.0", "1.5", "0.0", "0.0", "0.25"]
    result = rh_port("inject", pose, "--from-csv", log)                # replayed
    assert result.returncode == EXIT["ok"], result.stderr
    assert result.stdout.startswith("sent %d samples to Typed0.pose in " % len(rows))
    rtsupport.wait_until(lambda: proc.output().count("TYPED received pose") >= 10 + len(rows),
                         what="the replayed poses")
    for port in (count, pose, echo, text):
        assert connections(port) == 0


def test_ports_of_other_types(orb, typed, tmp_path, capsys):
    check_typed(orb, *typed, tmp_path, capsys)


@pytest.mark.openrtm
def test_ports_of_other_types_on_openrtm(orb, fresh_naming_service, tmp_path, processes,
                                         capsys):
    problem = openrtm_mixed.problem()
    if problem:
        pytest.skip("opt-in test of rh-port against OpenRTM-aist-Python: %s" % problem)
    proc, path = start_typed(fresh_naming_service, tmp_path, processes, [OPENRTM_PYTHON],
                             env_for("openrtm"))
    try:
        check_typed(orb, proc, path, tmp_path, capsys)
    finally:
        rtsupport.rtshell("rtdeact", path, check=False)
        rtsupport.rtshell("rtexit", path, check=False)


@pytest.mark.openrtm
def test_the_wrapper_on_openrtm_printed_and_logged(fresh_naming_service, tmp_path, processes):
    """The demo system with RH_HandCtrlWrapper on OpenRTM-aist-Python (OpenRTM's own ports,
    bound as host_cxt/NAME.rtc): print, log and the connectors as on rtmlite."""
    if openrtm_mixed.problem():
        pytest.skip("opt-in run on real OpenRTM-aist-Python: %s" % openrtm_mixed.problem())
    system = openrtm_mixed.start_mixed(fresh_naming_service, tmp_path, processes)
    try:
        system.activate()
        th, status = ("%s:%s" % (system.path_of(WRAPPER), port) for port in ("Th", "GripperStatus"))
        result = rh_port("print", th, "--count", "20")
        assert result.returncode == EXIT["ok"] and len(result.stdout.splitlines()) == 20, \
            result.stdout + result.stderr
        result = rh_port("--naming", system.naming, "print", WRAPPER + ":GripperStatus",
                         "--count", "1", "--format", "json")
        assert result.returncode == EXIT["ok"], result.stderr
        assert json.loads(result.stdout)["data"][:3] == [0.0, 1.0, 0.07]
        out = tmp_path / "openrtm.csv"
        result = rh_port("log", th, status, "--duration", "1.5", "--out", out)
        assert result.returncode == EXIT["ok"], result.stderr
        ports = {row[1] for row in read_csv(out)[1:]}
        assert ports == {"RH_HandCtrlWrapper0.Th", "RH_HandCtrlWrapper0.GripperStatus"}
        assert connections(th) == 1 and connections(status) == 0      # RMRC's Th only
    finally:
        openrtm_mixed.stop_mixed(system)


# ---- values and types, without components ------------------------------------------------

def test_every_rtc_type_is_found_and_round_trips_its_flat_values(orb):
    names = [n for n in dir(datatypes.RTC) if n.startswith("Timed")]
    assert len(names) > 40
    for name in names:
        data_type = datatypes.lookup(name)
        assert data_type.repository_id == datatypes.lookup("RTC::" + name).repository_id == \
            "IDL:RTC/%s:1.0" % name
        leaves = ["1"] * data_type.fixed_count + (["1", "0"] if data_type.fixed_count == 0 else [])
        if "WChar" in name:
            continue                       # wchar needs a negotiated code set, not CDR alone
        value = data_type.build(leaves, tm=datatypes.RTC.Time(5, 6))
        back = data_type.decode(data_type.encode(value))
        assert (back.tm.sec, back.tm.nsec) == (5, 6)
        assert [datatypes.format_leaf(v) for v in data_type.flatten(back)] == \
            [datatypes.format_leaf(v) for v in data_type.flatten(value)], name
    camera = datatypes.lookup("CameraImage")
    image = camera.build(["2", "1", "8", "gray", "1.0", "7", "9"])
    assert image.pixels == b"\x07\x09" and camera.flatten(image)[-2:] == [7, 9]
    with pytest.raises(datatypes.ValueMismatch, match="several sequences"):
        datatypes.lookup("RangeData").build(["1"] * 20)
    with pytest.raises(datatypes.ValueMismatch, match="70000 is out of range for short"):
        datatypes.lookup("TimedShort").build(["70000"])
    with pytest.raises(datatypes.UnknownTypeError, match="not a data port type"):
        datatypes.lookup("IDL:RTC/Time:1.0")


def test_files_that_are_not_rh_port_csv_are_refused(orb, tmp_path, capsys):
    other = tmp_path / "other.csv"
    other.write_text("t_s,width_m\n0.0,0.07\n")
    assert in_process(orb, "plot", other)[0] == EXIT["usage"]
    assert "not an rh-port CSV" in capsys.readouterr().err
    broken = tmp_path / "broken.csv"
    broken.write_text("arrival_s,port,tm,values\n0.1,A.b,1.000000000,1\nsoon,A.b\n")
    assert in_process(orb, "plot", broken)[0] == EXIT["usage"]
    assert "broken.csv:3: not arrival_s,port,tm,values" in capsys.readouterr().err
    assert not (tmp_path / "other.png").exists() and not (tmp_path / "broken.png").exists()
