"""What every recogniser shares: :class:`Transcript` and its :class:`Hypothesis` readings, the
:class:`Recogniser` protocol, :class:`RecogniserError`, and :class:`ModelCache` (a backend's
models, loaded once per process). The backends (``audio/backend_*.py``) import this module;
nothing here imports a backend, and :mod:`audio.recognition` picks one by name.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Callable, Hashable, Protocol, runtime_checkable

import numpy as np

from dialogue.channel import Expectation

from audio.vad import speech_spans_s
from audio.wav import pad_silence

__all__ = ["Transcript", "Hypothesis", "Recogniser", "RecogniserError", "ModelCache", "heard_clip", "shares",
           "merged_hypotheses"]


class RecogniserError(RuntimeError):
    """A recogniser that cannot be made or loaded; the message is one line saying what to do."""


@dataclass(frozen=True)
class Hypothesis:
    """One reading of a clip. ``text``: normalised words; ``probability``: its share among the
    clip's hypotheses (they sum to 1); ``logprob``: the recogniser's total log-probability in nats
    (None when the backend gives none); ``source``: ``beam`` (open decoding, n-best), ``answer``
    (an expected answer scored against the clip by forced decoding), ``unoffered`` (an answer the
    open question does not offer, "four" to a choice of three, scored the same way), ``grammar``
    (a JSGF/grammar decode), ``nbest`` (pocketsphinx/vosk n-best)."""

    text: str
    probability: float
    logprob: float | None = None
    source: str = "beam"
    raw_text: str = ""


def shares(logprobs) -> list[float]:
    """Softmax of total log-probabilities: each hypothesis's share of the probability mass."""
    lp = np.asarray(list(logprobs), dtype=np.float64)
    if lp.size == 0:
        return []
    e = np.exp(lp - lp.max())
    return [float(x) for x in e / e.sum()]


def merged_hypotheses(items, source: str) -> list[Hypothesis]:
    """Hypotheses from ``(normalised text, total log-probability, raw text)`` items: the same text
    merged (log-sum of probabilities, the first raw text kept), shares by softmax, best first."""
    merged: dict[str, list] = {}
    for text, lp, raw in items:
        if not text:
            continue
        if text in merged:
            merged[text][0] = float(np.logaddexp(merged[text][0], lp))
        else:
            merged[text] = [float(lp), raw]
    texts = list(merged)
    ps = shares(merged[t][0] for t in texts)
    hyps = [Hypothesis(t, p, merged[t][0], source, merged[t][1]) for t, p in zip(texts, ps)]
    return sorted(hyps, key=lambda h: -h.probability)


@dataclass(frozen=True)
class Transcript:
    """What a recogniser heard in one clip.

    ``text``: normalised words ("" = nothing heard); ``raw_text``: the backend's own output;
    ``latency_s``: wall-clock time of :meth:`Recogniser.transcribe`; ``duration_s``: clip length;
    ``rejected``: why a non-empty hypothesis was dropped ("no speech", "hallucination",
    "not in grammar"), else ``None``; ``bias``: the prompt/grammar used, for logs;
    ``alternatives``: every hypothesis kept, best first (the first one's text is ``text``; empty
    when the backend gives only one); ``answer``: the expected answer the clip was scored as,
    when a choice or yes/no question was open and an answer fitted (else None).
    """

    text: str
    raw_text: str
    backend: str
    latency_s: float
    duration_s: float
    confidence: float | None = None
    rejected: str | None = None
    bias: str | None = None
    alternatives: tuple[Hypothesis, ...] = ()
    answer: str | None = None


@runtime_checkable
class Recogniser(Protocol):
    """Transcribe one clip of 16 kHz mono float32 samples, biased by what is expected."""

    name: str

    def transcribe(self, samples_16k: np.ndarray, expect: Expectation) -> Transcript: ...


class ModelCache:
    """A backend's loaded models, one per key (a model path, with its settings) per process.

    ``lock`` guards loading, and whatever else the backend must not do from two threads at once
    (pocketsphinx decodes under it). ``get`` builds a missing model with ``build()``, which also
    imports the backend's package: an ImportError becomes "<backend> backend needs <package>: pip
    install <package>", any other failure ``bad_model(first line of the error)``, each one
    :class:`RecogniserError` line."""

    def __init__(self, backend: str, package: str) -> None:
        self.backend = backend
        self.package = package
        self.lock = threading.Lock()
        self._models: dict[Hashable, object] = {}

    def get(self, key: Hashable, build: Callable[[], object], bad_model: Callable[[str], str]) -> object:
        with self.lock:
            if key not in self._models:
                try:
                    self._models[key] = build()
                except ImportError:
                    raise RecogniserError(f"{self.backend} backend needs {self.package}: "
                                          f"pip install {self.package}") from None
                except Exception as exc:
                    first = (str(exc).splitlines() or [type(exc).__name__])[0]
                    raise RecogniserError(bad_model(first)) from None
            return self._models[key]


def heard_clip(samples_16k: np.ndarray, backend: str, pad_s: float = 0.3):
    """A clip as a backend takes it: (start time, its length in seconds, the samples padded with
    ``pad_s`` of silence, and the empty "no speech" transcript when voice activity finds none)."""
    t0 = time.perf_counter()
    a = np.asarray(samples_16k, dtype=np.float32).reshape(-1)
    duration_s = a.size / 16000.0
    padded = pad_silence(a, pad_s)
    if speech_spans_s(padded):
        return t0, duration_s, padded, None
    return t0, duration_s, padded, Transcript("", "", backend, time.perf_counter() - t0, duration_s,
                                              rejected="no speech" if a.size else None)
