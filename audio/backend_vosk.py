"""vosk backend for users with a model directory (``--vosk-model DIR`` or ASSISTANT_VOSK_MODEL).

Replies are decoded with a grammar of the expected answers plus "[unk]" (needs a model with a
dynamic graph, i.e. the small models); an "[unk]" or partial result counts as nothing heard.
"""
from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import numpy as np

from dialogue.channel import Expectation

from .recognition import RecogniserError, Transcript, reply_phrases
from .text import normalise_transcript
from .vad import speech_spans_s
from .wav import pad_silence

__all__ = ["VoskRecogniser", "vosk_grammar"]

_MODELS: dict[str, object] = {}
_LOCK = threading.Lock()


def _load(path: Path):
    key = str(path)
    with _LOCK:
        if key not in _MODELS:
            try:
                import vosk
            except ImportError:
                raise RecogniserError("vosk backend needs vosk: pip install vosk") from None
            vosk.SetLogLevel(-1)
            try:
                _MODELS[key] = vosk.Model(str(path))
            except Exception as exc:
                first = (str(exc).splitlines() or [type(exc).__name__])[0]
                raise RecogniserError(f"expected a vosk model directory, got {path} ({first})") from None
        return _MODELS[key]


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
        t0 = time.perf_counter()
        a = np.asarray(samples_16k, dtype=np.float32).reshape(-1)
        duration_s = a.size / 16000.0
        padded = pad_silence(a, 0.3)
        if not speech_spans_s(padded):
            return Transcript("", "", self.name, time.perf_counter() - t0, duration_s,
                              rejected="no speech" if a.size else None)
        from vosk import KaldiRecognizer

        phrases = reply_phrases(expect) if expect.kind == "reply" else ()
        grammar = vosk_grammar(phrases) if phrases else None
        model = self.load()
        rec = KaldiRecognizer(model, 16000, grammar) if grammar else KaldiRecognizer(model, 16000)
        rec.AcceptWaveform((np.clip(padded, -1, 1) * 32767).astype("<i2").tobytes())
        raw = json.loads(rec.FinalResult()).get("text", "")
        text = normalise_transcript(raw.replace("[unk]", " "))
        rejected = None
        if phrases and text not in phrases:
            text, rejected = "", "not in grammar" if raw else None
        return Transcript(text, raw, self.name, time.perf_counter() - t0, duration_s,
                          rejected=rejected, bias=grammar)
