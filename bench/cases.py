"""The benchmark cases, each with real processes on loopback.

- ``bare``: the bare absolute-deadline loop (:mod:`bench.bareloop`), the baseline;
- ``floor``: bare omniORBpy puts between two processes (:mod:`bench.floor`): the CPU any
  runtime on omniORBpy pays per data-port sample here;
- ``main``: the unmodified component (``python RH_HandCtrlWrapper.py -f rtc.conf``) with
  the peer (:mod:`bench.peer`, or with ``peer_kind`` "cxx" the C++ one of
  :mod:`bench.cxxpeer`) on all four data ports (flush subscriptions, so every
  cycle's JointGripVel is sent): ThPos->Th and JointVel->JointGripVel latency, CPU and
  memory from /proc, and the output timing (period of the JointGripVel time stamps the
  component writes each cycle);
- ``cost`` (:func:`instrumented`): the same component file run by :mod:`bench.host`,
  which records when each ``onExecute`` starts and how long it takes: the EC's timing
  (the actual period), the cycle cost, the ThPos->Th latency split at the cycle start;
  then the ``throughput`` steps in the same processes (``set_rate`` on its EC);
- ``instructions``: the user-space instructions per cycle of the component, the floor
  against the peer and the peer, each under callgrind (:mod:`bench.callgrind`).
"""
import contextlib
import dataclasses
import os
import sys
import time

import numpy as np

from bench import callgrind, cxxpeer, procs, profile, stats
from bench.procs import REPO, ProcSampler, env_for, write_rtc_conf
from bench.rtlink import Link, LinkError
from rh_lab import netns
from rh_lab.processes import (
    NamingService,
    Process,
    Processes,
    omninames_binary,
    port_open,
    wait_until,
)
from rtmlite import dataports

COMPONENT_NAME = "RH_HandCtrlWrapper.py"
COMPONENT_CLASS = "RH_HandCtrlWrapper"
INSTANCE = "RH_HandCtrlWrapper0"
PEER = "BenchPeer0"
# (writer, port, reader, port): the four data ports of the component, all to the peer.
CONNECTIONS = (("peer", "ThPos", "comp", "ThPos"), ("peer", "JointVel", "comp", "JointVel"),
               ("comp", "Th", "peer", "Th"), ("comp", "JointGripVel", "peer", "JointGripVel"))
# The peer writes at a rate slightly off the component's, so that the phase of its writes
# relative to the component's cycles sweeps the whole period about every 0.3 s: the
# latency then shows the wait for the next cycle as an unsynchronised producer sees it,
# not whatever fixed phase two equal-rate ECs happened to start with.
PEER_RATE_FACTOR = 0.997
SETTLE_S = 0.5       # after a set_rate, before its window


class CaseError(RuntimeError):
    """A case could not run; the message carries the tails of the processes' output."""


@dataclasses.dataclass
class Settings:
    duration: float = 20.0          # s per window at the nominal rate
    rate: float = 1000.0            # Hz
    throughput_rates: tuple = (500.0, 750.0, 1000.0, 1500.0, 2000.0, 3000.0, 4000.0)
    step_duration: float = 5.0      # s per throughput step
    jointnum: int = 6
    sample_interval: float = 1.0    # s between /proc samples
    profile_s: float = 0.0          # s of py-spy after the main window (0: none)
    subscription: str = "flush"     # of all four connections
    peer: bool = True               # False: no peer, no port connected (diagnostic)
    ec_priority: int = 0            # exec_cxt.periodic.priority of the component (0: none)
    chrt: int = 0                   # run the component and the peer under chrt -f N (0: no)
    chrt_bare: bool = False         # with chrt: the bare loop too
    warmup: float = 1.0             # s after activation before a window: first allocations, caches
    workdir: str = "."
    peer_python: str = sys.executable
    peer_kind: str = "python"       # "python": bench/peer.py on rtmlite; "cxx": bench/cxx
    peer_tcp_only: bool = False     # the peer publishes loopback TCP only (no giop:unix:)
    netns: bool = False             # component and peer on two network namespaces (veth)
    baseline_dir: str = ""          # runtime "baseline": the component, rtmlite, rtc.conf of this checkout
    callgrind: str = ""             # the process run under callgrind: "comp", "peer" or "floor"
    cpu_affinity: str = ""          # CPUs of every process: manager.cpu_affinity, else taskset


def _on_cpus(settings, argv):
    """argv run on settings.cpu_affinity's CPUs (every thread), for every process but the
    component, which gets ``manager.cpu_affinity`` (:func:`bench.procs.write_rtc_conf`).
    Not the peer's key: OpenRTM-aist C++ 2.1.0 binds the first N CPUs whatever the N
    numbers say, and only the threads created after it (docs/benchmarks.md)."""
    return ["taskset", "-c", settings.cpu_affinity] + argv if settings.cpu_affinity else argv


