"""Where the time goes: py-spy on the component process (optional; ``pip install py-spy``).

- :func:`thread_names` maps OS thread ids to Python thread names (``py-spy dump``), so the
  per-thread CPU from /proc says which thread is the EC and which serve the ORB;
- :func:`record` samples the process with ``py-spy record --gil`` (only while a thread
  holds the GIL: Python's own CPU time, not waiting in CORBA calls or sleeping) and
  :func:`summarize` turns the collapsed stacks into the top functions by self and by
  inclusive share.

py-spy pauses the process for each sample, so the benchmark profiles in a window of its
own, after the measured ones.
"""
import collections
import os
import re
import shutil
import subprocess
import sys

RATE = 500   # samples per second of py-spy record
_THREAD_LINE = re.compile(r'^Thread (0x[0-9a-fA-F]+|\d+) \([^)]*\): "([^"]*)"')
_FRAME_FILE = re.compile(r" \((?:[^()]*/)?([^/()]+\.py):\d+\)$")


def py_spy():
    """The py-spy executable next to this interpreter or on PATH, or None."""
    here = os.path.join(os.path.dirname(sys.executable), "py-spy")
    return here if os.path.exists(here) else shutil.which("py-spy")


def thread_names(pid):
    """{OS thread id: Python thread name} of pid; {} without py-spy or on failure."""
    exe = py_spy()
    if exe is None:
        return {}
    try:
        out = subprocess.run([exe, "dump", "--pid", str(pid)], capture_output=True, text=True,
                             timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return {}
    names = {}
    for line in out.splitlines():
        m = _THREAD_LINE.match(line)
        if m and m.group(1).isdigit():
            names[int(m.group(1))] = m.group(2)
    return names


def record(pid, seconds, out, rate=RATE):
    """py-spy record --gil for seconds into out (collapsed stacks); False without py-spy."""
    exe = py_spy()
    if exe is None:
        return False
    subprocess.run([exe, "record", "--pid", str(pid), "--duration", "%d" % max(1, round(seconds)),
                    "--rate", str(rate), "--gil", "--threads", "--format", "raw",
                    "--output", out], capture_output=True, timeout=seconds + 60, check=True)
    return True


def summarize(path, seconds, rate, top=15):
    """Top functions by self and inclusive samples, as % of the recording's wall time
    (samples / (seconds * rate)): ~ % of one core spent in Python holding the GIL."""
    self_n, incl_n, by_thread = collections.Counter(), collections.Counter(), collections.Counter()
    total = 0
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            stack, _, count = line.rstrip("\n").rpartition(" ")
            if not count.isdigit():
                continue
            n = int(count)
            total += n
            frames = stack.split(";")
            by_thread[frames[0]] += n
            frames = [_FRAME_FILE.sub(r" (\1)", fr) for fr in frames[1:]]
            if frames:
                self_n[frames[-1]] += n
            for fr in set(frames):
                incl_n[fr] += n
    possible = max(1.0, seconds * rate)

    def pct(counter):
        return [{"function": k, "pct_of_core": v / possible * 100.0}
                for k, v in counter.most_common(top)]

    return {"samples": total, "gil_held_pct_of_core": total / possible * 100.0,
            "threads": pct(by_thread), "self": pct(self_n), "inclusive": pct(incl_n)}
