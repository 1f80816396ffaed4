"""Smoke run of every benchmark case with tiny durations: the harness works end to end and
the JSON has the expected keys and sane values. Timings are never pass/fail here (this
machine is shared and noisy); the real runs are ``python -m bench`` (docs/benchmarks.md)."""
import json
import math
import os
import resource
import shutil
import struct
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from bench import cli, cxxpeer, procs, report  # noqa: E402

TINY = ["--duration", "0.5", "--warmup", "0.2", "--step-duration", "0.3",
        "--throughput-rates", "1000,2000"]
OPENRTM_PYTHON = cli.find_openrtm_python()


def run(tmp_path, *extra):
    out = tmp_path / "results.json"
    code = cli.main(TINY + ["--out", str(out)] + list(extra))
    results = json.loads(out.read_text())
    assert code == 0, results.get("errors")
    return results


def check_runtime(r, rate=1000.0):
    timing = r["timing"]
    assert timing["ticks"] > 0.2 * rate * 0.5
    assert 0.3 / rate * 1e3 < timing["period_ms"]["p50"] < 3.0 / rate * 1e3
    assert timing["period_ms"]["p50"] <= timing["period_ms"]["p99"] <= timing["period_ms"]["max"]
    assert r["output_timing"]["ticks"] > 0
    cost = r["cost"]
    assert 0 < cost["on_execute_ms"]["p50"] <= cost["on_execute_ms"]["max"]
    ports = cost["in_port_writes_ms"]["p50"] + cost["in_port_reads_ms"]["p50"]
    assert ports < cost["on_execute_ms"]["max"]
    for key in ("thpos_th", "jointvel_jointgripvel"):
        latency = r["latency"][key]
        assert latency["count"] > 0 and latency["negative"] == 0
        assert 0 < latency["p50"] <= latency["max"] < 1000
        assert latency["delivered_pct"] > 50
    split = r["latency_split"]
    assert split["wait_for_cycle"]["count"] > 0 and split["reaction"]["p50"] > 0
    resources = r["resources"]
    assert 0 < resources["cpu_pct"] < 200
    assert resources["rss_kib"]["max"] > 1000
    assert resources["threads"] and "rss_growth_kib" in resources
    assert 0.0 <= resources["host_steal_pct"] < 100.0
    steps = r["throughput"]["steps"]
    assert [s["rate_hz"] for s in steps][:1] == [1000.0]
    assert r["peer_rejected_samples"] == 0


def test_every_case_on_the_project_runtime(tmp_path, capsys):
    results = run(tmp_path, "--runtime", "embedded")
    assert results["errors"] == []
    assert results["machine"]["cores"] >= 1
    assert results["machine"]["interpreters"]["embedded"]["omniorb"]
    bare = results["bare_loop"]["timing"]
    assert bare["ticks"] > 0 and math.isfinite(bare["mean_period_error_pct"])
    assert "timing" in results["bare_loop_end"]
    r = results["runtimes"]["embedded"]
    check_runtime(r)
    assert r["resources"]["cpu_per_peer_cpu"] == pytest.approx(
        r["resources"]["cpu_pct"] / r["peer_cpu_pct"])
    check_floor_against_peer(results["orb_floor"], "python")
    names = {t["target"] for t in results["targets"]}
    assert any("CPU < 15 %" in n for n in names) and len(names) == len(results["targets"])
    assert set(results["comparison"]) == {path for path, *_ in report.FIGURES}
    printed = capsys.readouterr().out
    assert "period p99" in printed and "targets (embedded)" in printed
    assert "floor in one process against the peer itself" in printed
    assert "both sent before either reply is awaited" in printed


def check_floor_against_peer(floors, peer_kind):
    """The floor connected to the peer's own ports, its puts made one after the other and
    batched: puts made to its two InPorts and the puts its two OutPorts made answered,
    each about once a cycle."""
    for key, batched in (("against_peer", False), ("against_peer_batched", True)):
        floor = floors[key]
        assert (floor["peer"], floor["calls_per_cycle"], floor["call_timeout_ms"],
                floor["batched"]) == (peer_kind, 2, 100, batched)
        assert floor["cpu_pct"] > 0 and floor["peer_cpu_pct"] > 0
        assert 0.5 < floor["served_per_cycle"] < 2.5


