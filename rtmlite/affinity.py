"""CPU affinity from rtc.conf, with OpenRTM-aist's keys: ``manager.cpu_affinity`` binds the
whole process, ``exec_cxt.cpu_affinity`` the execution context's thread. Both take CPU
numbers from 0, comma-separated.

The manager binds before it starts the ORB, so every thread it creates inherits the mask.
A CPU this process may not use (beyond the machine, or outside a ``taskset``/cgroup it
was started in) gives one warning and no binding: every allowed CPU is used, as
OpenRTM's rtc.conf documents. Why bind at all: on a virtual machine a wake-up sent to
another virtual CPU costs more than one on the same CPU, and a flush connection wakes
its peer twice a cycle (docs/benchmarks.md, *CPU affinity*).
"""
import logging
import os

_log = logging.getLogger(__name__)


def parse_cpus(text):
    """The CPU numbers of an affinity value, a frozenset; None for an empty value.
    ValueError saying which entry is wrong."""
    text = (text or "").strip()
    if not text:
        return None
    cpus = set()
    for entry in text.split(","):
        entry = entry.strip()
        if not (entry.isascii() and entry.isdigit()):
            raise ValueError("%r is not a CPU number (0, 1, ...)" % entry)
        cpus.add(int(entry))
    return frozenset(cpus)


def bind_process(cpus, key="manager.cpu_affinity"):
    """Bind every thread of this process to ``cpus``; threads created later inherit it."""
    _bind(cpus, key, None)


def bind_this_thread(cpus, key):
    """Bind the calling thread to ``cpus`` (0 is the calling thread for Linux); ``key``
    names the setting in the log."""
    _bind(cpus, key, [0])


def _bind(cpus, key, threads):
    """Bind ``threads`` (None: every thread of the process), or say in one warning why
    they stay on every allowed CPU."""
    try:
        allowed = os.sched_getaffinity(0)
        missing = cpus - allowed
        if missing:
            _log.warning("%s: CPU %s not available to this process (it may use %s): not bound, "
                         "every allowed CPU is used", key, listed(missing), listed(allowed))
            return
        if threads is None:
            threads = [int(tid) for tid in os.listdir("/proc/self/task")]
        for tid in threads:
            os.sched_setaffinity(tid, cpus)
    except (AttributeError, OSError) as err:     # not Linux: no sched_*affinity, no /proc
        _log.warning("%s: cannot bind to CPU %s (%s): every allowed CPU is used", key,
                     listed(cpus), getattr(err, "strerror", None) or err)
        return
    _log.info("%s: bound to CPU %s", key, listed(cpus))


def listed(cpus):
    """CPU numbers as rtc.conf writes them: ascending, comma-separated."""
    return ",".join(map(str, sorted(cpus)))
