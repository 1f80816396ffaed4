"""Background load for ``python -m bench --background-load N``: a busy process that
competes for the cores the way a neighbour's test run does.

It alternates random bursts of busy work and sleep (each 1-10 ms, so about half a core
per process), at normal priority, until it is ended. The benchmark starts N of them
before the first case and ends them after the last, so that the numbers under load are
reproducible instead of depending on what else happens to run on the machine.

    python -m bench.load --seed 1
"""
import argparse
import random
import time


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    rng = random.Random(args.seed)
    monotonic = time.monotonic
    while True:
        until = monotonic() + rng.uniform(0.001, 0.010)
        while monotonic() < until:
            pass
        time.sleep(rng.uniform(0.001, 0.010))


if __name__ == "__main__":
    main()