@pytest.mark.openrtm
@pytest.mark.skipif(OPENRTM_PYTHON is None, reason="no interpreter with OpenRTM_aist found "
                    "(candidates: %s)" % ", ".join(cli.OPENRTM_CANDIDATES))
def test_both_runtimes_and_ratios(tmp_path):
    results = run(tmp_path, "--runtime", "both", "--openrtm-python", OPENRTM_PYTHON,
                  "--cases", "main,cost")
    for runtime in ("embedded", "openrtm"):
        r = results["runtimes"][runtime]
        assert r["cost"]["on_execute_ms"]["count"] > 0
        assert r["latency"]["thpos_th"]["count"] > 0
        assert "throughput" not in r
    cpu = results["comparison"]["resources.cpu_pct"]
    assert cpu["ours/theirs"] == pytest.approx(cpu["ours"] / cpu["theirs"])
    assert results["machine"]["interpreters"]["openrtm"]["openrtm_aist"]


@pytest.mark.skipif(shutil.which("chrt") is None or not (
    os.geteuid() == 0 or resource.getrlimit(resource.RLIMIT_RTPRIO)[0] >= 5),
    reason="needs chrt and root or an rtprio limit >= 5")
def test_real_time_and_background_load_options(tmp_path, capsys):
    """--chrt and --ec-priority reach the processes; --background-load starts and ends its
    processes (none is left running)."""
    before = _load_processes()
    results = run(tmp_path, "--runtime", "embedded", "--cases", "main", "--chrt", "5",
                  "--ec-priority", "6", "--background-load", "1")
    settings = results["settings"]
    assert (settings["chrt"], settings["ec_priority"], settings["background_load"]) == (5, 6, 1)
    threads = results["runtimes"]["embedded"]["resources"]["threads"]
    assert results["runtimes"]["embedded"]["latency"]["thpos_th"]["count"] > 0
    policies = [t["scheduling"] for t in threads]
    assert policies.count("fifo 6") == 1                        # the EC thread (the EC key)
    assert set(policies) == {"fifo 5", "fifo 6"}, policies      # chrt: every other thread
    printed = capsys.readouterr().out
    assert "under chrt -f 5" in printed and "SCHED_FIFO 6" in printed
    assert "1 background load processes" in printed
    assert _load_processes() == before


def _load_processes():
    pids = set()
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                if b"bench.load" in f.read():
                    pids.add(pid)
        except OSError:
            pass
    return pids


CXX_PEER_MISSING = cxxpeer.missing_reason()


@pytest.mark.parametrize("peer", [
    "python", pytest.param("cxx", marks=pytest.mark.skipif(CXX_PEER_MISSING is not None,
                                                          reason=str(CXX_PEER_MISSING)))])
def test_netns_puts_the_peer_on_another_host(tmp_path, capsys, peer):
    """--netns: the component (with omniNames) and the peer (either kind) in two namespaces
    joined by veth; the figures are measured as on one host, and the namespaces are gone
    after."""
    before = _namespaces()
    results = run(tmp_path, "--runtime", "embedded", "--cases", "main,cost", "--netns",
                  "--peer", peer)
    r = results["runtimes"]["embedded"]
    assert results["settings"]["netns"] is True and results["settings"]["peer_kind"] == peer
    assert r["latency"]["thpos_th"]["count"] > 0 and r["cost"]["on_execute_ms"]["count"] > 0
    assert r["resources"]["cpu_pct"] > 0 and r["peer_cpu_pct"] > 0
    assert "two network namespaces" in capsys.readouterr().out
    assert _namespaces() == before


def _namespaces():
    return set(os.listdir("/run/netns")) if os.path.isdir("/run/netns") else set()


