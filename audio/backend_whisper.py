"""faster-whisper backend: Whisper tiny.en, int8 on CPU, biased by a prompt of expected words.

Settings from measurement (see /work/shared/notes/speech-recognition.md and scripts/bench_speech.py):
beam 5, temperature 0 (no fallback retries), without timestamps, a ``max_new_tokens`` cap whenever
a prompt is given (prompts without a cap loop: "three three three ..."), 0.3 s of silence padding
around every clip, and a Silero VAD gate so that silence and noise give "" instead of "Thank you.".
"""
from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np

from dialogue.channel import Expectation

from .recognition import RecogniserError, Transcript, command_words, reply_phrases
from .text import HALLUCINATIONS, normalise_transcript
from .vad import speech_spans_s
from .wav import pad_silence

__all__ = ["WhisperRecogniser", "whisper_prompt"]

_MODELS: dict[tuple[str, int], object] = {}
_LOCK = threading.Lock()

REPLY_MAX_TOKENS = 12
COMMAND_MAX_TOKENS = 48
PAD_S = 0.3
LONG_CLIP_S = 4.0          # clips longer than this also get whisper's own vad_filter


def _load(path: Path, cpu_threads: int):
    key = (str(path), int(cpu_threads))
    with _LOCK:
        if key not in _MODELS:
            try:
                from faster_whisper import WhisperModel
            except ImportError:
                raise RecogniserError("whisper backend needs faster-whisper: pip install faster-whisper") from None
            try:
                _MODELS[key] = WhisperModel(str(path), device="cpu", compute_type="int8",
                                            cpu_threads=cpu_threads)
            except Exception as exc:
                first = (str(exc).splitlines() or [type(exc).__name__])[0]
                raise RecogniserError(f"expected a loadable whisper model in {path}, got: {first}") from None
        return _MODELS[key]


def whisper_prompt(expect: Expectation) -> tuple[str | None, int]:
    """(initial_prompt, max_new_tokens) for an expectation.

    Reply: the answers listed as a comma list ("Yes, no, the first one, two."), capped at 12
    tokens. Command: scene words and command words, capped at 48 tokens."""
    if expect.kind == "reply":
        phrases = reply_phrases(expect)
        if not phrases:
            return None, REPLY_MAX_TOKENS
        text = ", ".join(phrases)
        return text[0].upper() + text[1:] + ".", REPLY_MAX_TOKENS
    words = command_words(expect)
    if not expect.vocabulary:
        return None, COMMAND_MAX_TOKENS
    return "Grab the " + ", ".join(w for w in words[:60]) + ".", COMMAND_MAX_TOKENS


class WhisperRecogniser:
    """``make_recogniser("whisper")``. ``bias`` False turns prompting off (for benchmarks)."""

    name = "whisper"

    def __init__(self, model_path: Path, *, cpu_threads: int = 2, beam_size: int = 5,
                 bias: bool = True, pad_s: float = PAD_S) -> None:
        self.model_path = Path(model_path)
        self.cpu_threads = cpu_threads
        self.beam_size = beam_size
        self.bias = bias
        self.pad_s = pad_s

    def load(self):
        """Load (or fetch the cached) model now; returns it."""
        return _load(self.model_path, self.cpu_threads)

    def transcribe(self, samples_16k: np.ndarray, expect: Expectation) -> Transcript:
        t0 = time.perf_counter()
        a = np.asarray(samples_16k, dtype=np.float32).reshape(-1)
        duration_s = a.size / 16000.0
        prompt, max_tokens = whisper_prompt(expect) if self.bias else (None, None)
        padded = pad_silence(a, self.pad_s)
        if not speech_spans_s(padded):
            return Transcript("", "", self.name, time.perf_counter() - t0, duration_s,
                              rejected="no speech" if a.size else None, bias=prompt)
        model = self.load()
        long_clip = duration_s > LONG_CLIP_S
        segments, _info = model.transcribe(
            padded, language="en", beam_size=self.beam_size, temperature=0.0,
            without_timestamps=True, condition_on_previous_text=False, initial_prompt=prompt,
            max_new_tokens=max_tokens if prompt else None,
            vad_filter=long_clip,
            vad_parameters={"threshold": 0.25, "speech_pad_ms": 300} if long_clip else None)
        segs = list(segments)         # decoding happens while iterating
        raw = " ".join(s.text.strip() for s in segs).strip()
        text = normalise_transcript(raw)
        logprob = float(np.mean([s.avg_logprob for s in segs])) if segs else None
        rejected = None
        allowed = set(reply_phrases(expect))
        if text in HALLUCINATIONS and text not in allowed and text:
            text, rejected = "", "hallucination"
        return Transcript(text, raw, self.name, time.perf_counter() - t0, duration_s,
                          confidence=None if logprob is None else float(np.exp(logprob)),
                          rejected=rejected, bias=prompt or None)
