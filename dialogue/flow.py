"""The dialogue flow as data: the states, the ``transitions`` table (:data:`TRANSITIONS`) and its
triggers (:data:`Trigger`), the command in progress and the machine's model that holds it.
What each kind of reply does is the table in :mod:`dialogue.replies`; :mod:`dialogue.engine`
runs both."""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Literal

from perception.language_graph import LanguageGraph
from perception.language.vocabulary import SHORT_ANSWERS, choice_words
from perception.scene import SceneGraph

from dialogue.grounding.belief import Belief
from dialogue.grounding.candidates import Candidate, MatchResult
from dialogue.channel import Expectation, Prompt, PromptKind
from dialogue.events import Event
from dialogue.policy import Move
from dialogue.result import GroundingResult

__all__ = ["State", "Trigger", "TRANSITIONS", "Turn", "CommandInProgress", "MachineModel", "question_prompt", "ask_kind",
           "expectation"]


class State(Enum):
    WAITING_COMMAND = "waiting_command"
    GROUNDING = "grounding"
    WAITING_REPLY = "waiting_reply"
    GROUNDED = "grounded"
    NOT_FOUND = "not_found"
    CANCELLED = "cancelled"
    ENDED = "ended"


Trigger = Literal["command", "ask", "answer", "reask", "found", "give_up", "cancel", "end", "recover"]

_DONE = [State.GROUNDED, State.NOT_FOUND, State.CANCELLED]
_IDLE = [State.WAITING_COMMAND, *_DONE]
# ``command`` opens the command in progress (its argument); every way out of it closes it.
TRANSITIONS: list[dict] = [
    {"trigger": "command", "source": [*_IDLE, State.WAITING_REPLY], "dest": State.GROUNDING, "before": "open_command"},
    {"trigger": "ask", "source": State.GROUNDING, "dest": State.WAITING_REPLY},
    {"trigger": "answer", "source": State.WAITING_REPLY, "dest": State.GROUNDING},
    {"trigger": "reask", "source": State.WAITING_REPLY, "dest": State.WAITING_REPLY},
    {"trigger": "found", "source": State.GROUNDING, "dest": State.GROUNDED, "after": "close_command"},
    {"trigger": "give_up", "source": [State.GROUNDING, State.WAITING_REPLY], "dest": State.NOT_FOUND,
     "after": "close_command"},
    {"trigger": "cancel", "source": [State.GROUNDING, State.WAITING_REPLY], "dest": State.CANCELLED,
     "after": "close_command"},
    {"trigger": "end", "source": "*", "dest": State.ENDED, "after": "close_command"},
    {"trigger": "recover", "source": "*", "dest": State.WAITING_COMMAND, "after": "close_command"},
]

@dataclass(frozen=True)
class Turn:
    prompts: tuple[Prompt, ...]
    events: tuple[Event, ...]
    expect: Expectation
    result: GroundingResult | None = None
    ended: bool = False
    earlier: tuple[GroundingResult, ...] = ()  # commands this turn closed before ``result`` (one replaced)

    @property
    def results(self) -> tuple[GroundingResult, ...]:
        """Every result line this turn owes, in order: one per command the person gave."""
        return (*self.earlier, *((self.result,) if self.result is not None else ()))


@dataclass
class CommandInProgress:
    """The command in progress: what was said, what matched, what is left, what was asked."""

    text: str
    graph: LanguageGraph
    match: MatchResult
    candidates: list[Candidate]
    questions: int = 0
    misunderstood: int = 0
    rejections: int = 0
    rejected_ids: set = field(default_factory=set)
    widened: bool = False
    move: Move | None = None
    asked: list = field(default_factory=list)
    belief: Belief | None = None        # spoken commands: the belief over what was heard and meant
    belief_asked: bool = False          # the belief has asked its question for this command


def question_prompt(move: Move, kind: PromptKind, text: str | None = None) -> Prompt:
    groups = tuple(o.ids for o in move.options) if any(o.members for o in move.options) else ()
    return Prompt(move.text if text is None else text, kind, tuple(o.text for o in move.options),
                  tuple(o.object_id for o in move.options), groups)


def ask_kind(move: Move) -> PromptKind:
    return "question" if move.kind == "choice" else "validation"


class MachineModel:
    """The machine's model: the state and the command in progress, changed only by the table."""

    state: State
    command: CommandInProgress | None = None

    def open_command(self, command: CommandInProgress | None = None) -> None:
        self.command = command

    def close_command(self, *_: object) -> None:
        self.command = None


def expectation(scene: SceneGraph, move: Move | None) -> Expectation:
    """What to expect next: a command in the scene's words, or an answer to ``move``'s question."""
    if move is None:
        return Expectation("command", vocabulary=tuple(sorted(scene.vocabulary())), replies=(), options=())
    opts = tuple(o.text for o in move.options)
    vocab = sorted({w for t in opts for w in t.split()})
    replies = choice_words(len(opts)) if move.kind == "choice" else SHORT_ANSWERS
    return Expectation("reply", vocabulary=tuple(vocab), replies=replies, options=opts)
