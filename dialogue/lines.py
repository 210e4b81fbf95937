"""Whole-line writers for logs, result files and standard output.

A :class:`LineWriter` writes each line with one ``os.write`` loop on the file descriptor (no
buffer left half full), so a line is either all there or not there: when a write fails (a full
disk, a vanished file system, a file-size limit) the file is truncated back to the end of the
last complete line, the failure is said once on stderr, and the caller goes on. A later write
tries again (the disk may have room by then), silently.
"""
from __future__ import annotations

import errno
import fcntl
import os
import stat
import sys
from pathlib import Path
from typing import TextIO

__all__ = ["LineWriter", "stream_writer", "one_line", "valid_text", "log_text"]


class LineWriter:
    """Append whole lines to ``path`` (opened for append, created with its folder) or to an open
    text ``stream`` (written through its file descriptor when it has one). ``name`` says what it
    is in the one-line failure message."""

    def __init__(self, path: str | Path | None = None, *, stream: TextIO | None = None, name: str = "",
                 err: TextIO | None = None) -> None:
        if (path is None) == (stream is None):
            raise ValueError("expected a path or a stream")
        self.stream = stream
        self.path = Path(path) if path is not None else None
        self.name = name or (str(self.path) if self.path is not None else getattr(stream, "name", "output"))
        self.err = err
        self.failed = 0            # lines lost
        self.written = 0           # lines written
        self.bytes_written = 0
        self._said = False
        self.broken = False        # the last write failed
        self._own_fd = False
        self.fd: int | None = None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_APPEND | getattr(os, "O_CLOEXEC", 0), 0o644)
            self._own_fd = True
        elif stream is not None:
            try:
                self.fd = stream.fileno()
            except (AttributeError, OSError, ValueError):  # StringIO, pytest capture: plain writes
                self.fd = None
        self._regular = False
        self._append = True
        if self.fd is not None:
            try:
                self._regular = stat.S_ISREG(os.fstat(self.fd).st_mode)
                self._append = bool(fcntl.fcntl(self.fd, fcntl.F_GETFL) & os.O_APPEND)
            except OSError:
                pass

    def write_line(self, text: str) -> bool:
        """Write ``text`` plus a newline as one whole line; False (said once) if it could not be.
        A broken pipe is raised (the reader went away: the caller decides)."""
        data = (text.rstrip("\n") + "\n").encode("utf-8", "replace")
        if self.fd is None:
            return self._write_stream(text.rstrip("\n") + "\n")
        start = None
        try:
            if self.stream is not None:
                self.stream.flush()  # anything the stream buffered goes first, in order
            if self._regular:
                start = os.lseek(self.fd, 0, os.SEEK_END if self._append else os.SEEK_CUR)
            view = memoryview(data)
            while view:
                n = os.write(self.fd, view)
                if n <= 0:
                    raise OSError(errno.EIO, "write returned 0")
                view = view[n:]
        except BrokenPipeError:
            raise
        except OSError as exc:
            self._truncate(start)
            self._fail(exc)
            return False
        self.written += 1
        self.bytes_written += len(data)
        self.broken = False
        return True

    def _write_stream(self, line: str) -> bool:
        if self.stream is None:
            raise ValueError(f"cannot write {self.name}: the writer is closed")
        try:
            self.stream.write(line)
            self.stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            self._fail(exc)
            return False
        self.written += 1
        self.bytes_written += len(line.encode("utf-8", "replace"))
        self.broken = False
        return True

    def _truncate(self, start: int | None) -> None:
        """Cut a half-written line off: back to where this line began."""
        if start is None or self.fd is None:
            return
        try:
            if os.fstat(self.fd).st_size > start:
                os.ftruncate(self.fd, start)
            if not self._append:
                os.lseek(self.fd, start, os.SEEK_SET)
        except OSError:
            pass

    def _fail(self, exc: OSError) -> None:
        self.failed += 1
        self.broken = True
        if self._said:
            return
        self._said = True
        reason = exc.strerror or str(exc) or type(exc).__name__
        err = self.err if self.err is not None else sys.stderr
        try:
            if err is not None:
                err.write(f"assistant: cannot write {self.name}: {reason}; lines are lost until it can be written "
                          f"again (the session goes on)\n")
                err.flush()
        except (OSError, ValueError):
            pass

    def close(self) -> None:
        if self._own_fd and self.fd is not None:
            try:
                os.close(self.fd)
            except OSError:
                pass
        self.fd = None
        self._own_fd = False
        if self.stream is not None:
            self.stream = None


_STREAM_WRITERS: dict[int, LineWriter] = {}


def stream_writer(stream: TextIO, name: str = "standard output") -> LineWriter:
    """One shared writer per open stream (prompts and results on stdout say a failure once)."""
    w = _STREAM_WRITERS.get(id(stream))
    if w is None or w.stream is not stream:
        w = LineWriter(stream=stream, name=name)
        _STREAM_WRITERS[id(stream)] = w
    return w


def one_line(text: str) -> str:
    """Control characters and line separators shown as escapes: a message or an echo is one line
    whatever a file name or an input holds, and no escape sequence reaches the terminal."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in text)


def valid_text(text: str) -> str:
    """Valid Unicode: a lone surrogate (from undecodable input) becomes U+FFFD."""
    try:
        text.encode("utf-8")
        return text
    except UnicodeEncodeError:
        return "".join("\ufffd" if 0xD800 <= ord(c) <= 0xDFFF else c for c in text)


MAX_LOGGED_CHARS = 1000


def log_text(text: str, limit: int = MAX_LOGGED_CHARS) -> str:
    """What a log keeps of a text: all of it when short, else a bounded prefix with the length."""
    return text if len(text) <= limit else f"{text[:200]}... ({len(text)} characters)"