def _bare_run(settings, rate, duration, name):
    """Tick times of one bare-loop process (warm-up included)."""
    out = os.path.join(settings.workdir, name + ".npz")
    argv = _on_cpus(settings, [sys.executable, "-m", "bench.bareloop", "--rate", str(rate),
                               "--duration", str(duration), "--out", out])
    if settings.chrt and settings.chrt_bare:
        argv = ["chrt", "-f", str(settings.chrt)] + argv
    proc = Process(argv,
                   env=env_for("embedded"), cwd=REPO, name=name)
    try:
        proc.popen.wait(duration * 3 + 60)
    finally:
        proc.stop()
    if proc.popen.returncode != 0:
        raise CaseError("bare loop failed:\n" + proc.output()[-2000:])
    with np.load(out) as data:
        return data["ticks"], float(data["cpu_s"]), float(data["wall_s"])


def bare(settings, throughput=False):
    """The baseline loop in its own process for settings.duration at settings.rate; with
    throughput, also at each throughput rate for settings.step_duration (the machine's
    limit for the throughput criterion)."""
    ticks, cpu_s, wall_s = _bare_run(settings, settings.rate, settings.duration + settings.warmup,
                                     "bare")
    ticks = ticks[ticks >= ticks[0] + int(settings.warmup * 1e9)]
    result = {"timing": stats.period_stats(ticks, settings.rate),
              "resources": {"cpu_pct": cpu_s / wall_s * 100.0},
              "loadavg_after": list(os.getloadavg())}
    if throughput:
        windows, all_ticks = [], []
        for rate in settings.throughput_rates:
            ticks, _, _ = _bare_run(settings, rate, settings.step_duration + SETTLE_S,
                                    "bare-%g" % rate)
            ticks = ticks[ticks >= ticks[0] + int(SETTLE_S * 1e9)]
            windows.append((rate, int(ticks[0]), int(ticks[-1]) + 1))
            all_ticks.append(ticks)
        result["throughput"] = throughput_result(np.concatenate(all_ticks), windows)
    return result


def floor(settings, calls=2):
    """bench.floor: CPU per bare omniORBpy put, made and served, at settings.rate x calls,
    over the Unix-domain transport (what the project's rtc.conf publishes) and over TCP.
    With the C++ peer (``peer_kind`` "cxx") also ``cxx``: the Python side against the
    C++ counterpart of bench/cxx/floor.cpp (a Python client putting to a C++ servant,
    a C++ client putting to a Python servant), the C++ peer's call pattern. With either
    peer ``against_peer``: the same ports in one process against the peer itself, and
    ``against_peer_batched``: the same with each cycle's two puts sent together."""
    result = _floor(settings, calls, unix=True)
    result["tcp"] = _floor(settings, calls, unix=False)
    result["against_peer"] = _floor_against_peer(settings)
    result["against_peer_batched"] = _floor_against_peer(settings, batched=True)
    if settings.peer_kind == "cxx":
        result["one_process_cxx"] = _floor_one_process(settings, calls)
        result["one_process_cxx_deadline"] = _floor_one_process(
            settings, calls, call_timeout_ms=round(dataports.SYNC_CALL_TIMEOUT * 1000))
        made = _floor(settings, calls, unix=True, server="cxx")
        served = _floor(settings, calls, unix=True, client="cxx")
        client_us, server_us = made["client_cpu_us_per_call"], served["server_cpu_us_per_call"]
        result["cxx"] = {"transport": "unix", "peer": "cxx", "calls_per_s": made["calls_per_s"],
                         "client_cpu_us_per_call": client_us, "server_cpu_us_per_call": server_us,
                         "cxx_client_cpu_us_per_call": served["client_cpu_us_per_call"],
                         "cxx_server_cpu_us_per_call": made["server_cpu_us_per_call"],
                         "four_ports_cpu_pct": 2 * (client_us + server_us) * settings.rate / 1e4}
    return result


