"""SIGINT, SIGTERM and SIGHUP end a session the same way: the blocked read (or whatever runs)
raises :class:`Stop`, a ``KeyboardInterrupt``, so the session reports the open command
(``no_reply``), closes its log and returns; the exit status is then 128 + the signal."""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator

__all__ = ["Stop", "Stopped", "stop_on_signals", "STOP_SIGNALS"]

STOP_SIGNALS = tuple(s for s in (getattr(signal, n, None) for n in ("SIGINT", "SIGTERM", "SIGHUP")) if s is not None)


class Stop(KeyboardInterrupt):
    """A stop signal arrived; ``signum`` and ``name`` say which."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.name = signal.Signals(signum).name


class Stopped:
    """What the handlers saw: the first stop signal (or None)."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def exit_status(self, code: int) -> int:
        return 128 + self.signum if self.signum is not None and code == 0 else code


@contextmanager
def stop_on_signals() -> Iterator[Stopped]:
    """Install the handlers (main thread only; elsewhere a no-op) and restore the old ones after."""
    stopped = Stopped()
    if threading.current_thread() is not threading.main_thread():
        yield stopped
        return

    def handler(signum, frame):  # noqa: ARG001 - the signal API
        if stopped.signum is None:
            stopped.signum = signum
        raise Stop(signum)

    old = {}
    for s in STOP_SIGNALS:
        try:
            if signal.getsignal(s) is signal.SIG_IGN:
                continue  # nohup and friends: an ignored signal stays ignored
            old[s] = signal.signal(s, handler)
        except (OSError, ValueError):
            pass
    try:
        yield stopped
    finally:
        for s, h in old.items():
            try:
                signal.signal(s, h if h is not None else signal.SIG_DFL)
            except (OSError, ValueError):
                pass
