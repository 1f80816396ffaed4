"""The benchmark cases, each with real processes on loopback.

- ``bare``: the bare absolute-deadline loop (:mod:`bench.bareloop`), the baseline;
- ``main``: the unmodified component (``python RH_HandCtrlWrapper.py -f rtc.conf``) with
  the peer (:mod:`bench.peer`) on all four data ports (flush subscriptions, so every
  cycle's JointGripVel is sent): period from the JointGripVel time stamps the component
  writes each cycle, ThPos->Th and JointVel->JointGripVel latency, CPU and memory from
  /proc; then the ``throughput`` steps in the same processes (``set_rate`` on its EC);
- ``cost``: the same component file run by :mod:`bench.host`, which times each
  ``onExecute``; the same peer and connections.
"""
import dataclasses
import os
import sys
import time

import numpy as np

from bench import stats
from bench.procs import REPO, NamingService, Process, ProcSampler, env_for, write_rtc_conf
from bench.rtlink import Link, LinkError

COMPONENT_FILE = os.path.join(REPO, "RH_HandCtrlWrapper.py")
COMPONENT_CLASS = "RH_HandCtrlWrapper"
INSTANCE = "RH_HandCtrlWrapper0"
PEER = "BenchPeer0"
# (writer, port, reader, port): the four data ports of the component, all to the peer.
CONNECTIONS = (("peer", "ThPos", "comp", "ThPos"), ("peer", "JointVel", "comp", "JointVel"),
               ("comp", "Th", "peer", "Th"), ("comp", "JointGripVel", "peer", "JointGripVel"))
WARMUP_S = 1.0       # after activation, before any window: imports, first allocations, caches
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
    workdir: str = "."
    peer_python: str = sys.executable


def bare(settings):
    """The baseline loop in its own process for settings.duration at settings.rate."""
    out = os.path.join(settings.workdir, "bare.npz")
    proc = Process([sys.executable, "-m", "bench.bareloop", "--rate", str(settings.rate),
                    "--duration", str(settings.duration + WARMUP_S), "--out", out],
                   env=env_for("embedded"), name="bare")
    try:
        proc.popen.wait(settings.duration * 3 + 60)
    finally:
        proc.stop()
    if proc.popen.returncode != 0:
        raise CaseError("bare loop failed:\n" + proc.output()[-2000:])
    data = np.load(out)
    ticks = data["ticks"]
    ticks = ticks[ticks >= ticks[0] + int(WARMUP_S * 1e9)]
    return {"timing": stats.period_stats(ticks, settings.rate),
            "resources": {"cpu_pct": float(data["cpu_s"] / data["wall_s"] * 100.0)}}


class Session:
    """omniNames, the peer and a component process, connected on all four ports and
    active; ``stop()`` ends them (the peer writes its recordings) and returns those."""

    def __init__(self, settings, runtime, python, tag, host_out=None, host_count=0):
        self.settings, self.runtime, self.python, self.tag = settings, runtime, python, tag
        self.host_out, self.host_count = host_out, host_count
        self.procs = []
        self.naming = self.link = None
        self.peer_out = os.path.join(settings.workdir, "%s-peer.npz" % tag)

    def _start(self, argv, env, name):
        proc = Process(argv, env=env, cwd=REPO, name="%s-%s" % (self.tag, name))
        self.procs.append(proc)
        return proc

    def start(self):
        s = self.settings
        self.naming = NamingService().start()
        workdir = s.workdir
        peer_conf = write_rtc_conf(os.path.join(workdir, self.tag + "-peer.conf"),
                                   self.naming.address, s.rate, component=False)
        comp_conf = write_rtc_conf(os.path.join(workdir, self.tag + "-comp.conf"),
                                   self.naming.address, s.rate)
        self.peer = self._start([s.peer_python, "-m", "bench.peer", "-f", peer_conf,
                                 "--out", self.peer_out, "--jointnum", str(s.jointnum)],
                                env_for("embedded"), "peer")
        if self.host_out:
            argv = [self.python, "-m", "bench.host", "--component", COMPONENT_FILE,
                    "--class", COMPONENT_CLASS, "--count", str(self.host_count),
                    "--out", self.host_out, "--", "-f", comp_conf]
        else:
            argv = [self.python, COMPONENT_FILE, "-f", comp_conf]
        self.comp = self._start(argv, env_for(self.runtime), "comp")
        try:
            self.link = Link(self.naming.address)
            refs = {"peer": self.link.resolve(PEER), "comp": self.link.resolve(INSTANCE)}
            for writer, out_port, reader, in_port in CONNECTIONS:
                self.link.connect(refs[writer], out_port, refs[reader], in_port)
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
        if not os.path.exists(self.peer_out):
            return None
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
    """Period (from the component's JointGripVel stamps and from their arrival times at the
    peer) and latency of the samples sent within [start_ns, end_ns) (wall clock)."""
    stamps = _window(rec["jgv_stamp"], rec["jgv_stamp"], start_ns, end_ns)
    arrivals = _window(rec["jgv_wall"], rec["jgv_stamp"], start_ns, end_ns)
    sent = (rec["sent_wall"] >= start_ns) & (rec["sent_wall"] < end_ns)
    sent_seq, sent_mono, sent_wall = rec["sent_seq"][sent], rec["sent_mono"][sent], rec["sent_wall"][sent]
    # JointVel -> the component's JointGripVel stamp -> arrival at the peer
    jseq, jstamp = stats.first_arrivals(rec["jgv_seq"], rec["jgv_stamp"])
    jidx = np.searchsorted(jseq, sent_seq)
    ok = jidx < len(jseq)
    ok[ok] = jseq[jidx[ok]] == sent_seq[ok]
    return {
        "timing": stats.period_stats(stamps, rate),
        "timing_at_peer": stats.period_stats(np.sort(arrivals), rate),
        "latency": {
            "thpos_th": stats.match_latency(sent_seq, sent_mono, rec["th_seq"], rec["th_mono"]),
            "jointvel_jointgripvel": stats.match_latency(sent_seq, sent_mono, rec["jgv_seq"],
                                                         rec["jgv_mono"]),
            "jointvel_to_component_stamp": stats.latency_stats(sent_wall[ok], jstamp[jidx[ok]]),
            "component_stamp_to_peer": stats.latency_stats(stamps, arrivals),
        },
    }