def _floor_one_process(settings, calls, call_timeout_ms=0):
    """``bench.floor both`` between two C++ processes of bench/cxx/floor.cpp: one Python
    process serving `calls` puts per cycle from a C++ caller at the peer's rate and making
    `calls` per cycle to a C++ servant -- the component's four ports and nothing else,
    in one process as the component has them; the puts made with a deadline of
    call_timeout_ms (0: none), as the component's flush puts have one."""
    work = settings.workdir
    sink_ior, own_ior = (os.path.join(work, "floor1-%s.ior" % n) for n in ("sink", "own"))
    for stale in (sink_ior, own_ior):   # of an earlier call in the same directory
        if os.path.exists(stale):
            os.remove(stale)
    duration = min(settings.duration, 20.0)
    started = Processes(env=env_for("embedded"), cwd=REPO)
    try:
        started.start(_floor_argv(settings, "cxx", "serve", sink_ior) + ["--unix"], name="floor1-sink")
        own = started.start(_on_cpus(settings, _floor_both_argv(
            settings, own_ior, [sink_ior], duration, calls, call_timeout_ms)),
            name="floor1-python")
        wait_until(lambda: os.path.exists(own_ior) or not own.alive(), 30,
                   what="bench.floor both's IOR")
        started.start(_floor_argv(settings, "cxx", "call", own_ior) + [
            "--rate", str(settings.rate * PEER_RATE_FACTOR), "--duration", str(duration + 2),
            "--calls", str(calls), "--steady"], name="floor1-caller")
        own.popen.wait(duration * 3 + 30)
        output = own.output()
    finally:
        started.stop_all()
    result = _floor_both_result(output, calls, settings.rate)
    result.update(peer="cxx", call_timeout_ms=call_timeout_ms)
    return result


def _floor_both_argv(settings, own_ior, sink_iors, duration, calls, call_timeout_ms,
                     batched=False):
    """``bench.floor both`` serving at own_ior and putting `calls` times a cycle to each
    sink of sink_iors (IOR files), over Unix-domain sockets."""
    return [sys.executable, "-m", "bench.floor", "both", "--ior-file", own_ior,
            *[arg for path in sink_iors for arg in ("--peer-ior-file", path)], "--unix",
            "--rate", str(settings.rate), "--duration", str(duration), "--calls", str(calls),
            "--call-timeout", str(call_timeout_ms)] + ["--batched"] * batched


def _floor_both_result(output, calls_per_cycle, rate):
    """The figures of one ``bench.floor both`` run from what it printed."""
    try:
        used, loop_used, count, served = output.split()[-4:]
        used, loop_used, cycles = float(used), float(loop_used), int(count) / calls_per_cycle
    except ValueError:
        raise CaseError("bench.floor both failed:\n" + output[-2000:]) from None
    # the process's CPU over its loop (process_time: the ORB thread's serving included)
    wall = cycles / rate
    return {"transport": "unix", "calls_per_cycle": calls_per_cycle,
            "served_per_cycle": int(served) / cycles,
            "cpu_pct": used / wall * 100.0, "cpu_us_per_cycle": used / cycles * 1e6,
            "loop_thread_cpu_pct": loop_used / wall * 100.0,
            "other_threads_cpu_pct": (used - loop_used) / wall * 100.0}


def _instrument_at_start(settings, name):
    """Whether the process run under callgrind is instrumented from its start: the C++
    peer only (:func:`bench.callgrind.prefix`)."""
    return name == "peer" and settings.peer_kind == "cxx"


def _call_timeout(settings):
    """The connectors' call timeout: OpenRTM's default (None), or a long one while a
    process runs under callgrind."""
    return callgrind.CALL_TIMEOUT_S if settings.callgrind else None


