"""The words every layer shares, each list in one place, and the text normalisers.

Command verbs, ordinal and number words, and the short answers to a question (yes, no, none of
them, repeat, cancel, quit) are read by the language parser (command prefixes), reply
understanding (``dialogue``), speech biasing and repair (``audio``). The parser's grammar lists
(determiners, prepositions, adjectives, ...) stay in :mod:`perception.language.word_lists`. The
words are data (``data/vocabulary.tsv``), read once; the counting words stay here (their order
is their value).

Normalisers: :func:`fold_text` (Unicode to plain lower-case letters) is the first step of every
other one: :func:`normalise_utterance` here, the parser's ``split_words``, the lexicon's
``normalise_name`` and the recogniser's ``normalise_transcript``.
"""
from __future__ import annotations

import re
import unicodedata

from perception.language.data_files import read_rows

__all__ = [
    "fold_text", "normalise_utterance", "COMMAND_VERBS", "NOUN_LIKE_VERBS", "REQUEST_LEADS", "ORDINAL_WORDS", "ORDINALS",
    "NUMBER_WORDS", "YES_PHRASES", "NO_PHRASES", "NONE_PHRASES", "REPEAT_PHRASES", "CANCEL_PHRASES",
    "QUIT_PHRASES", "YES_LEADS", "NO_LEADS", "SHORT_ANSWERS", "choice_words", "with_article",
]

_ROWS = read_rows("vocabulary")     # data/vocabulary.tsv


def _listed(name: str) -> tuple[str, ...]:
    return tuple(e for e, _, _ in _ROWS[name])


# --- commands ----------------------------------------------------------------------------------
# Verbs that start a command ("grab the cup", "hand me the cup"); recognisers are biased towards
# them and repair never changes them.
COMMAND_VERBS: tuple[str, ...] = _listed("COMMAND_VERBS")
# Command verbs that are nouns too ("the hand", "a point"): the parser strips them only together
# with what follows ("hand me", "point to").
NOUN_LIKE_VERBS = frozenset(_listed("NOUN_LIKE_VERBS"))
# Words before a command that are not a verb ("can you ...", "where is ...").
REQUEST_LEADS: tuple[str, ...] = _listed("REQUEST_LEADS")

# --- counting ----------------------------------------------------------------------------------
ORDINAL_WORDS: tuple[str, ...] = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth",
                                  "ninth", "tenth")
NUMBER_WORDS: tuple[str, ...] = ("one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")
# every ordinal form, counting from 1 ("2nd" -> 2)
ORDINALS: dict[str, int] = {
    **{w: i + 1 for i, w in enumerate(ORDINAL_WORDS)},
    **{f"{i}{s}": i for i, s in ((1, "st"), (2, "nd"), (3, "rd"), (4, "th"), (5, "th"), (6, "th"))},
}

# --- short answers to a question ---------------------------------------------------------------
YES_LEADS: tuple[str, ...] = _listed("YES_LEADS")
NO_LEADS: tuple[str, ...] = _listed("NO_LEADS")
YES_PHRASES = frozenset({*YES_LEADS, *_listed("YES_PHRASES")})
NO_PHRASES = frozenset({*NO_LEADS, *_listed("NO_PHRASES")})
NONE_PHRASES = frozenset(_listed("NONE_PHRASES"))
REPEAT_PHRASES = frozenset(_listed("REPEAT_PHRASES"))
CANCEL_PHRASES = frozenset(_listed("CANCEL_PHRASES"))
QUIT_PHRASES = frozenset(_listed("QUIT_PHRASES"))
# the short complete answers to a yes/no question (for speech biasing)
SHORT_ANSWERS: tuple[str, ...] = _listed("SHORT_ANSWERS")


def choice_words(n_options: int) -> tuple[str, ...]:
    """Short complete answers to a choice question of ``n_options`` (for speech biasing)."""
    ords, nums = ORDINAL_WORDS[:n_options], NUMBER_WORDS[:n_options]
    return tuple([f"the {o} one" for o in ords] + list(nums) + [f"number {n}" for n in nums]
                 + ["the last one", "none of them", "neither", "repeat", "cancel"])


# --- normalisers -------------------------------------------------------------------------------
def fold_text(text: str) -> str:
    """Unicode to plain lower-case letters: full-width forms folded, accents dropped ("cüp" -> "cup")."""
    t = unicodedata.normalize("NFKD", unicodedata.normalize("NFKC", str(text)))
    return "".join(c for c in t if not unicodedata.combining(c)).lower()


_NORM = re.compile(r"[^a-z0-9' \-]")
_DIGITS = {str(i + 1): w for i, w in enumerate(NUMBER_WORDS[:6])}


def normalise_utterance(text: str) -> str:
    """Folded, no punctuation, digits as words ("2." -> "two"), single spaces."""
    t = _NORM.sub(" ", fold_text(text).replace("-", " "))
    return " ".join(_DIGITS.get(w, w) for w in t.split())


# --- articles ----------------------------------------------------------------------------------
# Spelling decides "a"/"an" except where the first sound is not the first letter's: a unicorn,
# a one-way sign, a European car; an hour, an honest answer.
_A_DESPITE_VOWEL = ("uni", "use", "usu", "uten", "eu", "one", "once", "ewe", "ukulele", "uranium")
_AN_DESPITE_CONSONANT = ("hour", "honest", "honour", "honor", "heir")


_INDEFINITE = {"someone": "anyone", "somebody": "anyone", "anyone": "anyone", "anybody": "anyone",
               "something": "anything", "anything": "anything"}


def with_article(noun: str) -> str:
    """'unicorn' -> 'a unicorn', 'apple' -> 'an apple', 'hour glass' -> 'an hour glass';
    'someone' -> 'anyone' (as in "I can't see anyone")."""
    low = noun.lower()
    if low in _INDEFINITE:
        return _INDEFINITE[low]
    vowel = low[:1] in ("a", "e", "i", "o", "u")
    if vowel and low.startswith(_A_DESPITE_VOWEL):
        vowel = False
    elif not vowel and low.startswith(_AN_DESPITE_CONSONANT):
        vowel = True
    return ("an " if vowel else "a ") + noun