def main_and_throughput(settings, runtime, python, throughput=True):
    """The main window at the nominal rate, then the throughput steps, in one session."""
    windows = []
    session = Session(settings, runtime, python, runtime + "-main")
    with session:
        time.sleep(WARMUP_S)
        session.check_alive()
        with ProcSampler(session.comp.pid, settings.sample_interval) as sampler:
            start = time.time_ns()
            time.sleep(settings.duration)
            end = time.time_ns()
        session.check_alive()
        if throughput:
            for rate in settings.throughput_rates:
                session.link.set_rate(session.refs["comp"], rate)
                time.sleep(SETTLE_S)
                w0 = time.time_ns()
                time.sleep(settings.step_duration)
                windows.append((rate, w0, time.time_ns()))
            session.check_alive()
    rec = session.recordings
    if rec is None:
        raise CaseError("%s: the peer wrote no recordings\n%s" % (session.tag, session.outputs()))
    result = analyse_window(rec, start, end, settings.rate)
    resources = sampler.result()
    if "series" in resources:
        series = resources.pop("series")
        resources["rss_growth_kib_per_h"] = stats.rss_growth(series["t_s"], series["rss_kib"])
        resources["rss_growth_kib"] = float(series["rss_kib"][-1] - series["rss_kib"][0])
        resources["rss_series_kib"] = series["rss_kib"]
    result["resources"] = resources
    result["peer_rejected_samples"] = int(rec["bad"].sum())
    if throughput:
        result["throughput"] = throughput_result(rec, windows)
    return result


def throughput_result(rec, windows, limit_pct=10.0):
    """Per step: achieved rate and p99 period error; the limit is the highest rate of the
    unbroken run of passing steps from the lowest one (None if the lowest fails)."""
    steps, limit = [], None
    for rate, w0, w1 in windows:
        stamps = _window(rec["jgv_stamp"], rec["jgv_stamp"], w0, w1)
        timing = stats.period_stats(stamps, rate)
        ok = "error" not in timing and timing["error_p99_pct"] < limit_pct
        steps.append({"rate_hz": rate, "ok": bool(ok),
                      **{k: timing.get(k) for k in ("achieved_rate_hz", "error_p99_pct",
                                                    "overrun_pct", "mean_period_error_pct")},
                      "period_p99_ms": timing.get("period_ms", {}).get("p99")})
        if ok and (limit is not None or rate == windows[0][0]):
            limit = rate
        elif not ok:
            break
    return {"criterion": "p99 |period - nominal| < %g %% of the period" % limit_pct,
            "steps": steps, "limit_hz": limit}


def cost(settings, runtime, python):
    """onExecute duration per cycle (and the true tick start times) under the runtime."""
    count = int((WARMUP_S + settings.duration) * settings.rate)
    out = os.path.join(settings.workdir, runtime + "-host.npz")
    session = Session(settings, runtime, python, runtime + "-cost", host_out=out,
                      host_count=count)
    with session:
        # OpenRTM may run well below the nominal rate: allow for half of it, and more.
        deadline = time.monotonic() + 2 * count / settings.rate + 30
        while not os.path.exists(out):
            session.check_alive()
            if time.monotonic() > deadline:
                raise CaseError("%s: no onExecute records after %.0f s\n%s"
                                % (session.tag, 2 * count / settings.rate + 30, session.outputs()))
            time.sleep(0.1)
    with np.load(out) as data:
        starts, costs = data["starts"], data["costs"]
    skip = int(WARMUP_S * settings.rate)
    starts, costs = starts[skip:], costs[skip:]
    summary = stats.summary_ms(costs)
    period_ms = 1e3 / settings.rate
    return {"on_execute_ms": summary,
            "on_execute_p99_pct_of_period": summary["p99"] / period_ms * 100.0,
            "timing_ec_ticks": stats.period_stats(starts, settings.rate)}
