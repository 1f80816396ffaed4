"""The baseline: a bare Python loop sleeping to absolute deadlines, in a process of its own.

It does nothing but wake up, so its period distribution is the practical limit of a
Python process on this machine; every component figure is compared against it.
Run as ``python -m bench.bareloop --rate 1000 --duration 20 --out ticks.npz``.
"""
import argparse
import os
import time
from array import array

import numpy as np


def run(rate_hz, duration_s):
    """Tick times (monotonic ns) of a loop that sleeps to ``t0 + k/rate`` for duration_s,
    catching up (never skipping) after a late wake-up, as an absolute-deadline EC does."""
    period_ns = round(1e9 / rate_hz)
    count = max(2, round(duration_s * rate_hz))
    ticks = array("q", bytes(8 * count))
    clock, sleep = time.monotonic_ns, time.sleep
    deadline = clock()
    for i in range(count):
        deadline += period_ns
        delay = deadline - clock()
        if delay > 0:
            sleep(delay / 1e9)
        ticks[i] = clock()
    return ticks


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rate", type=float, default=1000.0)
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    cpu0, wall0 = os.times(), time.monotonic()
    ticks = run(args.rate, args.duration)
    cpu1, wall1 = os.times(), time.monotonic()
    cpu_s = (cpu1.user + cpu1.system) - (cpu0.user + cpu0.system)
    np.savez(args.out, ticks=np.frombuffer(ticks, dtype=np.int64),
             cpu_s=cpu_s, wall_s=wall1 - wall0)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
