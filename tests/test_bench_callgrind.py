"""bench.callgrind: instructions per cycle of a real process under valgrind's callgrind."""
import subprocess
import sys

import pytest

from bench import callgrind

# Sleeps to absolute deadlines at the rate given, doing the same small work each cycle.
LOOP = """\
import sys, time
period = 1.0 / float(sys.argv[1])
deadline = time.monotonic()
print("running", flush=True)
while True:
    deadline += period
    sum(range(200))
    time.sleep(max(0.0, deadline - time.monotonic()))
"""


def test_fit_separates_the_per_cycle_count_from_the_per_second_one():
    per_cycle, per_second = callgrind.fit([(25.0, 1000.0 + 25 * 300.0),
                                           (100.0, 1000.0 + 100 * 300.0)])
    assert per_cycle == pytest.approx(300.0)
    assert per_second == pytest.approx(1000.0)
    with pytest.raises(ValueError, match="two different rates"):
        callgrind.fit([(25.0, 1.0), (25.0, 2.0)])


def test_totals_reads_a_dump_and_refuses_other_files(tmp_path):
    dump = tmp_path / "callgrind.1.1"
    dump.write_text("version: 1\nevents: Ir\nfl=x\n0 12\nsummary: 1234567\ntotals: 1234567\n")
    assert callgrind.totals(str(dump)) == 1234567
    other = tmp_path / "other"
    other.write_text("nothing here\n")
    with pytest.raises(ValueError, match="no totals line"):
        callgrind.totals(str(other))


@pytest.mark.skipif(callgrind.available() is not None,
                    reason="valgrind's callgrind: %s" % callgrind.available())
def test_a_loop_four_times_as_fast_executes_about_four_times_the_instructions(tmp_path):
    points = []
    for rate in (50.0, 200.0):
        proc = subprocess.Popen(callgrind.prefix(str(tmp_path), False)
                                + [sys.executable, "-c", LOOP, str(rate)],
                                stdout=subprocess.PIPE, text=True)
        try:
            assert proc.stdout.readline().strip() == "running"
            counted, seconds = callgrind.window(proc.pid, str(tmp_path), 1.0, settle=0.5)
        finally:
            proc.kill()
            proc.wait()
            proc.stdout.close()
        points.append((rate, counted / seconds))
    per_cycle, _ = callgrind.fit(points)
    assert points[1][1] > 3 * points[0][1], points
    assert 2_000 < per_cycle < 200_000, points   # sum(range(200)) and a sleep


def test_the_instructions_case_is_refused_with_the_reason_without_valgrind(tmp_path,
                                                                           monkeypatch):
    from bench import cases
    monkeypatch.setattr(callgrind, "available", lambda: "not installed: valgrind (Debian: valgrind)")
    with pytest.raises(cases.CaseError, match="callgrind: not installed: valgrind"):
        cases.instructions(cases.Settings(workdir=str(tmp_path)))
