"""The benchmark's processes: environments per runtime, rtc.conf files, and /proc sampling
of CPU and memory (starting and stopping them: :mod:`rh_lab.processes`)."""
import os
import threading
import time

from rh_lab import rtcconf
from rh_lab.processes import child_env

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CLK_TCK = os.sysconf("SC_CLK_TCK")
PAGE_KIB = os.sysconf("SC_PAGE_SIZE") // 1024


def env_for(runtime):
    """Environment of a component process under ``runtime`` (embedded|openrtm).

    The working tree alone on sys.path: not the rtctree stub directory that the test
    helpers add (for rtexit), because under OpenRTM it would shadow OpenRTM's own
    top-level ``RTC`` module."""
    env = child_env(RH_RTM_RUNTIME=runtime)
    env["PYTHONPATH"] = REPO
    return env


def write_rtc_conf(path, naming_address, rate_hz, component=True, ec_priority=0,
                   endpoint=None, checkout=REPO, cpu_affinity=""):
    """The rtc.conf of ``checkout`` (this one, or a --baseline's) with this run's naming
    service, rate and a flat naming format (``<instance>.rtc``). For the component (run
    as a script, which creates its own instance) its config file by absolute path and no
    preload; for a peer only the process-wide keys. ``ec_priority`` > 0 asks for a real-time EC thread
    (``exec_cxt.periodic.priority``; OpenRTM-aist-Python ignores the key). ``endpoint``:
    the process's one TCP endpoint instead of the project's loopback and Unix-domain
    ones (a host of a netns lab). ``cpu_affinity``: the CPUs of the process
    (``manager.cpu_affinity``, which every OpenRTM-aist manager and rtmlite read)."""
    keys = rtcconf.read(os.path.join(checkout, "rtc.conf"))
    for key in list(keys):
        component_key = key.endswith(".config_file") or key == "configuration.active_config"
        if key.startswith(("manager.modules.", "manager.components.")) or (
                component_key and not component):
            del keys[key]
        elif key.endswith(".config_file"):
            keys[key] = os.path.join(checkout, keys[key])
    keys.update({
        "corba.nameservers": naming_address,
        "naming.formats": "%n.rtc",
        "naming.update.enable": "NO",
        "exec_cxt.periodic.rate": "%g" % rate_hz,
    })
    if ec_priority:
        keys["exec_cxt.periodic.priority"] = str(ec_priority)
    if endpoint:
        keys["corba.endpoints"] = endpoint + ":"
        keys["corba.args"] = rtcconf.tcp_only(keys.get("corba.args", ""))
    if cpu_affinity:
        keys["manager.cpu_affinity"] = cpu_affinity
    return rtcconf.write(path, keys)


def proc_cpu_s(pid):
    """utime + stime of every thread of pid, in seconds."""
    return _cpu_s(_stat_fields("/proc/%d/stat" % pid))


def host_cpu_ticks():
    """(steal, total) clock ticks of the whole machine so far, from /proc/stat's cpu line.
    Steal is the time the hypervisor ran something else while this guest's virtual CPUs
    wanted to run: the neighbours' share, which the load average does not show."""
    with open("/proc/stat", encoding="ascii") as f:
        ticks = [int(x) for x in f.readline().split()[1:9]]   # user ... softirq, steal
    return (ticks[7] if len(ticks) == 8 else 0), sum(ticks)


def steal_pct(before, after):
    """Steal as a share of all the machine's CPU time between two host_cpu_ticks()."""
    total = after[1] - before[1]
    return (after[0] - before[0]) / total * 100.0 if total > 0 else 0.0


def thread_stats(pid):
    """{tid: (utime + stime in seconds, scheduling, context switches)} for every thread of
    pid right now, from one read of each /proc/<pid>/task/<tid>/stat and status;
    scheduling is "fifo 10" / "other" (policy and rt_priority): it shows what --chrt and
    --ec-priority really applied; context switches are (voluntary, nonvoluntary)."""
    out = {}
    for tid in os.listdir("/proc/%d/task" % pid):
        try:
            fields = _stat_fields("/proc/%d/task/%s/stat" % (pid, tid))
            out[int(tid)] = (_cpu_s(fields), _scheduling(fields),
                             _context_switches("/proc/%d/task/%s/status" % (pid, tid)))
        except (OSError, ValueError, IndexError):
            pass  # the thread ended
    return out


