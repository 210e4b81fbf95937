"""Reply kinds in one table: what a person may say to the assistant, and what the dialogue does
with each.

A :class:`ReplyKind` row declares one kind: how it is said (:class:`Said`: whole replies and the
first words of short ones, for the kinds that are phrases), the transition it takes when it
answers an open question (:data:`dialogue.flow.Trigger`), and the :class:`Handler` the engine runs
for it, with a question open and with none. :data:`REPLY_KINDS` is the table; the reading of an
utterance (:mod:`dialogue.understanding`) names one of its rows and the engine
(:mod:`dialogue.engine`) runs that row's handler, so nothing else lists the kinds.

Adding a kind that is said in its own words and does what another kind does ("hold on" asks the
question again, as "repeat" does) is one row here. One that does something new also adds its
:class:`Handler` member here and the handler method and its entry in ``engine.HANDLERS`` (a test
checks that every handler has one): two product files and the test that says what it does.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from perception.language.vocabulary import CANCEL_PHRASES, QUIT_PHRASES, REPEAT_PHRASES

from dialogue.flow import Trigger

__all__ = ["Handler", "Said", "ReplyKind", "REPLY_KINDS", "QUIT", "CANCEL", "REPEAT", "EMPTY", "COMMAND", "CHOICE",
           "YES", "NO", "NONE", "EXCLUDE", "CORRECTION", "STRAY_ANSWER", "NOT_UNDERSTOOD", "DESCRIPTION"]


class Handler(Enum):
    """What the engine does with a reading (one method each, ``engine.HANDLERS``)."""

    QUIT = "quit"                        # end the session (an open command ends as no_reply)
    NOTHING_SAID = "nothing_said"        # no question open, nothing said: ask for a command
    STRAY_ANSWER = "stray_answer"        # an answer's words with no question open: say so
    NEW_COMMAND = "new_command"          # a command (one open ends first, as replaced)
    BLANK_REPLY = "blank_reply"          # nothing said to a question: ask it again, nothing counted
    REPEAT = "repeat"                    # ask the question again
    CANCEL = "cancel"                    # end the command as cancelled
    NOT_UNDERSTOOD = "not_understood"    # ask again with a hint; twice in a row ends the command
    EXCLUDE = "exclude"                  # every offered option but the one named
    CHOOSE = "choose"                    # one object (or several, which narrow) picked
    REJECT = "reject"                    # the options turned down, a correction read


@dataclass(frozen=True)
class Said:
    """How a phrase kind is said: one of ``phrases`` as the whole (normalised) reply, or a reply of
    at most ``max_words`` words whose first word is one of ``leads`` ("cancel it"). ``plain``: only
    as the whole reply in its own words, punctuation a word break ("Quit!", not "😀quit😀" or
    "quitтест"; the rule of ``reply_forms.is_quit``)."""

    phrases: frozenset[str]
    leads: tuple[str, ...] = ()
    max_words: int = 0
    plain: bool = False

    def matches(self, words: list[str]) -> bool:
        """``words``: the normalised reply, split."""
        return " ".join(words) in self.phrases or (len(words) <= self.max_words and words[0] in self.leads)


@dataclass(frozen=True)
class ReplyKind:
    """One row of the table. ``name`` is logged as the reading ("reply" events, the log);
    ``handle`` runs with a question open, ``unasked`` with none (None: the kind is then read as a
    stray answer, or never arises); ``said``: for a phrase kind, how it is said (checked in table
    order, before any other form of a reply); ``trigger``: the transition taken as soon as it
    answers an open question (None: its handler takes the one its outcome needs)."""

    name: str
    handle: Handler | None
    unasked: Handler | None = None
    said: Said | None = None
    trigger: Trigger | None = None


# phrase kinds, in the order they are recognised
QUIT = ReplyKind("quit", Handler.QUIT, Handler.QUIT, Said(QUIT_PHRASES, plain=True))
CANCEL = ReplyKind("cancel", Handler.CANCEL, said=Said(CANCEL_PHRASES, ("cancel", "stop", "abort"), 3))
REPEAT = ReplyKind("repeat", Handler.REPEAT, said=Said(REPEAT_PHRASES, ("repeat", "pardon"), 4), trigger="reask")
# kinds read from the form of the words against the open question and the scene
EMPTY = ReplyKind("empty", Handler.BLANK_REPLY, Handler.NOTHING_SAID, trigger="reask")
COMMAND = ReplyKind("command", Handler.NEW_COMMAND, Handler.NEW_COMMAND)
CHOICE = ReplyKind("choice", Handler.CHOOSE, trigger="answer")
YES = ReplyKind("yes", Handler.CHOOSE, trigger="answer")
NO = ReplyKind("no", Handler.REJECT, trigger="answer")
NONE = ReplyKind("none", Handler.REJECT, trigger="answer")
EXCLUDE = ReplyKind("exclude", Handler.EXCLUDE, trigger="answer")
CORRECTION = ReplyKind("correction", Handler.REJECT, trigger="answer")
NOT_UNDERSTOOD = ReplyKind("not_understood", Handler.NOT_UNDERSTOOD)
STRAY_ANSWER = ReplyKind("stray_answer", None, Handler.STRAY_ANSWER)

REPLY_KINDS: tuple[ReplyKind, ...] = (QUIT, CANCEL, REPEAT, EMPTY, COMMAND, CHOICE, YES, NO, NONE, EXCLUDE, CORRECTION,
                                      NOT_UNDERSTOOD, STRAY_ANSWER)

# Not a row: a description among the options, still to be placed by the policy
# (``understanding.placed``); the engine places it before it runs any handler.
DESCRIPTION = ReplyKind("description", None)