def _floor_against_peer(settings, batched=False, during=None):
    """``bench.floor both`` connected to the peer itself (settings.peer_kind): the Python
    process serves the peer's ThPos and JointVel puts and puts once a cycle to each of its
    Th and JointGripVel InPorts, with the flush puts' deadline -- the component's four
    ports against the component's own peer (its reply times, its put timing), with no
    runtime or component between. The peer's CPU over the same loop comes with it, as
    the main window's does. batched: the cycle's two puts sent before either reply is
    awaited (the one batching of flush writes omniORB offers). during: called with the
    floor's process once the peer puts to it and its sinks are published."""
    work = settings.workdir
    own_ior = os.path.join(work, "floorpeer-own.ior")
    sink_iors = {name: os.path.join(work, "floorpeer-%s.ior" % name)
                 for name in ("Th", "JointGripVel")}
    for stale in [own_ior, *sink_iors.values()]:
        if os.path.exists(stale):
            os.remove(stale)
    duration = min(settings.duration, 20.0)
    timeout_ms = round((_call_timeout(settings) or dataports.SYNC_CALL_TIMEOUT) * 1000)
    naming = NamingService().start()
    started, link = Processes(env=env_for("embedded"), cwd=REPO), None
    try:
        conf = write_rtc_conf(os.path.join(work, "floorpeer-peer.conf"), naming.address,
                              settings.rate * PEER_RATE_FACTOR, component=False)
        peer = started.start(_on_cpus(settings, _peer_argv(settings, conf, _peer_out(
            settings, "floorpeer"))), name="floorpeer-peer")
        argv = _floor_both_argv(settings, own_ior, sink_iors.values(), duration, 1, timeout_ms,
                                batched)
        if settings.callgrind == "floor":
            argv = callgrind.prefix(settings.workdir, False) + argv
        own = started.start(_on_cpus(settings, argv), name="floorpeer-python")
        wait_until(lambda: os.path.exists(own_ior) or not own.alive(), 30,
                   what="bench.floor both's IOR")
        with open(own_ior, encoding="ascii") as f:
            published = {"dataport.corba_cdr.inport_ior": f.read()}
        link = Link(naming.address)
        rtc = link.resolve(PEER)
        for name in ("ThPos", "JointVel"):
            link.attach(rtc, name, published, call_timeout=_call_timeout(settings))
        link.activate(rtc)
        peer_cpu0, wall0 = procs.proc_cpu_s(peer.pid), time.monotonic()
        host0 = procs.host_cpu_ticks()
        for name, path in sink_iors.items():
            ior = link.attach(rtc, name).get("dataport.corba_cdr.inport_ior")
            if not ior:
                raise CaseError("the peer's %s published no InPort IOR" % name)
            with open(path + ".tmp", "w", encoding="ascii") as f:
                f.write(ior)
            os.replace(path + ".tmp", path)
        if during is not None:
            during(own)
        own.popen.wait(duration * 3 + 30)
        peer_cpu = (procs.proc_cpu_s(peer.pid) - peer_cpu0) / (time.monotonic() - wall0)
        steal = procs.steal_pct(host0, procs.host_cpu_ticks())
        output = own.output()
    except LinkError as err:
        raise CaseError("floor against the peer: %s" % err) from err
    finally:
        if link is not None:
            link.close()
        started.stop_all()
        naming.stop()
    result = _floor_both_result(output, calls_per_cycle=2, rate=settings.rate)
    result.update(peer=settings.peer_kind, call_timeout_ms=timeout_ms, batched=batched,
                  peer_cpu_pct=peer_cpu * 100.0, host_steal_pct=steal)
    return result


def _floor_argv(settings, side, command, ior):
    if side == "cxx":
        return _on_cpus(settings, [cxxpeer.floor_executable(), command, "--ior-file", ior])
    return _on_cpus(settings, [sys.executable, "-m", "bench.floor", command, "--ior-file", ior])


def _floor(settings, calls, unix, server="python", client="python"):
    ior = os.path.join(settings.workdir, "floor-%s-%s-%s.ior" % (
        "unix" if unix else "tcp", server, client))
    env = env_for("embedded")
    server_proc = Process(_floor_argv(settings, server, "serve", ior) + ["--unix"] * unix, env=env,
                          cwd=REPO, name="floor-serve")
    try:
        deadline = time.monotonic() + 30
        while not os.path.exists(ior):
            if not server_proc.alive() or time.monotonic() > deadline:
                raise CaseError("floor server did not start:\n" + server_proc.output()[-2000:])
            time.sleep(0.05)
        duration = min(settings.duration, 20.0)
        time.sleep(0.2)  # the server finishes start-up (its CPU so far is not the calls')
        server_cpu0 = procs.proc_cpu_s(server_proc.pid)
        client_proc = Process(_floor_argv(settings, client, "call", ior) + [
            "--rate", str(settings.rate), "--duration", str(2 * duration),
            "--calls", str(calls)], env=env, cwd=REPO, name="floor-call")
        client_proc.popen.wait(duration * 6 + 30)
        output = client_proc.output()
        client_proc.stop()
        server_cpu = procs.proc_cpu_s(server_proc.pid) - server_cpu0
    finally:
        server_proc.stop()
    try:
        alone, with_calls, count = output.split()[-3:]
        alone, with_calls, count = float(alone), float(with_calls), int(count)
    except ValueError:
        raise CaseError("floor client failed:\n" + output[-2000:]) from None
    client_us = (with_calls - alone) / count * 1e6
    server_us = server_cpu / count * 1e6   # it served nothing else
    return {"transport": "unix" if unix else "tcp", "calls_per_s": settings.rate * calls,
            "server": server, "client": client,
            "loop_alone_cpu_pct": alone / duration * 100.0,
            "client_cpu_us_per_call": client_us, "server_cpu_us_per_call": server_us,
            # the component at the nominal rate: 2 puts made (Th, JointGripVel), 2 served
            "four_ports_cpu_pct": 2 * (client_us + server_us) * settings.rate / 1e4}


def _peer_out(settings, tag):
    """Where the peer of the run tagged `tag` writes its recordings."""
    return os.path.join(settings.workdir, "%s-peer.%s" % (
        tag, "bin" if settings.peer_kind == "cxx" else "npz"))


def _peer_argv(settings, conf, out):
    """The command line of the peer process (settings.peer_kind), recordings to out."""
    if settings.peer_kind == "cxx":
        return cxxpeer.argv(conf, out, settings.jointnum)
    return [settings.peer_python, "-m", "bench.peer", "-f", conf, "--out", out,
            "--jointnum", str(settings.jointnum)]


