"""The soak's verdict (bench/soak.py; the soak itself runs outside CI): growth and failed
motions are caught, steady numbers pass."""
import pytest

from bench import soak


def samples(metric_values, process="RH_HandCtrlWrapper0", every=10.0):
    rows = []
    for i, (rss, threads, fds) in enumerate(metric_values):
        rows.append({"elapsed": i * every, "process": process, "rss_kb": rss,
                     "threads": threads, "fds": fds})
    return rows


STEADY = [(25000 + (i % 3) * 10, 11, 17) for i in range(180)]     # 30 min of samples
MOTIONS = [{"op": "gripper_close", "ok": True}, {"op": "gripper_open", "ok": True}]


def test_steady_numbers_and_completed_motions_pass():
    checks = soak.verdict(samples(STEADY), MOTIONS, 1800.0)
    assert all(ok for ok, _ in checks.values()), checks
    assert set(checks) == {"RH_HandCtrlWrapper0 %s" % m for m in ("threads", "fds", "rss_kb")} \
        | {"motions completed"}


@pytest.mark.parametrize("metric, grow", [("threads", 3), ("fds", 3), ("rss_kb", 6000)])
def test_growth_of_any_resource_fails(metric, grow):
    index = ("rss_kb", "threads", "fds").index(metric)
    growing = [tuple(v + (grow * i // 179 if k == index else 0) for k, v in enumerate(row))
               for i, row in enumerate(STEADY)]
    checks = soak.verdict(samples(growing), MOTIONS, 1800.0)
    assert not checks["RH_HandCtrlWrapper0 %s" % metric][0]


def test_warm_up_growth_is_not_counted():
    warming = [(20000 + 1000 * i, 8 + i, 12 + i) if i < 5 else row
               for i, row in enumerate(STEADY)]
    checks = soak.verdict(samples(warming), MOTIONS, 1800.0)
    assert all(ok for ok, _ in checks.values()), checks


def test_a_failed_motion_or_none_at_all_fails():
    failed = MOTIONS + [{"op": "gripper_open", "ok": False, "reason": 7}]
    assert not soak.verdict(samples(STEADY), failed, 1800.0)["motions completed"][0]
    assert not soak.verdict(samples(STEADY), [], 1800.0)["motions completed"][0]


def test_too_few_samples_fail():
    checks = soak.verdict(samples(STEADY[:2]), MOTIONS, 1800.0)
    assert checks == {"enough samples": (False, "0 samples after the warm-up")}


def test_bad_options_are_refused():
    for argv in (["--duration", "0"], ["--pause", "-1"], ["--rate", "-5"]):
        with pytest.raises(SystemExit):
            soak.parse_args(argv)
    args = soak.parse_args([])
    assert (args.duration, args.rate, args.pause) == (1800.0, 1000.0, 1.0)
