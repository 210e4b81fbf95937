"""Recogniser output -> plain words: lower case, no punctuation, digits as words.

"Four." -> "four", "2." -> "two", "the 2nd one" -> "the second one", "10" -> "ten".
Also the list of whisper's known hallucinations on clips without speech.
"""
from __future__ import annotations

import re

from perception.language.vocabulary import fold_text

__all__ = ["normalise_transcript", "number_words", "is_hallucination", "HALLUCINATIONS"]

_UNITS = ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
          "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen",
          "eighteen", "nineteen"]
_TENS = ["", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"]
_ORDINAL = {"one": "first", "two": "second", "three": "third", "five": "fifth", "eight": "eighth",
            "nine": "ninth", "twelve": "twelfth"}

# What whisper writes on silence, noise and clicks (seen on these machines and widely reported).
HALLUCINATIONS = frozenset({
    "", "you", "thank you", "thanks", "thank you very much", "thanks for watching",
    "thank you for watching", "bye", "bye bye", "okay", "oh", "uh", "um", "hmm", "mm", "ah",
    "so", "the", "i", "and", "music", "applause", "silence", "blank audio",
    "ooh", "whoa", "wow", "huh", "aha", "oops", "hm", "mhm", "eh", "ha", "haha", "ow", "ugh",
})


def number_words(n: int) -> str:
    """0..999 as English words ("21" -> "twenty one"); larger numbers stay as digits."""
    if n < 0 or n > 999:
        return str(n)
    if n < 20:
        return _UNITS[n]
    if n < 100:
        t, u = divmod(n, 10)
        return _TENS[t] + ("" if u == 0 else " " + _UNITS[u])
    h, rest = divmod(n, 100)
    return _UNITS[h] + " hundred" + ("" if rest == 0 else " and " + number_words(rest))


def _ordinal_words(n: int) -> str:
    words = number_words(n).split(" ")
    last = words[-1]
    if last in _ORDINAL:
        words[-1] = _ORDINAL[last]
    elif last.endswith("y"):
        words[-1] = last[:-1] + "ieth"
    elif last.isalpha():
        words[-1] = last + "th"
    return " ".join(words)


_ORD_RE = re.compile(r"\b(\d+)(st|nd|rd|th)\b")
_NUM_RE = re.compile(r"\b\d+\b")
_APOS = re.compile(r"[\u2018\u2019`]")
_NONWORD = re.compile(r"[^a-z0-9' ]+")
_SPACES = re.compile(r"\s+")
_BRACKETED = re.compile(r"[\[\(\*][^\]\)\*]*[\]\)\*]")   # "[BLANK_AUDIO]", "(music)", "*cough*"


def normalise_transcript(text: str) -> str:
    """Lower case, punctuation removed (apostrophes inside words kept), numbers as words."""
    t = _APOS.sub("'", fold_text(text))
    t = _BRACKETED.sub(" ", t)
    t = t.replace("-", " ").replace("%", " percent")
    t = re.sub(r"(\d),(\d{3})", r"\1\2", t)
    t = _ORD_RE.sub(lambda m: " " + _ordinal_words(int(m.group(1))) + " ", t)
    t = _NUM_RE.sub(lambda m: " " + number_words(int(m.group(0))) + " ", t)
    t = _NONWORD.sub(" ", t)
    words = [w.strip("'") for w in _SPACES.split(t)]
    return " ".join(w for w in words if w)


def is_hallucination(text: str) -> bool:
    """True for a normalised text that whisper typically invents on a clip without speech."""
    return normalise_transcript(text) in HALLUCINATIONS