def _context_switches(path):
    """(voluntary, nonvoluntary) context switches of a thread, from its status file."""
    counts = {}
    with open(path, encoding="ascii") as f:
        for line in f:
            if "ctxt_switches" in line:
                key, _, value = line.partition(":")
                counts[key.strip()] = int(value)
    return counts.get("voluntary_ctxt_switches", 0), counts.get("nonvoluntary_ctxt_switches", 0)


_POLICY_NAMES = {0: "other", 1: "fifo", 2: "rr", 3: "batch", 5: "idle", 6: "deadline"}


def _stat_fields(path):
    """The fields of a /proc stat file after the command name (field 3 on)."""
    with open(path, encoding="ascii") as f:
        return f.read().rpartition(")")[2].split()


def _cpu_s(fields):
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def _scheduling(fields):
    policy, priority = _POLICY_NAMES.get(int(fields[38]), fields[38]), int(fields[37])
    return "%s %d" % (policy, priority) if priority else policy


def proc_rss_kib(pid):
    with open("/proc/%d/statm" % pid, encoding="ascii") as f:
        return int(f.read().split()[1]) * PAGE_KIB


class ProcSampler:
    """CPU seconds and resident memory of one process, sampled from /proc on a thread of
    ours (the measured process does nothing for it)."""

    def __init__(self, pid, interval=1.0, thread_names=None):
        self.pid, self.interval = pid, interval
        self.thread_names = thread_names or {}
        self.samples = []  # (monotonic s, cpu s, rss KiB)
        self.threads = []  # ({tid: (cpu s, scheduling, switches)} at the start, at the end)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="sampler-%d" % pid, daemon=True)

    def sample(self):
        try:
            self.samples.append((time.monotonic(), proc_cpu_s(self.pid), proc_rss_kib(self.pid)))
        except (OSError, ValueError, IndexError):
            pass  # the process ended; its last samples stand

    def _run(self):
        while not self._stop.wait(self.interval):
            self.sample()

    def __enter__(self):
        self.threads.append(thread_stats(self.pid))
        self.sample()
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.sample()
        try:
            self.threads.append(thread_stats(self.pid))
        except OSError:
            pass

    def result(self):
        """CPU share of one core (%) over the sampled window, RSS first/last/max (KiB) and
        the series."""
        if len(self.samples) < 2:
            return {"error": "fewer than two samples of pid %d" % self.pid}
        (t0, c0, m0), (t1, c1, m1) = self.samples[0], self.samples[-1]
        rss = [s[2] for s in self.samples]
        threads = []
        switches = None
        if len(self.threads) == 2:
            begin, end = self.threads

            def used(tid):
                return end[tid][0] - begin.get(tid, (0.0, "", (0, 0)))[0]

            def switched(tid):
                before = begin.get(tid, (0.0, "", (0, 0)))[2]
                return [e - b for e, b in zip(end[tid][2], before, strict=True)]
            switches = [0, 0]
            for tid in sorted(end, key=used, reverse=True):
                voluntary, involuntary = switched(tid)
                switches[0] += voluntary
                switches[1] += involuntary
                threads.append({"tid": tid, "name": self.thread_names.get(tid, "?"),
                                "cpu_pct": used(tid) / (t1 - t0) * 100.0,
                                "scheduling": end[tid][1],
                                "context_switches_per_s": (voluntary + involuntary) / (t1 - t0),
                                "involuntary_switches_per_s": involuntary / (t1 - t0)})
        return {
            "cpu_pct": (c1 - c0) / (t1 - t0) * 100.0,
            "threads": threads,
            # every thread's, voluntary + involuntary (preempted), per second of the window
            "context_switches_per_s": sum(switches) / (t1 - t0) if switches else None,
            "involuntary_switches_per_s": switches[1] / (t1 - t0) if switches else None,
            "window_s": t1 - t0,
            "rss_kib": {"first": m0, "last": m1, "max": max(rss), "min": min(rss)},
            "series": {"t_s": [round(s[0] - t0, 3) for s in self.samples], "rss_kib": rss},
        }
