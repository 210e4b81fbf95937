"""Text channels: stdin/stdout for people and pipes, and a scripted one for tests and evaluation."""
from __future__ import annotations

import io
import sys
from typing import Callable, Iterable, TextIO

from dialogue.channel import Expectation, Prompt, Utterance
from dialogue.lines import one_line, stream_writer

__all__ = ["TextChannel", "ScriptedChannel", "ReplyFunction", "clean_text", "MAX_LINE_CHARS"]


MAX_LINE_CHARS = 4096           # a line longer than this is cut here (the dialogue says it is too long)
MAX_DISCARD_CHARS = 64 << 20     # this much with no newline: input is not text; stop reading


class TextChannel:
    """Reads one utterance per line from ``input`` and prints prompts to ``output``.

    Works interactively (shows a "> " prompt when input is a terminal) and piped; EOF ends the
    session (``hear`` returns ``None``). Reading is bounded: a line is read at most
    ``MAX_LINE_CHARS`` at a time (the rest of an over-long line is skipped, so ``</dev/zero``
    neither grows memory nor blocks signals); bytes that are not UTF-8 become U+FFFD. Every
    line written is whole (a full disk is said once, the session goes on)."""

    def __init__(self, input: TextIO | None = None, output: TextIO | None = None, echo: bool | None = None) -> None:
        self.input = input if input is not None else _tolerant(sys.stdin)
        self.output = output if output is not None else sys.stdout
        self._out = stream_writer(self.output)
        interactive = hasattr(self.input, "isatty") and self.input.isatty()
        self.prompt_marker = "> " if interactive else ""
        self.echo = (not interactive) if echo is None else echo

    def hear(self, expect: Expectation) -> Utterance | None:
        if self.prompt_marker:
            try:
                self.output.write(self.prompt_marker)
                self.output.flush()
            except OSError:
                pass
        try:
            line = self.input.readline(MAX_LINE_CHARS + 1)
        except (UnicodeDecodeError, ValueError):
            return Utterance("", source="text", info={"error": "unreadable input line"})
        if not line:
            return None
        info: dict = {}
        if len(line) > MAX_LINE_CHARS and not line.endswith("\n"):
            skipped = self._skip_rest()
            if skipped is None:
                return None
            info = {"error": "line too long", "length": len(line) + skipped}
            line = line[:MAX_LINE_CHARS]
        text = clean_text(line.rstrip("\r\n"))
        if self.echo:
            shown = text if len(text) <= 200 else f"{text[:200]}... ({info.get('length', len(text))} characters)"
            self._out.write_line(f"you: {one_line(shown)}")
        return Utterance(text, source="text", info=info)

    def _skip_rest(self) -> int | None:
        """Read and drop the rest of an over-long line; None when no newline came (input ends)."""
        skipped = 0
        while skipped < MAX_DISCARD_CHARS:
            chunk = self.input.readline(1 << 16)
            skipped += len(chunk)
            if not chunk or chunk.endswith("\n"):
                return skipped
        print(f"assistant: stopped reading: over {MAX_DISCARD_CHARS >> 20} M characters with no line end "
              "(is this text?)", file=sys.stderr)
        return None

    def say(self, prompt: Prompt) -> None:
        self._out.write_line(f"assistant: {prompt.text}")

    def close(self) -> None:
        pass


def clean_text(text: str) -> str:
    """Valid Unicode only: lone surrogates (from undecodable bytes) become U+FFFD."""
    try:
        text.encode("utf-8")
        return text
    except UnicodeEncodeError:
        return text.encode("utf-8", "surrogateescape").decode("utf-8", "replace") if _escaped_only(text) \
            else text.encode("utf-8", "replace").decode("utf-8")


def _escaped_only(text: str) -> bool:
    return all(not 0xD800 <= ord(c) <= 0xDFFF or 0xDC80 <= ord(c) <= 0xDCFF for c in text)


def _tolerant(stream: TextIO | None) -> TextIO:
    """Standard input decoded as UTF-8 with invalid bytes replaced (never a decode error, never a
    lone surrogate); a closed standard input reads as empty."""
    if stream is None:
        return io.StringIO("")
    reconfigure = getattr(stream, "reconfigure", None)
    if reconfigure is not None:
        try:
            reconfigure(encoding="utf-8", errors="replace")
        except (ValueError, OSError, io.UnsupportedOperation):
            pass
    return stream


ReplyFunction = Callable[[Prompt, Expectation], "str | None"]


class ScriptedChannel:
    """Hears from a list of lines (then ``None``), or answers each prompt with a function
    (``replier(last_prompt, expectation) -> text | None``) as a simulated user does."""

    def __init__(self, lines: Iterable[str] = (), replier: ReplyFunction | None = None) -> None:
        self.lines = list(lines)
        self.replier = replier
        self.said: list[Prompt] = []
        self.heard: list[str] = []

    def hear(self, expect: Expectation) -> Utterance | None:
        if self.lines:
            text: str | None = self.lines.pop(0)
        elif self.replier is not None and self.said:
            text = self.replier(self.said[-1], expect)
        else:
            text = None
        if text is None:
            return None
        self.heard.append(text)
        return Utterance(text, source="script")

    def say(self, prompt: Prompt) -> None:
        self.said.append(prompt)

    def close(self) -> None:
        pass
