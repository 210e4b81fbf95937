"""pocketsphinx 5 backend: bundled en-us acoustic model; the bundled LM for commands, a JSGF
grammar of the expected answers for replies (a hypothesis that is not a complete answer is
rejected, so "the" or "third" alone give "").
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from dialogue.channel import Expectation

from audio.biasing import reply_phrases
from audio.text import normalise_transcript
from audio.transcript import Hypothesis, ModelCache, Transcript, heard_clip

__all__ = ["PocketsphinxRecogniser", "jsgf_grammar", "nbest_hypotheses"]

_DECODERS = ModelCache("pocketsphinx", "pocketsphinx")   # its lock also serialises decoding
_LOCK = _DECODERS.lock


def _load(path: Path):
    def build():
        from pocketsphinx import Decoder  # heavy (a native library): loaded with the first model
        return Decoder(hmm=str(path / "en-us"), lm=str(path / "en-us.lm.bin"),
                       dict=str(path / "cmudict-en-us.dict"), loglevel="FATAL")

    return _DECODERS.get(str(path), build, lambda first: f"expected a pocketsphinx model in {path}, got: {first}")


def _jsgf_token(word: str) -> str:
    return word.replace("'", "\\'")


def jsgf_grammar(phrases, known=lambda w: True) -> tuple[str, tuple[str, ...]]:
    """(JSGF text, the phrases it accepts) for complete answers; phrases with a word the
    dictionary lacks (``known(word)`` false) are left out. Raises ValueError when none is left."""
    kept = tuple(p for p in dict.fromkeys(normalise_transcript(x) for x in phrases)
                 if p and all(known(w) for w in p.split()))
    if not kept:
        raise ValueError(f"expected at least one answer the dictionary knows, got {tuple(phrases)!r}")
    alts = " | ".join(" ".join(_jsgf_token(w) for w in p.split()) for p in kept)
    return f"#JSGF V1.0;\ngrammar reply;\npublic <reply> = {alts} ;\n", kept


class PocketsphinxRecogniser:
    """``make_recogniser("pocketsphinx")``."""

    name = "pocketsphinx"

    def __init__(self, model_path: Path) -> None:
        self.model_path = Path(model_path)
        self._grammars: dict[tuple[str, ...], tuple[str, tuple[str, ...]]] = {}

    def load(self):
        return _load(self.model_path)

    def _reply_search(self, decoder, phrases: tuple[str, ...]) -> tuple[str, tuple[str, ...]]:
        if phrases not in self._grammars:
            text, kept = jsgf_grammar(phrases, known=lambda w: decoder.lookup_word(w) is not None)
            name = f"reply{len(self._grammars)}"
            decoder.add_jsgf_string(name, text)
            self._grammars[phrases] = (name, kept)
        return self._grammars[phrases]

    def transcribe(self, samples_16k: np.ndarray, expect: Expectation) -> Transcript:
        t0, duration_s, padded, silent = heard_clip(samples_16k, self.name)
        if silent is not None:
            return silent
        decoder = self.load()
        phrases = reply_phrases(expect) if expect.kind == "reply" else ()
        accepted: tuple[str, ...] = ()
        bias = None
        with _LOCK:
            if phrases:
                try:
                    search, accepted = self._reply_search(decoder, phrases)
                    bias = "grammar: " + " | ".join(accepted)
                except ValueError:
                    search = "_default"
            else:
                search = "_default"
            decoder.activate_search(search)
            pcm = (np.clip(padded, -1, 1) * 32767).astype("<i2").tobytes()
            decoder.start_utt()
            decoder.process_raw(pcm, full_utt=True)
            decoder.end_utt()
            hyp = decoder.hyp()
            raw = hyp.hypstr if hyp is not None else ""
            nbest = nbest_hypotheses(decoder, accepted if search != "_default" else ()) if raw else []
        text = normalise_transcript(raw)
        rejected = None
        if accepted and search != "_default" and text not in accepted:
            text, rejected = "", "not in grammar" if raw else None
        if text and any(h.text == text for h in nbest):   # the decoder's best path first
            nbest = [h for h in nbest if h.text == text] + [h for h in nbest if h.text != text]
        alts = tuple(nbest) if text and len(nbest) > 1 and nbest[0].text == text else ()
        return Transcript(text, raw, self.name, time.perf_counter() - t0, duration_s,
                          confidence=alts[0].probability if alts else None,
                          rejected=rejected, bias=bias, alternatives=alts)


def nbest_hypotheses(decoder, accepted: tuple[str, ...] = (), n: int = 5, scan: int = 20) -> list[Hypothesis]:
    """The decoder's n-best after an utterance, distinct normalised texts (only complete grammar
    answers when ``accepted`` is given), shares proportional to pocketsphinx's n-best scores."""
    acc: dict[str, list] = {}
    for i, h in enumerate(decoder.nbest()):
        if i >= scan or len(acc) >= n:
            break
        if h is None or not h.hypstr:   # the n-best iterator yields None past its last path on some clips
            continue
        t = normalise_transcript(h.hypstr)
        if not t or (accepted and t not in accepted):
            continue
        w = max(float(h.score), 1e-9)
        if t in acc:
            acc[t][0] += w
        else:
            acc[t] = [w, h.hypstr]
    z = sum(v[0] for v in acc.values()) or 1.0
    hyps = [Hypothesis(t, v[0] / z, None, "grammar" if accepted else "nbest", v[1]) for t, v in acc.items()]
    return sorted(hyps, key=lambda h: -h.probability)