class Session:
    """omniNames, the peer and a component process, connected on all four ports and
    active; ``stop()`` ends them (the peer writes its recordings) and returns those."""

    def __init__(self, settings, runtime, python, tag, host_out=None, host_capacity=0):
        self.settings, self.runtime, self.python, self.tag = settings, runtime, python, tag
        self.host_out, self.host_capacity = host_out, host_capacity
        self.procs = []
        self.naming = self.link = self.lab = self.peer = None
        self.peer_out = _peer_out(settings, tag)

    def _start(self, argv, env, name, host=None, cwd=REPO):
        if name == self.settings.callgrind:     # valgrind runs the program, in the host
            argv = callgrind.prefix(self.settings.workdir,
                                    _instrument_at_start(self.settings, name)) + argv
        if host is not None:
            argv = host.command(argv)
        if self.settings.chrt:      # every thread of the process, the ORB's too
            argv = ["chrt", "-f", str(self.settings.chrt)] + argv
        if name != "comp":          # the component binds itself: manager.cpu_affinity
            argv = _on_cpus(self.settings, argv)
        proc = Process(argv, env=env, cwd=cwd, name="%s-%s" % (self.tag, name))
        self.procs.append(proc)
        return proc

    def _hosts(self):
        """(naming address, component host, peer host): loopback and None, None; or with
        --netns two hosts of a lab joined by veth, omniNames on the component's."""
        if not self.settings.netns:
            self.naming = NamingService().start()
            return self.naming.address, None, None
        try:
            self.lab = netns.Lab(["comp", "peer"], controller=True).create()
        except netns.NetnsError as err:
            raise CaseError("--netns: cannot create the namespaces: %s" % err) from err
        comp = self.lab["comp"]
        logdir = os.path.join(self.settings.workdir, self.tag + "-omninames")
        os.makedirs(logdir, exist_ok=True)
        self._start([omninames_binary(), "-start", "2809", "-logdir", logdir, "-ORBendPoint",
                     "giop:tcp:%s:2809" % comp.address], None, "omniNames", comp)
        wait_until(lambda: port_open(2809, comp.address), 10, what="omniNames in the lab")
        return "%s:2809" % comp.address, comp, self.lab["peer"]

    def start(self):
        s = self.settings
        workdir = s.workdir
        naming, comp_host, peer_host = self._hosts()
        peer_endpoint = peer_host.address if peer_host else (
            "127.0.0.1" if s.peer_tcp_only else None)
        peer_conf = write_rtc_conf(os.path.join(workdir, self.tag + "-peer.conf"), naming,
                                   s.rate * PEER_RATE_FACTOR, component=False,
                                   endpoint=peer_endpoint)
        if s.peer:
            self.peer = self._start(_peer_argv(s, peer_conf, self.peer_out), env_for("embedded"),
                                    "peer", peer_host)
        # "baseline": the same runtime from another checkout (its directory first on the
        # path and as the working directory, which `python -m` puts before PYTHONPATH)
        code = s.baseline_dir if self.runtime == "baseline" else REPO
        comp_conf = write_rtc_conf(os.path.join(workdir, self.tag + "-comp.conf"), naming,
                                   s.rate, ec_priority=s.ec_priority,
                                   endpoint=comp_host and comp_host.address, checkout=code,
                                   cpu_affinity=s.cpu_affinity)
        component = os.path.join(code, COMPONENT_NAME)
        env = env_for("embedded" if self.runtime == "baseline" else self.runtime)
        env["PYTHONPATH"] = code
        if self.host_out:
            argv = [self.python, "-m", "bench.host", "--component", component,
                    "--class", COMPONENT_CLASS, "--capacity", str(self.host_capacity),
                    "--out", self.host_out, "--", "-f", comp_conf]
        else:
            argv = [self.python, component, "-f", comp_conf]
        self.comp = self._start(argv, env, "comp", comp_host, cwd=code)
        try:
            self.link = Link(naming)
            refs = {"comp": self.link.resolve(INSTANCE)}
            if s.peer:
                refs["peer"] = self.link.resolve(PEER)
                for writer, out_port, reader, in_port in CONNECTIONS:
                    self.link.connect(refs[writer], out_port, refs[reader], in_port,
                                      s.subscription, _call_timeout(s))
                self.link.activate(refs["peer"])
            self.link.activate(refs["comp"])
        except LinkError as err:
            raise CaseError("%s: %s\n%s" % (self.tag, err, self.outputs())) from err
        self.refs = refs
        return self

    def outputs(self, tail=1500):
        return "\n".join("--- %s (exit %s):\n%s" % (" ".join(p.argv[:3]), p.popen.poll(),
                                                     p.output()[-tail:]) for p in self.procs)

    def check_alive(self):
        dead = [p for p in self.procs if not p.alive()]
        if dead:
            raise CaseError("%s: a process ended during the run\n%s" % (self.tag, self.outputs()))

    def stop(self):
        """Stop everything; the peer's recordings (dict of arrays) or None if it wrote none."""
        if self.link is not None:
            self.link.close()
        for proc in reversed(self.procs):
            proc.stop()
        if self.naming is not None:
            self.naming.stop()
        if self.lab is not None:
            self.lab.close()
        if not os.path.exists(self.peer_out):
            return None
        if self.settings.peer_kind == "cxx":
            return cxxpeer.load(self.peer_out)
        with np.load(self.peer_out) as data:
            return {key: data[key] for key in data.files}

    def __enter__(self):
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc):
        self.recordings = self.stop()


