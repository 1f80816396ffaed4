"""SIGTERM ends a command like Ctrl-C (KeyboardInterrupt), so its ``finally`` blocks
still release the connectors it made in other processes."""
from __future__ import annotations

import signal
import threading


def sigterm_as_interrupt():
    """From now on SIGTERM raises KeyboardInterrupt; the previous handler, for restore()
    (None off the main thread, where Python cannot handle signals)."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise KeyboardInterrupt
    return signal.signal(signal.SIGTERM, handler)


def restore(previous):
    """Put back the SIGTERM handler sigterm_as_interrupt() replaced."""
    if previous is not None:
        signal.signal(signal.SIGTERM, previous)
