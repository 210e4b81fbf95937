"""What a recogniser is biased towards while the dialogue expects a command or an answer: the
complete answers that fit an open question, the words of a command, every single word.
"""
from __future__ import annotations

from dialogue.channel import Expectation
from perception.language.vocabulary import COMMAND_VERBS, NUMBER_WORDS, ORDINAL_WORDS

from audio.text import normalise_transcript

__all__ = ["COMMAND_WORDS", "reply_phrases", "answer_phrases", "unoffered_answers", "command_words", "bias_words"]

# Words of commands in general (the scene adds its own names, attributes and predicates).
COMMAND_WORDS = (
    *COMMAND_VERBS, "up", "me", "at", "where", "is", "the", "a", "an", "that", "this", "one", "on", "in", "under",
    "next", "to", "near", "behind", "in front of", "left", "right", "of", "between", "with", "please",
)
_ANSWER_WORDS = ("yes", "no", *ORDINAL_WORDS[:4], *NUMBER_WORDS[:4], "the", "number", "none", "neither", "other")


def _unique(items) -> tuple[str, ...]:
    out: list[str] = []
    for it in items:
        t = normalise_transcript(it)
        if t and t not in out:
            out.append(t)
    return tuple(out)


def reply_phrases(expect: Expectation) -> tuple[str, ...]:
    """The complete answers that fit: ``expect.replies`` then the option phrases, normalised."""
    return _unique((*expect.replies, *expect.options))


_RELATION_START = frozenset({"on", "in", "next", "under", "near", "behind", "above", "below", "beside", "by",
                             "with", "against", "at", "of", "holding", "wearing", "inside", "from", "left", "right",
                             "closest", "nearest", "that", "which"})


def answer_phrases(expect: Expectation) -> tuple[str, ...]:
    """What a person may answer, for scoring a clip: :func:`reply_phrases`, then each option said
    by what sets it apart ("the cup on the sofa" -> "the one on the sofa")."""
    extra = []
    for o in reply_phrases(Expectation("reply", options=expect.options)):
        words = o.split()
        at = next((i for i, w in enumerate(words[1:], 1) if w in _RELATION_START), None)
        if at is not None and at >= 2:
            extra.append("the one " + " ".join(words[at:]))
    return _unique((*reply_phrases(expect), *extra))


def unoffered_answers(expect: Expectation) -> tuple[str, ...]:
    """One-word answers a person may give that an open choice does not offer, for scoring a clip
    against beside the answers that it does: the numbers and ordinals past its options ("four" or
    "fourth" to a choice of three), "no" and "yes"; () when no choice is open."""
    n = len(expect.options)
    if expect.kind != "reply" or n == 0:
        return ()
    offered = set(answer_phrases(expect))
    return tuple(w for w in (*NUMBER_WORDS[n:], *ORDINAL_WORDS[n:], "no", "yes") if w not in offered)


def command_words(expect: Expectation) -> tuple[str, ...]:
    """Scene vocabulary first, then the general command words, normalised and de-duplicated."""
    return _unique((*expect.vocabulary, *COMMAND_WORDS))


def bias_words(expect: Expectation) -> tuple[str, ...]:
    """Every word a recogniser may be biased towards for this expectation (single words)."""
    phrases = reply_phrases(expect) + tuple(_unique(expect.vocabulary))
    if expect.kind == "command":
        phrases += command_words(expect)
    else:
        phrases += _ANSWER_WORDS
    words: list[str] = []
    for p in phrases:
        for w in p.split():
            if w not in words:
                words.append(w)
    return tuple(words)
