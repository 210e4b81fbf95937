"""The words every layer shares, each list in one place, and the text normalisers.

Command verbs, ordinal and number words, and the short answers to a question (yes, no, none of
them, repeat, cancel, quit) are read by the language parser (command prefixes), reply
understanding (``dialogue``), speech biasing and repair (``audio``). The parser's grammar lists
(determiners, prepositions, adjectives, ...) stay in :mod:`perception.language.word_lists`.

Normalisers: :func:`fold_text` (Unicode to plain lower-case letters) is the first step of every
other one: :func:`normalise_utterance` here, the parser's ``split_words``, the lexicon's
``normalise_name`` and the recogniser's ``normalise_transcript``.
"""
from __future__ import annotations

import re
import unicodedata

__all__ = [
    "fold_text", "normalise_utterance", "COMMAND_VERBS", "NOUN_LIKE_VERBS", "REQUEST_LEADS", "ORDINAL_WORDS", "ORDINALS",
    "NUMBER_WORDS", "YES_PHRASES", "NO_PHRASES", "NONE_PHRASES", "REPEAT_PHRASES", "CANCEL_PHRASES",
    "QUIT_PHRASES", "YES_LEADS", "NO_LEADS", "SHORT_ANSWERS", "choice_words", "with_article",
]

# --- commands ----------------------------------------------------------------------------------
# Verbs that start a command ("grab the cup", "hand me the cup"); recognisers are biased towards
# them and repair never changes them.
COMMAND_VERBS: tuple[str, ...] = (
    "grab", "pick", "take", "bring", "give", "get", "hand", "show", "point", "find", "fetch", "pass", "locate",
    "select", "choose", "move",
)
# Command verbs that are nouns too ("the hand", "a point"): the parser strips them only together
# with what follows ("hand me", "point to").
NOUN_LIKE_VERBS = frozenset({"hand", "pass", "point", "move"})
# Words before a command that are not a verb ("can you ...", "where is ...").
REQUEST_LEADS: tuple[str, ...] = ("where", "can you", "could you", "would you", "i want", "i need", "look for")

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
YES_LEADS: tuple[str, ...] = ("yes", "yeah", "yep")
NO_LEADS: tuple[str, ...] = ("no", "nope", "nah")
YES_PHRASES = frozenset({
    *YES_LEADS, "yup", "yea", "ya", "sure", "correct", "right", "exactly", "affirmative", "ok", "okay",
    "indeed", "true", "definitely", "absolutely", "certainly", "aye", "uh-huh", "yes please", "that's it",
    "that is it", "that's the one", "that's right", "that is right", "it is", "that one", "this one", "of course",
    "you got it", "bingo", "precisely", "sure thing", "uh huh", "mm hmm", "yes it is", "that's correct",
    "thats it", "thats right", "yes that one", "yes that's it", "yes that's right", "yes correct", "yeah that one"})
NO_PHRASES = frozenset({
    *NO_LEADS, "wrong", "incorrect", "negative", "not that one", "not this one", "not that", "not really",
    "no way", "no it isn't", "no it's not", "that's wrong", "that's not it", "not it", "wrong one", "no thanks",
    "not quite", "no no", "that is wrong", "it isn't", "it's not", "nay", "nope not that one", "no not that one",
    "thats wrong", "that's not the one", "thats not it", "the other one"})
NONE_PHRASES = frozenset({
    "none", "none of them", "neither", "neither of them", "none of those", "nothing", "not any of them",
    "none of these", "not those", "neither one", "no none of them", "no neither", "no one of them", "another one",
    "a different one", "something else", "none of the above", "no none", "no not those", "not any of those",
    "no none of those", "no not any of them", "not these", "none of these ones"})
REPEAT_PHRASES = frozenset({
    "repeat", "say that again", "again", "pardon", "what", "come again", "sorry", "huh", "repeat that",
    "can you repeat", "can you repeat that", "say again", "what did you say", "pardon me", "excuse me",
    "could you repeat that", "please repeat", "repeat please", "one more time", "i didn't hear you",
    "i didn't catch that", "sorry what", "what was that"})
CANCEL_PHRASES = frozenset({
    "cancel", "stop", "never mind", "nevermind", "forget it", "abort", "cancel that", "stop it", "forget about it",
    "no stop", "leave it", "don't bother", "cancel please", "scratch that"})
QUIT_PHRASES = frozenset({
    "quit", "exit", "goodbye", "bye", "good bye", "shut down", "that's all", "that is all", "we're done", "done"})
# the short complete answers to a yes/no question (for speech biasing)
SHORT_ANSWERS: tuple[str, ...] = ("yes", "no", "yeah", "nope", "that's it", "not that one", "repeat", "cancel")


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
