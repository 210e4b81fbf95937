"""Whisper below ``WhisperModel.transcribe``: one encoding of a clip, then an n-best beam decode
and forced scoring of given texts against the same encoding.

``WhisperDecoder.nbest`` returns the beam's hypotheses with their total log-probabilities (the
same settings as the transcribe path: temperature 0, no timestamps, the prompt as previous text,
a token cap). ``WhisperDecoder.score`` is the log-probability the model gives a text for the clip
(teacher-forced through CTranslate2's ``align``, which returns each text token's probability);
``WhisperDecoder.first_token_logprobs`` the distribution over the first token, used to shortlist
which expected answers are worth scoring. A short clip costs one encoding whatever is asked.

The encoder's cost grows with its window, and Whisper's window is 30 s. A command of two or three
seconds can be encoded in a window just holding it (``window_s``); but the decoder, trained on
speech followed by the encoding of silence up to 30 s, then does not find the end: it repeats
the command ("the car the car ..."). So with ``spliced`` the short window's encoder frames are
followed by the frames of 30 s of silence, encoded once per model (:meth:`WhisperDecoder.silence`,
kept in the cache folder, where set-up or the first use writes it): the decoder sees what it was
trained on, and the encoder runs over a tenth of the window. Forced scoring (``score``,
``first_token_logprobs``) needs no end and reads the short window alone (``Encoded.scoring``),
which also makes each scoring cheaper.
"""
from __future__ import annotations

import hashlib
import os
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.blas import one_blas_thread

__all__ = ["WhisperDecoder", "Encoded", "surface_form", "silence_cache_path"]

SILENCE_FORMAT = "igsg-whisper-silence/1"


@dataclass(frozen=True)
class Encoded:
    """A clip's encoder output for decoding (``output``), its number of feature frames, the
    decoder start tokens (previous-text prompt + start-of-transcript + no-timestamps), and the
    output forced scoring reads (``scoring``; None: ``output``)."""

    output: object
    n_frames: int
    start: tuple[int, ...]
    scoring: object = None

    @property
    def for_scoring(self):
        return self.output if self.scoring is None else self.scoring


def silence_cache_path(model_path: str | os.PathLike, folder: str | os.PathLike | None = None) -> Path:
    """Where the encoding of 30 s of silence of the model in ``model_path`` is kept: the project's
    cache folder, named by the model's folder and its weights' size and time."""
    if folder is None:
        from perception.language.wordnet import cache_dir  # the project's one cache folder
        folder = cache_dir()
    p = Path(model_path)
    parts = [str(p.resolve()), SILENCE_FORMAT]
    weights = p / "model.bin"
    if weights.is_file():
        st = weights.stat()
        parts += [str(st.st_size), str(st.st_mtime_ns)]
    return Path(folder) / f"whisper-silence-{hashlib.sha1(chr(0).join(parts).encode()).hexdigest()[:12]}.npy"


def surface_form(answer: str) -> str:
    """How Whisper writes a short spoken answer: " Two.", " The second one."."""
    a = answer.strip()
    return " " + (a[:1].upper() + a[1:] + ".") if a else ""


