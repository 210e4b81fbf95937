"""vosk backend for users with a model directory (``--vosk-model DIR`` or ASSISTANT_VOSK_MODEL).

Replies are decoded with a grammar of the expected answers plus "[unk]" (needs a model with a
dynamic graph, i.e. the small models); an "[unk]" or partial result counts as nothing heard.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from dialogue.channel import Expectation

from audio.biasing import reply_phrases
from audio.text import normalise_transcript
from audio.transcript import Hypothesis, ModelCache, Transcript, heard_clip, merged_hypotheses

__all__ = ["VoskRecogniser", "vosk_grammar", "vosk_hypotheses"]

_MODELS = ModelCache("vosk", "vosk")
N_BEST = 5


def _load(path: Path):
    def build():
        import vosk  # heavy (Kaldi): loaded with the first model
        vosk.SetLogLevel(-1)
        return vosk.Model(str(path))

    return _MODELS.get(str(path), build, lambda first: f"expected a vosk model directory, got {path} ({first})")


def vosk_grammar(phrases) -> str:
    """The JSON grammar list for KaldiRecognizer: the normalised answers, then "[unk]"."""
    kept = [p for p in dict.fromkeys(normalise_transcript(x) for x in phrases) if p]
    return json.dumps([*kept, "[unk]"])


class VoskRecogniser:
    """``make_recogniser("vosk", model_dir)``."""

    name = "vosk"

    def __init__(self, model_path: Path) -> None:
        self.model_path = Path(model_path)

    def load(self):
        return _load(self.model_path)

    def transcribe(self, samples_16k: np.ndarray, expect: Expectation) -> Transcript:
        t0, duration_s, padded, silent = heard_clip(samples_16k, self.name)
        if silent is not None:
            return silent
        from vosk import KaldiRecognizer  # heavy (Kaldi): already loaded with the model

        phrases = reply_phrases(expect) if expect.kind == "reply" else ()
        grammar = vosk_grammar(phrases) if phrases else None
        model = self.load()
        rec = KaldiRecognizer(model, 16000, grammar) if grammar else KaldiRecognizer(model, 16000)
        rec.SetMaxAlternatives(N_BEST)
        rec.AcceptWaveform((np.clip(padded, -1, 1) * 32767).astype("<i2").tobytes())
        hyps = vosk_hypotheses(json.loads(rec.FinalResult()), phrases)
        raw = hyps[0].raw_text if hyps else ""
        text = hyps[0].text if hyps else ""
        rejected = None
        if phrases and text not in phrases:
            text, rejected = "", "not in grammar" if raw else None
        return Transcript(text, raw, self.name, time.perf_counter() - t0, duration_s,
                          confidence=hyps[0].probability if hyps else None, rejected=rejected, bias=grammar,
                          alternatives=tuple(hyps) if text and len(hyps) > 1 else ())


def vosk_hypotheses(result: dict, phrases: tuple[str, ...] = ()) -> list[Hypothesis]:
    """Hypotheses from a vosk result: ``alternatives`` (``SetMaxAlternatives``; each with a
    ``confidence`` that is a total log-likelihood) or the plain ``text``; "[unk]" removed; with
    ``phrases`` (a reply grammar) only complete answers are kept."""
    alts = result.get("alternatives")
    if not alts:
        raw = result.get("text", "")
        t = normalise_transcript(raw.replace("[unk]", " "))
        return [Hypothesis(t, 1.0, None, "nbest", raw)] if t or raw else []
    items = ((normalise_transcript(a.get("text", "").replace("[unk]", " ")), float(a.get("confidence", 0.0)),
              a.get("text", "")) for a in alts)
    return merged_hypotheses(((t, lp, raw) for t, lp, raw in items if not phrases or t in phrases), "nbest")