def _window(values, by, start_ns, end_ns):
    keep = (by >= start_ns) & (by < end_ns)
    return values[keep]


def analyse_window(rec, start_ns, end_ns, rate):
    """Output timing (the period of the component's JointGripVel stamps, and of their
    arrivals at the peer) and latency of the samples sent within [start_ns, end_ns)
    (wall clock)."""
    stamps = _window(rec["jgv_stamp"], rec["jgv_stamp"], start_ns, end_ns)
    arrivals = _window(rec["jgv_wall"], rec["jgv_stamp"], start_ns, end_ns)
    sent = (rec["sent_wall"] >= start_ns) & (rec["sent_wall"] < end_ns)
    sent_seq, sent_mono, sent_wall = (rec[key][sent] for key in ("sent_seq", "sent_mono",
                                                                  "sent_wall"))
    # JointVel -> the component's JointGripVel stamp -> arrival at the peer
    jseq, jstamp = stats.first_arrivals(rec["jgv_seq"], rec["jgv_stamp"])
    jidx = np.searchsorted(jseq, sent_seq)
    ok = jidx < len(jseq)
    ok[ok] = jseq[jidx[ok]] == sent_seq[ok]
    return {
        "output_timing": stats.period_stats(stamps, rate),
        "output_timing_at_peer": stats.period_stats(np.sort(arrivals), rate),
        "latency": {
            "thpos_th": stats.match_latency(sent_seq, sent_mono, rec["th_seq"], rec["th_mono"]),
            "jointvel_jointgripvel": stats.match_latency(sent_seq, sent_mono, rec["jgv_seq"],
                                                         rec["jgv_mono"]),
            "jointvel_to_component_stamp": stats.latency_stats(sent_wall[ok], jstamp[jidx[ok]]),
            "component_stamp_to_peer": stats.latency_stats(stamps, arrivals),
        },
    }


def main(settings, runtime, python):
    """The unmodified component: latency, output timing, CPU and memory over one window."""
    session = Session(settings, runtime, python, runtime + "-main")
    with session:
        time.sleep(settings.warmup)
        session.check_alive()
        names = profile.thread_names(session.comp.pid)
        sampler = ProcSampler(session.comp.pid, settings.sample_interval, names)
        peer = ProcSampler(session.peer.pid, settings.duration) if settings.peer else None
        with contextlib.ExitStack() as window:
            for s in (sampler, peer):
                if s is not None:
                    window.enter_context(s)
            start, host0 = time.time_ns(), procs.host_cpu_ticks()
            time.sleep(settings.duration)
            end, host1 = time.time_ns(), procs.host_cpu_ticks()
        session.check_alive()
        profiled = None
        if settings.profile_s > 0:
            raw = os.path.join(settings.workdir, "%s-py-spy.txt" % runtime)
            if profile.record(session.comp.pid, settings.profile_s, raw):
                profiled = profile.summarize(raw, settings.profile_s, profile.RATE)
    rec = session.recordings
    if rec is not None:
        result = analyse_window(rec, start, end, settings.rate)
        result["peer_rejected_samples"] = int(rec["bad"].sum())
    elif settings.peer:
        raise CaseError("%s: the peer wrote no recordings\n%s" % (session.tag, session.outputs()))
    else:
        result = {}
    resources = sampler.result()
    if "series" in resources:
        series = resources.pop("series")
        # the slope of the second half: the first holds the one-off growth of caches
        # and pymalloc arenas, which a linear fit over the whole window extrapolates
        resources["rss_growth_kib_per_h"] = stats.rss_growth(series["t_s"], series["rss_kib"],
                                                             skip_s=settings.duration / 2)
        resources["rss_growth_kib"] = float(series["rss_kib"][-1] - series["rss_kib"][0])
        resources["rss_series"] = series
    rate = result.get("output_timing", {}).get("achieved_rate_hz")
    if rate and "cpu_pct" in resources:   # comparable between windows of different loads
        resources["cpu_us_per_cycle"] = resources["cpu_pct"] / 100.0 / rate * 1e6
    resources["host_steal_pct"] = procs.steal_pct(host0, host1)
    result["resources"] = resources
    if peer is not None:
        result["peer_cpu_pct"] = peer_cpu = peer.result().get("cpu_pct")
        if peer_cpu and "cpu_pct" in resources:   # steadier than either across host states
            resources["cpu_per_peer_cpu"] = resources["cpu_pct"] / peer_cpu
    result["loadavg_after"] = list(os.getloadavg())
    if profiled is not None:
        result["profile"] = profiled
    return result


