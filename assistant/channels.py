"""Text channels: stdin/stdout for people and pipes, and a scripted one for tests and evaluation."""
from __future__ import annotations

import sys
from typing import Callable, Iterable, TextIO

from dialogue.channel import Expectation, Prompt, Utterance

__all__ = ["TextChannel", "ScriptedChannel", "ReplyFunction"]


class TextChannel:
    """Reads one utterance per line from ``input`` and prints prompts to ``output``.

    Works interactively (shows a "> " prompt when input is a terminal) and piped; EOF ends the
    session (``hear`` returns ``None``)."""

    def __init__(self, input: TextIO | None = None, output: TextIO | None = None, echo: bool | None = None) -> None:
        self.input = input or sys.stdin
        self.output = output or sys.stdout
        interactive = hasattr(self.input, "isatty") and self.input.isatty()
        self.prompt_marker = "> " if interactive else ""
        self.echo = (not interactive) if echo is None else echo

    def hear(self, expect: Expectation) -> Utterance | None:
        if self.prompt_marker:
            self.output.write(self.prompt_marker)
            self.output.flush()
        try:
            line = self.input.readline()
        except (UnicodeDecodeError, ValueError):
            return Utterance("", source="text", info={"error": "unreadable input line"})
        if not line:
            return None
        text = line.rstrip("\r\n")
        if self.echo:
            self.output.write(f"you: {text}\n")
        return Utterance(text, source="text")

    def say(self, prompt: Prompt) -> None:
        self.output.write(f"assistant: {prompt.text}\n")
        self.output.flush()

    def close(self) -> None:
        pass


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
