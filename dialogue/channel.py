"""The one interface the dialogue talks through: hear an utterance, say a prompt.

Text (stdin/stdout), live voice (microphone + speaker) and recorded audio (WAV files) all
implement :class:`Channel`; the dialogue never knows which one it uses.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol, runtime_checkable

ExpectKind = Literal["command", "reply"]
PromptKind = Literal["question", "validation", "hint", "info", "result", "not_found", "goodbye"]


@dataclass(frozen=True)
class Expectation:
    """What the dialogue expects to hear next; speech channels use it to bias recognition.

    ``vocabulary``: words that may occur (scene object names, attributes, predicates for a command;
    the options' words for a reply). ``replies``: short complete answers that fit the open question
    ("yes", "no", "the first one", "two", ...). ``options``: the option phrases as asked.
    """

    kind: ExpectKind = "command"
    vocabulary: tuple[str, ...] = ()
    replies: tuple[str, ...] = ()
    options: tuple[str, ...] = ()


@dataclass(frozen=True)
class Utterance:
    """What the person said, as text. ``text == ""`` means nothing was heard (silence, noise).

    ``heard_text`` is the recogniser's raw output before repair; ``repairs`` lists
    ``(heard word(s), replaced by)`` pairs; ``source`` names the channel ("text", "speech", "script").
    ``alternatives``: the readings of speech as ``(text, probability)``, most probable first
    (the recogniser's hypotheses, each repaired, probabilities summing to 1); empty for typed
    text, which has one certain reading. ``confidence``: how sure the recogniser is of ``text``.
    """

    text: str
    source: str = "text"
    heard_text: str | None = None
    repairs: tuple[tuple[str, str], ...] = ()
    confidence: float | None = None
    duration_s: float | None = None
    audio_path: str | None = None
    info: dict = field(default_factory=dict, compare=False)
    alternatives: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class Prompt:
    """Something the assistant says. ``options`` are the option phrases of a question and
    ``option_ids`` the scene objects they name (for annotated pictures and simulated users);
    ``option_groups`` the objects each option stands for when options are groups ("the gray one")."""

    text: str
    kind: PromptKind = "info"
    options: tuple[str, ...] = ()
    option_ids: tuple = ()
    option_groups: tuple[tuple, ...] = ()


@runtime_checkable
class Channel(Protocol):
    """Hear an utterance, say a prompt. ``hear`` returns ``None`` when input has ended (EOF,
    end of a recorded script, Ctrl-C): the session then ends cleanly."""

    def hear(self, expect: Expectation) -> Utterance | None: ...

    def say(self, prompt: Prompt) -> None: ...

    def close(self) -> None: ...