INSTRUCTION_SUBJECTS = ("comp", "floor", "peer")
"""What ``instructions`` counts: the component (on rtmlite), the floor against the peer,
the peer; with --baseline also "baseline", the component of that checkout."""


def instructions(settings):
    """User-space instructions per cycle under callgrind of each of INSTRUCTION_SUBJECTS
    against the peer (settings.peer_kind), fitted over callgrind.RATES (windows of at
    most 10 s): {subject: {per_cycle, per_second, points: [[Hz, instructions/s], ...]}}."""
    reason = callgrind.available()
    if reason:
        raise CaseError("callgrind: %s" % reason)
    window = min(settings.duration, 10.0)
    result = {}
    for subject in INSTRUCTION_SUBJECTS + ("baseline",) * bool(settings.baseline_dir):
        points = []
        for rate in callgrind.RATES:
            workdir = os.path.join(settings.workdir, "callgrind-%s-%g" % (subject, rate))
            os.makedirs(workdir, exist_ok=True)
            one = dataclasses.replace(settings, rate=rate, workdir=workdir,
                                      callgrind="comp" if subject == "baseline" else subject,
                                      duration=window + callgrind.SETTLE_S + 5.0)
            counted, seconds = _count(one, subject, window)
            points.append([rate, counted / seconds])
        per_cycle, per_second = callgrind.fit(points)
        result[subject] = {"per_cycle": per_cycle, "per_second": per_second, "points": points}
    return result


def _count(settings, subject, window):
    """(instructions, seconds) of one window of the subject under callgrind."""
    measured = {}

    def count(process):
        measured["value"] = callgrind.window(process.pid, settings.workdir, window)

    if subject == "floor":
        _floor_against_peer(settings, during=count)
    else:
        runtime = "baseline" if subject == "baseline" else "embedded"
        with Session(settings, runtime, sys.executable, "callgrind-" + subject) as session:
            time.sleep(settings.warmup)
            session.check_alive()
            count(session.peer if subject == "peer" else session.comp)
            session.check_alive()
    return measured["value"]


def instrumented(settings, runtime, python, throughput=True):
    """The component run by bench.host: EC tick timing, onExecute cost and the ThPos->Th
    latency split over one window at the nominal rate; then the throughput steps."""
    rates = settings.throughput_rates if throughput else ()
    capacity = int((settings.warmup + settings.duration) * settings.rate * 1.1 + sum(
        (SETTLE_S + settings.step_duration) * rate * 1.1 for rate in rates)) + 1000
    out = os.path.join(settings.workdir, runtime + "-host.npz")
    session = Session(settings, runtime, python, runtime + "-host", host_out=out,
                      host_capacity=capacity)
    steps = []
    with session:
        time.sleep(settings.warmup)
        sampler = ProcSampler(session.comp.pid, settings.duration,
                              profile.thread_names(session.comp.pid))
        with sampler:
            start = time.monotonic_ns()
            time.sleep(settings.duration)
            end = time.monotonic_ns()
        session.check_alive()
        for rate in rates:
            session.link.set_rate(session.refs["comp"], rate)
            time.sleep(min(SETTLE_S, settings.step_duration))
            w0 = time.monotonic_ns()
            time.sleep(settings.step_duration)
            steps.append((rate, w0, time.monotonic_ns()))
        session.check_alive()
        with open(out + ".dump", "w"):
            pass
        deadline = time.monotonic() + 30
        while not os.path.exists(out):
            session.check_alive()
            if time.monotonic() > deadline:
                raise CaseError("%s: no onExecute records\n%s" % (session.tag, session.outputs()))
            time.sleep(0.05)
    with np.load(out) as data:
        host = {key: data[key] for key in data.files}
    result = {"loadavg_after": list(os.getloadavg()), "records": int(len(host["starts"]))}
    keep = (host["starts"] >= start) & (host["starts"] < end)
    window = {key: values[keep] for key, values in host.items()}
    result["timing"] = stats.period_stats(window["starts"], settings.rate)
    result["cost"] = cost_result(window, settings.rate)
    result["cost"].update(ec_thread_split(sampler.result(), window, start, end))
    if session.recordings is not None:
        result["latency_split"] = latency_split(session.recordings, window["starts"])
    if throughput:
        result["throughput"] = throughput_result(host["starts"], steps)
    return result


