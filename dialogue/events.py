"""What the dialogue logs: one small frozen dataclass per kind of event, each with ``to_json()``.

``kind`` names the event in the session log; ``data`` is its fields as JSON-ready values (the
log line is ``{"t_s": ..., "kind": ..., **data}``). Readers (the evaluation, the tests) use
``kind`` and the keys of ``data``.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

from perception.scene import ObjectId

__all__ = ["Event", "Heard", "Parsed", "Matched", "Asked", "Replied", "Widened", "Corrected", "Grounded", "NotFound",
           "Cancelled", "NotUnderstood", "Ignored", "Ended", "Failed", "Said", "LookedAgain"]


@dataclass(frozen=True)
class Event:
    """Base of every logged event."""

    kind: ClassVar[str] = ""

    @property
    def data(self) -> dict[str, Any]:
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, **self.data}


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


@dataclass(frozen=True)
class Heard(Event):
    """An utterance arrived (``state``: the dialogue state it arrived in); recogniser text and
    repairs only when it was spoken."""

    kind: ClassVar[str] = "heard"
    text: str
    source: str
    state: str
    heard_text: str | None = None
    repairs: tuple[tuple[str, str], ...] = ()

    @property
    def data(self) -> dict[str, Any]:
        out: dict[str, Any] = {"text": self.text, "source": self.source, "state": self.state}
        if self.heard_text is not None:
            out["heard_text"] = self.heard_text
        if self.repairs:
            out["repairs"] = [list(r) for r in self.repairs]
        return out


@dataclass(frozen=True)
class Parsed(Event):
    """The language scene graph of the command (readable form, target noun, triplets)."""

    kind: ClassVar[str] = "parsed"
    graph: str
    target: str | None
    triplets: tuple[tuple[str, str, str], ...]


@dataclass(frozen=True)
class Matched(Event):
    """The matcher's candidates (ids and tiers, best first), its stage and trace."""

    kind: ClassVar[str] = "matched"
    candidates: tuple[ObjectId, ...]
    tiers: tuple[tuple[int, int, int], ...]
    stage: str
    missing_name: str | None
    positional: bool
    trace: tuple[str, ...]


@dataclass(frozen=True)
class Asked(Event):
    """A question (``question``: choice or validate), numbered per command; ``hint``: asked again
    with a hint after an answer that was not understood."""

    kind: ClassVar[str] = "asked"
    question: str
    text: str
    options: tuple[str, ...]
    option_ids: tuple[ObjectId, ...]
    number: int
    hint: bool = False


@dataclass(frozen=True)
class Replied(Event):
    """An answer to an open question: ``reply`` its words' form (yes, choice, describe, ...),
    ``index`` the option an ordinal names, ``reading`` what it was understood to mean."""

    kind: ClassVar[str] = "reply"
    reply: str
    index: int | None
    text: str
    reading: str


@dataclass(frozen=True)
class Widened(Event):
    """Every candidate was turned down: the next tier is offered once."""

    kind: ClassVar[str] = "widened"
    candidates: tuple[ObjectId, ...]


@dataclass(frozen=True)
class Corrected(Event):
    """A correction ("no, the red one") chose these candidates, among those left or under the
    command's noun."""

    kind: ClassVar[str] = "corrected"
    candidates: tuple[ObjectId, ...]


@dataclass(frozen=True)
class Grounded(Event):
    """The command ended with this object (its box in pixels) after ``questions`` questions."""

    kind: ClassVar[str] = "grounded"
    object_id: ObjectId
    name: str
    box_xywh: tuple[float, ...]
    questions: int


@dataclass(frozen=True)
class NotFound(Event):
    """A command ended without an object (``status``: not_found, too_many_questions,
    not_understood, no_reply); ``reason`` why input stopped, for no_reply."""

    kind: ClassVar[str] = "not_found"
    status: str
    questions: int
    reason: str | None = None


@dataclass(frozen=True)
class Cancelled(Event):
    """The person cancelled the command ("cancel", "never mind") after ``questions`` questions;
    the session goes on."""

    kind: ClassVar[str] = "cancelled"
    questions: int


@dataclass(frozen=True)
class NotUnderstood(Event):
    """Nothing to go on: ``reason`` (no object named, too long, not an answer) and, for answers,
    how many in a row (``count``)."""

    kind: ClassVar[str] = "not_understood"
    reason: str
    count: int | None = None
    length: int | None = None


@dataclass(frozen=True)
class Ignored(Event):
    """Heard but not acted on: an answer with no question open, a command instead of an answer."""

    kind: ClassVar[str] = "ignored"
    reason: str


@dataclass(frozen=True)
class Ended(Event):
    kind: ClassVar[str] = "ended"
    reason: str
    interrupted: bool = False


@dataclass(frozen=True)
class Failed(Event):
    """A fault inside the engine: the session goes on."""

    kind: ClassVar[str] = "error"
    error: str
    text: str | None


@dataclass(frozen=True)
class Said(Event):
    """A prompt said to the person, written by the session as it is said (``prompt_kind``:
    question, validation, hint, info, result, not_found, goodbye)."""

    kind: ClassVar[str] = "said"
    text: str
    prompt_kind: str
    options: tuple[str, ...]


@dataclass(frozen=True)
class LookedAgain(Event):
    """The second look at a photo or camera frame for what the command names
    (:mod:`perception.vision.second_look`): its requests, what it added and how, the nouns it cannot
    recognise, its options and time, as the looker reported them."""

    kind: ClassVar[str] = "looked_again"
    report: dict = field(default_factory=dict)

    @property
    def data(self) -> dict[str, Any]:
        return dict(self.report)
