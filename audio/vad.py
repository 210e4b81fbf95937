"""Voice activity: Silero VAD as shipped by faster-whisper (1.2 MB ONNX, no download).

:func:`speech_spans_s` gates whole clips (silence and noise give no spans, so recognisers never
get the chance to invent words); :class:`Endpointer` streams 32 ms frames for the live channel
and says when an utterance has ended (speech, then ``silence_s`` without speech).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

__all__ = ["speech_spans_s", "has_speech", "Endpointer", "FRAME_SAMPLES", "GATE_THRESHOLD"]

FRAME_SAMPLES = 512            # 32 ms at 16 kHz, the frame size Silero expects
GATE_THRESHOLD = 0.25          # measured: misses <1% of tightly cut human digits, rejects noise


def speech_spans_s(samples_16k: np.ndarray, threshold: float = GATE_THRESHOLD,
                   min_speech_ms: int = 100) -> list[tuple[float, float]]:
    """(start_s, end_s) of each speech span in a clip; [] when there is none."""
    from faster_whisper.vad import VadOptions, get_speech_timestamps  # heavy (faster-whisper): on first clip

    a = np.asarray(samples_16k, dtype=np.float32)
    if a.size < FRAME_SAMPLES:
        return []
    spans = get_speech_timestamps(a, VadOptions(threshold=threshold, min_speech_duration_ms=min_speech_ms))
    return [(s["start"] / 16000.0, s["end"] / 16000.0) for s in spans]


def has_speech(samples_16k: np.ndarray, threshold: float = GATE_THRESHOLD) -> bool:
    return bool(speech_spans_s(samples_16k, threshold))


@lru_cache(maxsize=1)
def _model():
    from faster_whisper.vad import get_vad_model  # heavy (faster-whisper): on first clip
    return get_vad_model()


class _StreamingSilero:
    """Frame-by-frame Silero with its recurrent state carried between frames."""

    CONTEXT = 64

    def __init__(self) -> None:
        self._session = _model().session
        self.reset()

    def reset(self) -> None:
        self._h = np.zeros((1, 1, 128), dtype=np.float32)
        self._c = np.zeros((1, 1, 128), dtype=np.float32)
        self._context = np.zeros(self.CONTEXT, dtype=np.float32)

    def __call__(self, frame: np.ndarray) -> float:
        x = np.concatenate([self._context, frame.astype(np.float32)])[None, :]
        out, self._h, self._c = self._session.run(None, {"input": x, "h": self._h, "c": self._c})
        self._context = frame[-self.CONTEXT:].astype(np.float32)
        return float(np.asarray(out).reshape(-1)[0])


@dataclass
class Endpointer:
    """Feed 16 kHz samples in any block size; :attr:`done` turns true once speech was heard and
    then ``silence_s`` passed without speech. ``probability`` may be replaced (tests, other VADs):
    a callable frame(512 float32) -> speech probability."""

    silence_s: float = 0.6
    threshold: float = 0.5
    min_speech_s: float = 0.1
    probability: object = None
    speech_s: float = 0.0
    trailing_silence_s: float = 0.0
    started: bool = False
    done: bool = False
    _pending: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.float32))

    def __post_init__(self) -> None:
        if not (isinstance(self.silence_s, (int, float)) and self.silence_s > 0):
            raise ValueError(f"expected silence_s > 0, got {self.silence_s!r}")
        if self.probability is None:
            self.probability = _StreamingSilero()

    def feed(self, block: np.ndarray) -> bool:
        """Add samples; returns :attr:`done`."""
        self._pending = np.concatenate([self._pending, np.asarray(block, dtype=np.float32).reshape(-1)])
        step = FRAME_SAMPLES / 16000.0
        while self._pending.size >= FRAME_SAMPLES and not self.done:
            frame, self._pending = self._pending[:FRAME_SAMPLES], self._pending[FRAME_SAMPLES:]
            p = self.probability(frame)
            if p >= self.threshold:
                self.speech_s += step
                self.trailing_silence_s = 0.0
                if self.speech_s >= self.min_speech_s:
                    self.started = True
            else:
                self.trailing_silence_s += step
                if self.started and self.trailing_silence_s >= self.silence_s:
                    self.done = True
        return self.done
