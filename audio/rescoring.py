"""Scene words the recogniser may have missed, proposed and scored by the recogniser itself.

When the best reading of a command holds a content word the scene does not know ("the cat
closest to the door" in a room with chairs and no cat), the scene words that sound nearest to
it are put in its place and each variant is scored against the clip by forced decoding; the
variants join the hypotheses with their share of the probability, so that grounding, not
spelling, decides ("the chair closest to the door" names something; "the cat ..." does not).
"""
from __future__ import annotations

import math

from audio.repair import PROTECTED_WORDS, edit_distance, phonetic_key
from audio.text import normalise_transcript
from audio.transcript import Hypothesis

__all__ = ["unknown_words", "scene_variants", "rescored", "JOINING_WORDS"]

# Words that join a command's parts, tried in an unknown word's place by the recogniser's likelihood
JOINING_WORDS = ("that", "with", "on", "in", "of", "and")
MAX_UNKNOWN = 1        # unknown words replaced per command (the first: usually the object's noun)
PER_WORD = 3           # scene words tried per unknown word: 2 the model finds likeliest there, 1 nearest in sound


def _sound_distance(a: str, b: str) -> float:
    ka, kb = phonetic_key(a), phonetic_key(b)
    return edit_distance(ka, kb) / max(len(ka), len(kb), 1) + 0.5 * edit_distance(a, b) / max(len(a), len(b), 1)


def unknown_words(raw: str, vocabulary) -> list[int]:
    """Indices of the whitespace tokens of ``raw`` that are content words outside the scene."""
    known = {w for v in vocabulary for w in normalise_transcript(v).split()}
    out = []
    for i, tok in enumerate(raw.split()):
        w = normalise_transcript(tok)
        if len(w) >= 3 and " " not in w and w not in known and w not in PROTECTED_WORDS:
            out.append(i)
    return out[:MAX_UNKNOWN]


def scene_variants(raw: str, vocabulary, next_token=None) -> list[str]:
    """``raw`` with each unknown word replaced by scene words (punctuation kept: "The cat
    closest" -> "The chair closest"): the ones the recogniser itself finds likeliest at that
    place when ``next_token(prefix, word) -> log-probability`` is given, else the
    nearest-sounding ones."""
    targets = sorted({w for v in vocabulary for w in normalise_transcript(v).split()
                      if len(w) >= 3 and w not in PROTECTED_WORDS})
    toks = raw.split()
    out: list[str] = []
    for i in unknown_words(raw, vocabulary):
        tok = toks[i]
        core = normalise_transcript(tok)
        lead = tok[:len(tok) - len(tok.lstrip("\"'(["))]
        trail = tok[len(tok.rstrip(".,!?;:\"')]")):]

        def spelled(t: str) -> str:
            return t.capitalize() if tok[:1].isupper() else t

        by_sound = sorted(targets, key=lambda t: (_sound_distance(core, t), t))
        if next_token is not None:
            prefix = " " + " ".join(toks[:i]) if i else ""
            after_noun = i > 0 and normalise_transcript(toks[i - 1]) not in ("the", "a", "an")
            words = [*targets, *(JOINING_WORDS if after_noun else ())]   # "the sign map says" -> "sign that says"
            likely = sorted(words, key=lambda t: (-next_token(prefix, " " + lead + spelled(t)), t))[:PER_WORD - 1]
            near = list(dict.fromkeys([*likely, *by_sound]))[:PER_WORD]
        else:
            near = by_sound[:PER_WORD]
        for t in near:
            out.append(" ".join([*toks[:i], lead + spelled(t) + trail, *toks[i + 1:]]))
    return out


def rescored(hyps: list[Hypothesis], score_many, raw: str, vocabulary, next_token=None) -> list[Hypothesis]:
    """The hypotheses with the scene variants of the best one added: ``score_many(texts)`` is the
    recogniser's log-probability of each text for the clip, ``next_token`` as for
    :func:`scene_variants`. The best hypothesis shares its probability with its variants in
    proportion to their scores."""
    if not hyps:
        return hyps
    variants = [v for v in scene_variants(raw, vocabulary, next_token)
                if normalise_transcript(v) not in {h.text for h in hyps}]
    if not variants:
        return hyps
    base, *others = score_many([" " + raw.strip(), *(" " + v.strip() for v in variants)])
    scored = list(zip(variants, others))
    weights = [1.0] + [math.exp(min(s - base, 30.0)) for _, s in scored]
    z = sum(weights)
    top = hyps[0]
    out = [Hypothesis(top.text, top.probability * weights[0] / z, top.logprob, top.source, top.raw_text)]
    for (v, s), w in zip(scored, weights[1:]):
        out.append(Hypothesis(normalise_transcript(v), top.probability * w / z, s, "rescored", v))
    merged: dict[str, Hypothesis] = {}
    for h in [*out, *hyps[1:]]:
        if h.text in merged:
            m = merged[h.text]
            merged[h.text] = Hypothesis(m.text, m.probability + h.probability, m.logprob, m.source, m.raw_text)
        else:
            merged[h.text] = h
    return sorted(merged.values(), key=lambda h: -h.probability)