class WhisperDecoder:
    """Low-level decoding on a loaded ``faster_whisper.WhisperModel``."""

    def __init__(self, model, model_path: str | os.PathLike | None = None) -> None:
        from faster_whisper.tokenizer import Tokenizer  # heavy (faster-whisper): with the model
        from faster_whisper.transcribe import get_suppressed_tokens

        one_blas_thread()    # the log-mel features are numpy products: the same bits whatever loaded first
        self.model = model
        self.tok = Tokenizer(model.hf_tokenizer, model.model.is_multilingual, task="transcribe", language="en")
        self.suppress = list(get_suppressed_tokens(self.tok, [-1]))
        self._first: dict[str, int] = {}
        self._silence: np.ndarray | None = None
        self._silence_lock = threading.Lock()
        self.model_path = model_path      # names the cached silence encoding (None: not kept)

    def _encode_frames(self, samples_16k: np.ndarray, window_s: float | None):
        from faster_whisper.audio import pad_or_trim  # heavy (faster-whisper): with the model

        feats = self.model.feature_extractor(np.asarray(samples_16k, dtype=np.float32))[..., :-1]
        n_frames = int(feats.shape[-1])
        full = int(self.model.feature_extractor.nb_max_frames)  # 30 s
        frames = full if window_s is None else min(full, max(n_frames, int(round(window_s * 100))))
        frames += frames % 2          # the encoder halves the frames with a stride of 2
        return self.model.encode(pad_or_trim(feats, frames)), n_frames, frames < full

    def encode(self, samples_16k: np.ndarray, prompt: str | None, window_s: float | None = None,
               spliced: bool = False) -> Encoded:
        """Encode a clip in Whisper's 30 s window, or (``window_s``) a shorter one that still holds
        the clip: the encoder's cost grows with the window (audio/closed_set.py). ``spliced``: the
        short window followed by the encoding of silence, for decoding to the end (module docstring)."""
        out, n_frames, short = self._encode_frames(samples_16k, window_s)
        prev = self.tok.encode(" " + prompt.strip()) if prompt else []
        start = tuple(self.model.get_prompt(self.tok, prev, without_timestamps=True))
        if not (spliced and short):
            return Encoded(out, n_frames, start)
        import ctranslate2  # with faster-whisper, already loaded

        head = np.asarray(out)
        full = self.silence().copy()
        full[:, :head.shape[1]] = head[:, :full.shape[1]]
        return Encoded(ctranslate2.StorageView.from_array(full), n_frames, start, scoring=out)

    def silence(self, folder: str | os.PathLike | None = None) -> np.ndarray:
        """The encoder's output for 30 s of silence (1 x frames x width, float32): read from the
        cache folder, else computed once (one full encoding) and written there (atomically)."""
        if self._silence is not None:
            return self._silence
        with self._silence_lock:
            if self._silence is None:
                self._silence = self._read_or_make_silence(folder)
        return self._silence

    def _read_or_make_silence(self, folder) -> np.ndarray:
        path = silence_cache_path(self.model_path, folder) if self.model_path else None
        full_s = self.model.feature_extractor.nb_max_frames / 100
        if path is not None and path.is_file():
            try:
                got = np.load(path, allow_pickle=False)
                frames = int(self.model.feature_extractor.nb_max_frames) // 2    # the encoder halves them
                if got.ndim == 3 and got.shape[:2] == (1, frames) and got.dtype == np.float32 and np.isfinite(got).all():
                    return got
            except (OSError, ValueError):
                pass       # a damaged file is made again
        out, _, _ = self._encode_frames(np.zeros(int(full_s * 16000), np.float32), None)
        got = np.ascontiguousarray(np.asarray(out), dtype=np.float32)
        if path is not None:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
                with tmp.open("wb") as fh:
                    np.save(fh, got)
                os.replace(tmp, path)
            except OSError:
                pass       # a read-only cache folder: computed again by the next process
        return got

    def nbest(self, enc: Encoded, *, beam_size: int = 5, n: int = 5,
              max_new_tokens: int | None = None) -> tuple[list[tuple[str, float]], float]:
        """([(raw text, total log-probability incl. end of text)], no-speech probability), best first."""
        start = list(enc.start)
        cap = self.model.max_length if max_new_tokens is None else min(len(start) + max_new_tokens,
                                                                      self.model.max_length)
        res = self.model.model.generate(
            enc.output, [start], beam_size=beam_size, num_hypotheses=max(1, min(n, beam_size)),
            length_penalty=1, max_length=cap, return_scores=True, return_no_speech_prob=True,
            suppress_blank=True, suppress_tokens=self.suppress)[0]
        out: list[tuple[str, float]] = []
        for ids, score in zip(res.sequences_ids, res.scores):
            words = [t for t in ids if t < self.tok.eot]
            # CTranslate2's score is the total log-probability over (length ** length_penalty)
            out.append((self.tok.decode(words).strip(), float(score) * max(len(ids), 1)))
        return out, float(res.no_speech_prob)

    def score(self, enc: Encoded, text: str) -> float:
        """Total log-probability of ``text`` (as written, e.g. " Two.") given the clip."""
        return self.score_many(enc, [text])[0]

    def score_many(self, enc: Encoded, texts) -> list[float]:
        """:meth:`score` of each text (-inf for an empty one). One ``align`` call per text: a batch
        (the encoding repeated per text) measured slower on a command with its scene prompt, 0.68 s
        against 0.53 s for the whole recognition of a clip with four scored variants."""
        out = []
        for text in texts:
            tokens = self.tok.encode(text)
            if not tokens:
                out.append(float("-inf"))
                continue
            res = self.model.model.align(enc.for_scoring, list(enc.start), [tokens], enc.n_frames,
                                         median_filter_width=1)[0]
            p = np.clip(np.asarray(res.text_token_probs, dtype=np.float64), 1e-12, 1.0)
            out.append(float(np.log(p).sum()))
        return out

    def first_token_logprobs(self, enc: Encoded, prefix: str = "") -> np.ndarray:
        """log P(next token | clip, prompt, ``prefix`` already written) over the vocabulary."""
        written = self.tok.encode(prefix) if prefix else []
        start = list(enc.start) + written
        res = self.model.model.generate(enc.for_scoring, [start], beam_size=1, max_length=len(start) + 1,
                                        return_logits_vocab=True, suppress_blank=False, suppress_tokens=[])[0]
        # one row per token of the sequence, the prefix's own tokens included: the row after them
        rows = np.asarray(res.logits[0], dtype=np.float64)
        rows = rows.reshape(-1, rows.shape[-1])
        logits = rows[min(len(written), rows.shape[0] - 1)]
        m = logits.max()
        return logits - (m + np.log(np.exp(logits - m).sum()))

    def first_token(self, text: str) -> int | None:
        if text not in self._first:
            ids = self.tok.encode(text)
            self._first[text] = ids[0] if ids else -1
        t = self._first[text]
        return None if t < 0 else t