@pytest.mark.skipif(CXX_PEER_MISSING is not None, reason=str(CXX_PEER_MISSING))
def test_every_case_with_the_cxx_peer(tmp_path, capsys):
    """--peer cxx: the C++ OpenRTM-aist peer (bench/cxx, opt-in: built by hand) on the four
    ports in every case; the report names it, and the floor measures against C++ too."""
    results = run(tmp_path, "--runtime", "embedded", "--peer", "cxx")
    assert results["errors"] == []
    assert results["settings"]["peer_kind"] == "cxx"
    assert results["machine"]["cxx_peer"]["openrtm_version"].startswith(("1.2", "2."))
    check_runtime(results["runtimes"]["embedded"])
    floor = results["orb_floor"]["cxx"]
    assert floor["client_cpu_us_per_call"] > 0 and floor["server_cpu_us_per_call"] > 0
    bare, deadline = (results["orb_floor"][k] for k in ("one_process_cxx",
                                                         "one_process_cxx_deadline"))
    assert (bare["call_timeout_ms"], deadline["call_timeout_ms"]) == (0, 100)
    assert bare["cpu_pct"] > 0 and deadline["cpu_pct"] > 0
    check_floor_against_peer(results["orb_floor"], "cxx")
    printed = capsys.readouterr().out
    version = results["machine"]["cxx_peer"]["openrtm_version"]
    assert "Peer: C++, OpenRTM-aist %s " % version in printed and "against C++" in printed
    assert "the puts made with a 100 ms deadline" in printed


def test_host_steal_is_a_share_of_the_machines_cpu_time():
    """/proc/stat's steal ticks over all its ticks between two reads (no guest may have
    any: then 0)."""
    first = procs.host_cpu_ticks()
    assert 0 <= first[0] <= first[1]
    assert procs.steal_pct((5, 1000), (15, 1200)) == pytest.approx(5.0)
    assert procs.steal_pct(first, first) == 0.0


def test_the_report_points_out_a_window_with_high_steal():
    """A window the hypervisor starved is named with its steal time; a quiet one is not."""
    def results(steal):
        return {"settings": {"rate_hz": 1000.0},
                "runtimes": {"embedded": {"resources": {"host_steal_pct": steal}}}}
    assert not any("steal" in line for line in report.details(results(0.4)))
    noted = [line for line in report.details(results(31.0)) if "steal" in line]
    assert len(noted) == 1 and "embedded 31 %" in noted[0]


def test_cxx_peer_recordings_file_round_trip(tmp_path):
    """bench.cxxpeer.load reads the layout bench_peer.cpp writes (no build needed)."""
    arrays = {"sent_seq": [1, 2, 3], "th_mono": [], "bad": [0, 4]}
    blob = bytearray(cxxpeer.MAGIC)
    for name, values in arrays.items():
        blob += name.encode().ljust(32, b"\0") + struct.pack("<q", len(values))
        blob += struct.pack("<%dq" % len(values), *values)
    path = tmp_path / "peer.bin"
    path.write_bytes(bytes(blob))
    loaded = cxxpeer.load(str(path))
    assert {k: v.tolist() for k, v in loaded.items()} == arrays
    path.write_bytes(bytes(blob[:-8]))
    with pytest.raises(ValueError, match="cut short"):
        cxxpeer.load(str(path))
    path.write_bytes(b"not a recording")
    with pytest.raises(ValueError, match="not a recordings file"):
        cxxpeer.load(str(path))


def test_cxx_peer_refused_with_a_reason_when_not_built(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv(cxxpeer.ENV_KEY, str(tmp_path / "no-such-peer"))
    with pytest.raises(SystemExit):
        cli.parse_args(["--peer", "cxx"])
    assert "bench/cxx/build.sh" in capsys.readouterr().err


@pytest.mark.parametrize("cpus, message", [
    ("0,x", "'x' is not a CPU number"),
    ("%d" % (max(os.sched_getaffinity(0)) + 1), "this machine lets the bench use CPUs")])
def test_cpu_affinity_refused_with_a_reason(capsys, cpus, message):
    with pytest.raises(SystemExit):
        cli.parse_args(["--cpu-affinity", cpus])
    assert message in capsys.readouterr().err
