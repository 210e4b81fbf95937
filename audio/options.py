"""Speech settings the assistant embeds in its own options, and the recognisers they make."""
from __future__ import annotations

import os
from dataclasses import dataclass

from audio.recognition import BACKENDS, VOSK_MODEL_ENV, make_recogniser
from audio.transcript import Recogniser, RecogniserError

__all__ = ["SpeechOptions", "make_recognisers"]


def _positive(name: str, value, *, integer: bool = False) -> None:
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds) or value <= 0:
        raise ValueError(f"expected {name} > 0, got {value!r}")


@dataclass(frozen=True)
class SpeechOptions:
    """How to hear and speak.

    ``backend`` recognises commands; ``reply_backend`` answers to questions (None: the same as
    ``backend``; measured, whisper with a prompt listing the answers beats pocketsphinx's JSGF
    grammar on human digits, see scripts/bench_speech.py). ``model_path``: a whisper
    (CTranslate2) or pocketsphinx model directory for the backend; ``vosk_model``: the vosk model
    directory (else ``$ASSISTANT_VOSK_MODEL``). Live input: an utterance ends after
    ``silence_s`` without speech; ``no_speech_timeout_s`` without any speech gives "" (re-ask);
    ``max_utterance_s`` caps a recording. ``voice``/``rate_wpm``: the espeak-ng voice and speed of
    prompts. ``repair``: map misheard words to scene words.
    """

    backend: str = "whisper"
    reply_backend: str | None = None
    model_path: str | None = None
    vosk_model: str | None = None
    silence_s: float = 0.6
    no_speech_timeout_s: float = 8.0
    max_utterance_s: float = 15.0
    voice: str | None = None
    rate_wpm: int | None = None
    sample_rate_hz: int = 16000
    repair: bool = True
    cpu_threads: int = 2

    def __post_init__(self) -> None:
        for name in ("backend", "reply_backend"):
            v = getattr(self, name)
            if v is None and name == "reply_backend":
                continue
            if v not in BACKENDS:
                raise ValueError(f"expected {name} one of {', '.join(BACKENDS)}, got {v!r}")
        for name in ("silence_s", "no_speech_timeout_s", "max_utterance_s"):
            _positive(name, getattr(self, name))
        _positive("sample_rate_hz", self.sample_rate_hz, integer=True)
        _positive("cpu_threads", self.cpu_threads, integer=True)
        if self.rate_wpm is not None:
            _positive("rate_wpm", self.rate_wpm, integer=True)

    @property
    def replies_with(self) -> str:
        return self.reply_backend or self.backend

    def model_for(self, backend: str) -> str | None:
        """The model directory the options give for ``backend`` (None: the packaged one)."""
        if backend == "vosk":
            return self.vosk_model or os.environ.get(VOSK_MODEL_ENV) or None
        return self.model_path if backend == self.backend else None


def make_recognisers(options: SpeechOptions) -> tuple[Recogniser, Recogniser]:
    """(command recogniser, reply recogniser); one object when both use the same backend.
    Raises :class:`RecogniserError` (one line) for a model that cannot be found."""
    if not isinstance(options, SpeechOptions):
        raise RecogniserError(f"expected SpeechOptions, got {type(options).__name__}")
    cmd = make_recogniser(options.backend, options.model_for(options.backend),
                          cpu_threads=options.cpu_threads)
    if options.replies_with == options.backend:
        return cmd, cmd
    rep = make_recogniser(options.replies_with, options.model_for(options.replies_with),
                          cpu_threads=options.cpu_threads)
    return cmd, rep
