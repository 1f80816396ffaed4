"""rtmlite.ratelimit (warnings a 1 kHz loop could repeat) and rtmlite.properties.yes_no
(OpenRTM's YES/NO switches): pure, no ORB."""
import logging

import pytest

from rtmlite.properties import yes_no
from rtmlite.ratelimit import RateLimitedLog, RateLimitedLogs

LOGGER = "test.ratelimit"


def _messages(caplog):
    return [(r.levelno, r.getMessage()) for r in caplog.records if r.name == LOGGER]


def test_first_message_at_once_then_one_per_interval_with_the_count(caplog):
    limited = RateLimitedLog(logging.getLogger(LOGGER), interval=5.0)
    with caplog.at_level(logging.INFO, LOGGER):
        sent = [limited.warning("bad sample %d", i, now=100.0 + i * 0.001) for i in range(1000)]
        assert limited.warning("bad sample %d", 1000, now=104.999) is False
        assert limited.warning("bad sample %d", 1001, now=105.0) is True
        assert limited.warning("bad sample %d", 1002, now=200.0) is True
    assert sent[0] is True and not any(sent[1:])
    assert _messages(caplog) == [
        (logging.WARNING, "bad sample 0"),
        (logging.WARNING, "bad sample 1001 (1000 similar not logged in the last 5 s)"),
        (logging.WARNING, "bad sample 1002"),
    ]


def test_without_now_it_reads_the_monotonic_clock(caplog):
    limited = RateLimitedLog(logging.getLogger(LOGGER), interval=3600.0)
    with caplog.at_level(logging.INFO, LOGGER):
        assert limited.error("failed") is True
        assert limited.error("failed") is False
    assert _messages(caplog) == [(logging.ERROR, "failed")]


def test_per_key_limits_do_not_silence_each_other(caplog):
    limited = RateLimitedLogs(logging.getLogger(LOGGER), interval=10.0)
    with caplog.at_level(logging.INFO, LOGGER):
        for now in (0.0, 1.0, 2.0):
            limited.log(logging.WARNING, ("ec", "overrun"), "overrun", now=now)
            limited.log(logging.ERROR, ("comp", "onExecute"), "onExecute failed", now=now)
        limited.log(logging.WARNING, ("ec", "overrun"), "overrun", now=10.0)
    assert _messages(caplog) == [
        (logging.WARNING, "overrun"), (logging.ERROR, "onExecute failed"),
        (logging.WARNING, "overrun (2 similar not logged in the last 10 s)"),
    ]


def test_exc_info_reaches_the_record(caplog):
    limited = RateLimitedLog(logging.getLogger(LOGGER))
    with caplog.at_level(logging.INFO, LOGGER):
        try:
            raise ValueError("boom")
        except ValueError:
            limited.error("tick failed", exc_info=True, now=0.0)
    (record,) = [r for r in caplog.records if r.name == LOGGER]
    assert record.exc_info[0] is ValueError


@pytest.mark.parametrize("text, default, expected", [
    ("YES", None, True), ("yes", None, True), (" Yes ", False, True),
    ("NO", None, False), ("no", True, False), ("\tnO\n", True, False),
    ("", True, True), ("", None, None),
    ("true", False, False), ("on", None, None), ("1", True, True), ("off", True, True),
    ("YESS", False, False),
])
def test_yes_no_is_openrtms_case_insensitive_yes_no_else_the_default(text, default, expected):
    assert yes_no(text, default) is expected