def cost_result(window, rate):
    """onExecute durations, split into OutPort.write, InPort.isNew/read and the rest."""
    summary = stats.summary_ms(window["costs"])
    out = {"on_execute_ms": summary,
           "on_execute_p99_pct_of_period": summary["p99"] * rate / 10.0,
            "in_port_writes_ms": stats.summary_ms(window["writes"]),
            "in_port_reads_ms": stats.summary_ms(window["reads"]),
           "rest_ms": stats.summary_ms(window["costs"] - window["writes"] - window["reads"])}
    if "cpu" in window:     # a baseline checkout's bench.host may not record it
        out["on_execute_cpu_ms"] = stats.summary_ms(window["cpu"])
    return out


def ec_thread_split(resources, window, start_ns, end_ns):
    """The EC thread's CPU per cycle over the window, and how much of it onExecute used
    (bench.host's thread CPU clock) -- the rest is the EC's own: its loop, the sleep and
    wake-up, the callbacks around onExecute."""
    threads = [t for t in resources.get("threads", []) if ".ec" in t["name"]]
    cycles = len(window["starts"])
    if not threads or not cycles or "cpu" not in window:
        return {}
    span_s = (end_ns - start_ns) / 1e9
    ec_us = threads[0]["cpu_pct"] / 100.0 * span_s / cycles * 1e6
    on_execute_us = float(window["cpu"].mean()) / 1e3
    return {"ec_thread_cpu_us_per_cycle": ec_us, "on_execute_cpu_us_mean": on_execute_us,
            "ec_outside_on_execute_cpu_us": ec_us - on_execute_us,
            "process_cpu_pct": resources.get("cpu_pct"),
            "threads": resources.get("threads", [])}


def throughput_result(starts, windows, limit_pct=10.0, kept_pct=99.0):
    """Per step: achieved rate and p99 period error of the ticks; the limit (the benchmark's
    criterion) is the highest rate that passes, ``limit_contiguous_hz`` the highest of the
    unbroken run of passing steps from the lowest (None when none passes);
    ``rate_kept_hz`` the highest rate still delivered at >= kept_pct % of its cycles."""
    steps = []
    for rate, w0, w1 in windows:
        timing = stats.period_stats(starts[(starts >= w0) & (starts < w1)], rate)
        ok = "error" not in timing and timing["error_p99_pct"] < limit_pct
        steps.append({"rate_hz": rate, "ok": bool(ok),
                      **{k: timing.get(k) for k in ("achieved_rate_hz", "error_p99_pct",
                                                    "overrun_pct", "mean_period_error_pct")},
                      "period_p99_ms": timing.get("period_ms", {}).get("p99")})
    passing = [s["rate_hz"] for s in steps if s["ok"]]
    contiguous = None
    for step in steps:
        if not step["ok"]:
            break
        contiguous = step["rate_hz"]
    kept = [s["rate_hz"] for s in steps
            if (s["achieved_rate_hz"] or 0) >= s["rate_hz"] * kept_pct / 100.0]
    return {"criterion": "p99 |period - nominal| < %g %% of the period" % limit_pct,
            "steps": steps, "limit_hz": max(passing) if passing else None,
            "limit_contiguous_hz": contiguous,
            "rate_kept_criterion": "achieved rate >= %g %% of the set rate" % kept_pct,
            "rate_kept_hz": max(kept) if kept else None}


def latency_split(rec, starts):
    """ThPos->Th split at the start of the component cycle that forwarded the sample (the
    host's onExecute start times and the peer's clock are both CLOCK_MONOTONIC):
    ``wait`` = sent -> that cycle's start (the periodic schedule), ``reaction`` = cycle
    start -> Th at the peer (the runtime's and the component's work and the transport)."""
    seq, arrival = stats.first_arrivals(rec["th_seq"], rec["th_mono"])
    sent_idx = np.searchsorted(rec["sent_seq"], seq)
    ok = (sent_idx < len(rec["sent_seq"])) & (arrival > starts[0]) & (arrival <= starts[-1])
    ok[ok] = rec["sent_seq"][sent_idx[ok]] == seq[ok]
    arrival, sent = arrival[ok], rec["sent_mono"][sent_idx[ok]]
    cycle = starts[np.searchsorted(starts, arrival) - 1]
    return {"thpos_th": stats.latency_stats(sent, arrival),
            "wait_for_cycle": stats.latency_stats(sent, cycle),
            "reaction": stats.latency_stats(cycle, arrival)}
