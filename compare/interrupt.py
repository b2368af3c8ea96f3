"""Clean interruption: SIGTERM (a batch scheduler's time limit) and SIGINT (Ctrl-C) become
:class:`Interrupted`, raised in the main thread, so every ``with`` block on the way out
runs: worker pools are terminated, half-written files are removed (:mod:`compare.io`
writes to a temporary name and renames), and the CLI exits with 128 + the signal number.
Finished sweep points are already on disk; the next run resumes from them.
"""
from __future__ import annotations

import contextlib
import signal
import threading

HANDLED = (signal.SIGTERM, signal.SIGINT)


class Interrupted(BaseException):
    """A termination signal; a BaseException so that no ``except Exception`` swallows it."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
        self.signal_name = signal.Signals(signum).name


def _raise(signum, frame):
    raise Interrupted(signum)


@contextlib.contextmanager
def interruptible():
    """Within the block, SIGTERM and SIGINT raise :class:`Interrupted` (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _raise) for s in HANDLED}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def ignore_in_worker() -> None:
    """Pool initializer: workers leave SIGINT to the parent (which terminates them) and die
    quietly on the SIGTERM it sends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
