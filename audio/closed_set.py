"""Closed-set replies fast: a yes/no, a digit or another one-word answer read from one decoder step
on a short encoder window, with the full recogniser only when that step is unsure.

Whisper's encoder costs the same for any clip in its 30 s window, most of a reply's latency; a
short window (``QUICK_WINDOW_S``, holding the padded clip) costs a fraction of it, but Whisper
decodes such windows less reliably ("one one one ...", digits for words). So the short window is
asked one thing only: the distribution of the first token. The probability of the tokens that
spell each one-word expected answer is summed (" Two", " two", " 2"); when one answer holds at
least ``QUICK_SURE`` of it and ``QUICK_SHARE`` of every first token that is a word (punctuation
and empty tokens take some mass on short windows and say nothing), the reply is that answer.
Anything else (a phrase answer such as "the second one", another word, a split distribution, a
long clip) goes to the full recogniser, which then decides as before. On the benchmark's 120 FSDD
and 120 one/two/three clips (238 past the voice gate) these settings decided 169 and got none
wrong; stricter ones (0.6, 0.95) decided 133, looser ones (0.3, 0.8) 192, also none wrong. Measured on ../shared/data/speech by scripts/bench_speech.py
(backend ``whisper-noquick`` is the same recogniser without this step).
"""
from __future__ import annotations

import numpy as np

from audio.text import normalise_transcript

__all__ = ["QUICK_MAX_CLIP_S", "QUICK_MAX_SPEECH_S", "QUICK_SHARE", "QUICK_SURE", "QUICK_WINDOW_S", "one_word_answers", "quick_answer"]

QUICK_WINDOW_S = 2.0       # the short encoder window (s); a longer padded clip gets its own length
QUICK_MAX_CLIP_S = 1.6     # longer replies are not one word: the full recogniser
# and so is speech (the voice gate's spans, padding included) longer than this: one word spans
# 0.9-1.6 s (FSDD p50 0.94, one/two/three max 1.57, espeak-ng "yes" 1.37), a phrase beginning
# with one ("yes that's it", "no the red one", "two of them") 1.67-2.2 s, whose first word alone
# would lose the rest
QUICK_MAX_SPEECH_S = 1.6
QUICK_SURE = 0.5           # the first token's probability an answer's spellings must hold
QUICK_SHARE = 0.9          # and their share of the word tokens among the first tokens
TOP_TOKENS = 20            # first tokens looked at (the spellings of the answers are among them)


def one_word_answers(answers) -> frozenset[str]:
    """The expected answers that are one word ("yes", "two", "neither"): the only ones a first word decides."""
    return frozenset(a for a in answers if a and " " not in a)


def quick_answer(dec, padded: np.ndarray, prompt: str | None, answers,
                 window_s: float = QUICK_WINDOW_S, sure: float = QUICK_SURE,
                 share: float = QUICK_SHARE) -> tuple[str, float] | None:
    """(answer, its share of the word tokens) when one one-word answer holds ``sure`` of the first
    token and ``share`` of the word tokens, else None. The share is the recogniser's confidence,
    as the share of the beam is on the full path: how sure it is among the words it might have heard.

    ``dec``: an audio.whisper_decode.WhisperDecoder; ``padded``: the clip as the recogniser pads it;
    ``prompt``: the reply prompt the full recogniser would use."""
    words = one_word_answers(answers)
    if not words:
        return None
    # an answer that begins another answer ("no" and "none of them"): its first word decides nothing
    words = frozenset(w for w in words if not any(a != w and a.split()[0] == w for a in answers))
    if not words:
        return None
    enc = dec.encode(padded, prompt, window_s=window_s)
    lp = dec.first_token_logprobs(enc)
    mass: dict[str, float] = {}
    wordy = 0.0
    for t in np.argsort(-lp)[:TOP_TOKENS]:
        word = normalise_transcript(dec.tok.decode([int(t)]))
        p = float(np.exp(lp[t]))
        wordy += p if word else 0.0
        if word in words:
            mass[word] = mass.get(word, 0.0) + p
    if not mass:
        return None
    best = max(mass, key=lambda w: mass[w])
    return (best, min(1.0, mass[best] / wordy)) if mass[best] >= sure and mass[best] >= share * wordy else None
