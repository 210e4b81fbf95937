"""Bounded shared work for ``assistant serve``: a few workers and a short waiting line, and the
retention of session logs.

:class:`BoundedWork` lets at most ``workers`` callers run at once and ``waiting`` more wait;
anyone beyond is refused at once with :class:`Busy` (one line), so a flood of frames or audio
never piles up threads or memory. :func:`prune_logs` keeps the newest session logs.
"""
from __future__ import annotations

import re
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

__all__ = ["Busy", "BoundedWork", "LogKeep", "parse_log_keep", "prune_logs"]


class Busy(Exception):
    """Refused because the workers and their waiting line are full (one line)."""


class BoundedWork:
    """At most ``workers`` at once, ``waiting`` more in line; ``what`` names the work in messages."""

    def __init__(self, workers: int, waiting: int, what: str) -> None:
        if workers < 1 or waiting < 0:
            raise ValueError(f"expected at least 1 worker and 0 waiting, got {workers} and {waiting}")
        self.workers, self.waiting, self.what = workers, waiting, what
        self._admitted = threading.BoundedSemaphore(workers + waiting)
        self._running = threading.BoundedSemaphore(workers)
        self._lock = threading.Lock()
        self.active = 0       # admitted: running or waiting
        self.refused = 0

    def busy_line(self) -> str:
        return (f"busy: {self.what}: {self.workers} at work and {self.waiting} waiting; "
                f"this one was not taken (send it again when an answer arrives)")

    def full(self) -> bool:
        """Whether a caller now would be refused (a cheap look, before handing work to a thread)."""
        return self.active >= self.workers + self.waiting

    @contextmanager
    def slot(self) -> Iterator[None]:
        """Run the body in a worker slot (waiting for one); :class:`Busy` when the line is full."""
        if not self._admitted.acquire(blocking=False):
            with self._lock:
                self.refused += 1
            raise Busy(self.busy_line())
        with self._lock:
            self.active += 1
        try:
            with self._running:
                yield
        finally:
            with self._lock:
                self.active -= 1
            self._admitted.release()


@dataclass(frozen=True)
class LogKeep:
    """Keep the newest ``sessions`` logs, or those of the last ``days`` days (one of them)."""

    sessions: int | None = 1000
    days: float | None = None

    def describe(self) -> str:
        return f"the newest {self.sessions}" if self.sessions is not None else f"those of the last {self.days:g} days"


def parse_log_keep(text: str) -> LogKeep:
    """``"500"`` (sessions) or ``"30d"`` (days): ValueError with "expected ..., got ..." otherwise."""
    t = str(text).strip().lower()
    m = re.fullmatch(r"([0-9]{1,7})(d?)", t)
    if m is None or int(m.group(1)) < 1:
        raise ValueError(f"expected a number of sessions (e.g. 500) or of days (e.g. 30d), at least 1, got {text!r}")
    return LogKeep(sessions=None, days=float(m.group(1))) if m.group(2) else LogKeep(sessions=int(m.group(1)))


def prune_logs(log_dir: Path, keep: LogKeep, in_use: frozenset[Path] = frozenset(), pattern: str = "serve-*.jsonl",
               now: float | None = None) -> int:
    """Delete this service's session logs (``pattern``) beyond ``keep``, never those ``in_use``;
    the number deleted. Files it cannot stat or delete are left as they are."""
    entries = []
    for p in log_dir.glob(pattern):
        try:
            entries.append((p.stat().st_mtime, p))
        except OSError:
            continue
    entries.sort(reverse=True)
    if keep.sessions is not None:
        old = [p for _, p in entries[keep.sessions:]]
    else:
        cutoff = (time.time() if now is None else now) - float(keep.days or 0) * 86400
        old = [p for t, p in entries if t < cutoff]
    gone = 0
    for p in old:
        if p in in_use:
            continue
        try:
            p.unlink()
            gone += 1
        except OSError:
            pass
    return gone
