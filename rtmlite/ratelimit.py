"""Log messages a 1 kHz loop could repeat: the first at once, then at most one per interval,
saying how many like it were held back.

Meant for the data path too: a held-back call only compares two floats and counts (no
allocation, no clock read when the caller passes ``now``, seconds on ``time.monotonic``'s
clock). Standard library only, so that any component file can use it under either runtime.
"""
from __future__ import annotations

import logging
import math
import time
from collections.abc import Hashable

__all__ = ["RateLimitedLog", "RateLimitedLogs"]

SUPPRESSED = " (%d similar not logged in the last %.0f s)"


class RateLimitedLog:
    """One message (kind) through ``logger`` at most every ``interval`` s."""

    __slots__ = ("_logger", "_interval", "_next", "_suppressed")

    def __init__(self, logger: logging.Logger, interval: float = 5.0) -> None:
        self._logger = logger
        self._interval = interval
        self._next = -math.inf
        self._suppressed = 0

    def log(self, level: int, msg: str, *args: object, now: float | None = None,
            exc_info: bool = False) -> bool:
        """Log ``msg % args`` at ``level`` unless one went out less than ``interval`` ago;
        whether it went out."""
        if now is None:
            now = time.monotonic()
        if now < self._next:
            self._suppressed += 1
            return False
        if self._suppressed:
            msg += SUPPRESSED
            args += (self._suppressed, self._interval)
            self._suppressed = 0
        self._next = now + self._interval
        self._logger.log(level, msg, *args, exc_info=exc_info)
        return True

    def warning(self, msg: str, *args: object, now: float | None = None) -> bool:
        return self.log(logging.WARNING, msg, *args, now=now)

    def error(self, msg: str, *args: object, now: float | None = None,
              exc_info: bool = False) -> bool:
        return self.log(logging.ERROR, msg, *args, now=now, exc_info=exc_info)


class RateLimitedLogs:
    """A :class:`RateLimitedLog` per key (e.g. (component, callback)), made on first use,
    for one logger shared by many sources that must not silence each other."""

    def __init__(self, logger: logging.Logger, interval: float = 5.0) -> None:
        self._logger = logger
        self._interval = interval
        self._by_key: dict[Hashable, RateLimitedLog] = {}

    def log(self, level: int, key: Hashable, msg: str, *args: object, now: float | None = None,
            exc_info: bool = False) -> bool:
        """As :meth:`RateLimitedLog.log`, limited per ``key``."""
        limiter = self._by_key.get(key)
        if limiter is None:
            limiter = self._by_key[key] = RateLimitedLog(self._logger, self._interval)
        return limiter.log(level, msg, *args, now=now, exc_info=exc_info)
