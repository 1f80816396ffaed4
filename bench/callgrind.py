"""Instructions per cycle under valgrind's callgrind: a count the host's state does not move.

On a shared virtual machine the CPU a process uses moves with the host from one minute to
the next (docs/benchmarks.md, *The host, and the peer as a yardstick*); the user-space
instructions it executes in a cycle do not. The process runs under callgrind; its
counters are zeroed once the system runs, and dumped after a window. Run at two rates,
the instructions per second fit ``a + b * rate``: ``b`` is the instructions per cycle,
``a`` what runs whatever the rate (omniORB's scavenger, its connection watcher).

Not counted: the kernel's work (system calls, wake-ups, context switches), and how fast
the instructions run (cache misses, branch mispredictions). The count says how much work
a cycle is, not what it costs in CPU time.
"""
import glob
import os
import shutil
import subprocess
import time

RATES = (25.0, 100.0)
"""Hz: slow enough for a Python process under callgrind (about 50 times slower) to keep up."""
CALL_TIMEOUT_S = 5.0
"""The connectors' call timeout while a process runs under callgrind: a flush put to it
must not time out (and drop the connector) while valgrind translates new code."""
SETTLE_S = 4.0
"""Seconds after the instrumentation is switched on before the counters are zeroed:
valgrind translates the cycle's code once, slowly."""


def available():
    """The reason callgrind cannot run here, or None."""
    missing = [tool for tool in ("valgrind", "callgrind_control") if shutil.which(tool) is None]
    return "not installed: %s (Debian: valgrind)" % ", ".join(missing) if missing else None


def prefix(out_dir, instrument_at_start):
    """The command line before the program's. A Python process starts uninstrumented
    (imports under callgrind take minutes) and is switched on by :func:`window`; a C++
    one is instrumented from the start, as switching on stalls it for longer than a
    flush put waits."""
    return ["valgrind", "--tool=callgrind", "-q",
            "--instr-atstart=%s" % ("yes" if instrument_at_start else "no"),
            "--callgrind-out-file=%s" % os.path.join(out_dir, "callgrind.%p")]


def _control(pid, *args):
    subprocess.run(["callgrind_control", *args, str(pid)], check=True, capture_output=True,
                   timeout=60)


def window(pid, out_dir, seconds, settle=SETTLE_S):
    """(instructions, seconds) the process executed over a window of about ``seconds``,
    ``settle`` seconds after its instrumentation is switched on."""
    _control(pid, "--instr=on")
    time.sleep(settle)
    _control(pid, "--zero")
    start = time.monotonic()
    time.sleep(seconds)
    _control(pid, "--dump")
    elapsed = time.monotonic() - start
    dumps = sorted(glob.glob(os.path.join(out_dir, "callgrind.%d.*" % pid)),
                   key=os.path.getmtime)
    if not dumps:
        raise RuntimeError("callgrind wrote no dump for process %d in %s" % (pid, out_dir))
    return totals(dumps[-1]), elapsed


def totals(path):
    """The instruction count (event Ir) of one callgrind dump."""
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith(("totals:", "summary:")):
                return int(line.split()[1])
    raise ValueError("%s: no totals line (not a callgrind dump?)" % path)


def fit(points):
    """(instructions per cycle, per second whatever the rate) from [(rate Hz, instructions
    per second), ...] at two or more rates (least squares)."""
    if len({rate for rate, _ in points}) < 2:
        raise ValueError("need two different rates, got %r" % (points,))
    n = len(points)
    mean_rate = sum(rate for rate, _ in points) / n
    mean_ips = sum(ips for _, ips in points) / n
    slope = (sum((rate - mean_rate) * (ips - mean_ips) for rate, ips in points)
             / sum((rate - mean_rate) ** 2 for rate, _ in points))
    return slope, mean_ips - slope * mean_rate
