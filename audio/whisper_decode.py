"""Whisper below ``WhisperModel.transcribe``: one encoding of a clip, then an n-best beam decode
and forced scoring of given texts against the same encoding.

``WhisperDecoder.nbest`` returns the beam's hypotheses with their total log-probabilities (the
same settings as the transcribe path: temperature 0, no timestamps, the prompt as previous text,
a token cap). ``WhisperDecoder.score`` is the log-probability the model gives a text for the clip
(teacher-forced through CTranslate2's ``align``, which returns each text token's probability);
``WhisperDecoder.first_token_logprobs`` the distribution over the first token, used to shortlist
which expected answers are worth scoring. A short clip costs one encoding whatever is asked.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["WhisperDecoder", "Encoded", "surface_form"]


@dataclass(frozen=True)
class Encoded:
    """A clip's encoder output, its number of feature frames, and the decoder start tokens
    (previous-text prompt + start-of-transcript + no-timestamps)."""

    output: object
    n_frames: int
    start: tuple[int, ...]


def surface_form(answer: str) -> str:
    """How Whisper writes a short spoken answer: " Two.", " The second one."."""
    a = answer.strip()
    return " " + (a[:1].upper() + a[1:] + ".") if a else ""


class WhisperDecoder:
    """Low-level decoding on a loaded ``faster_whisper.WhisperModel``."""

    def __init__(self, model) -> None:
        from faster_whisper.tokenizer import Tokenizer  # heavy (faster-whisper): with the model
        from faster_whisper.transcribe import get_suppressed_tokens

        self.model = model
        self.tok = Tokenizer(model.hf_tokenizer, model.model.is_multilingual, task="transcribe", language="en")
        self.suppress = list(get_suppressed_tokens(self.tok, [-1]))
        self._first: dict[str, int] = {}

    def encode(self, samples_16k: np.ndarray, prompt: str | None, window_s: float | None = None) -> Encoded:
        """Encode a clip in Whisper's 30 s window, or (``window_s``) a shorter one that still holds
        the clip: the encoder's cost grows with the window (audio/closed_set.py)."""
        from faster_whisper.audio import pad_or_trim  # heavy (faster-whisper): with the model

        feats = self.model.feature_extractor(np.asarray(samples_16k, dtype=np.float32))[..., :-1]
        n_frames = int(feats.shape[-1])
        full = int(self.model.feature_extractor.nb_max_frames)  # 30 s
        frames = full if window_s is None else min(full, max(n_frames, int(round(window_s * 100))))
        frames += frames % 2          # the encoder halves the frames with a stride of 2
        out = self.model.encode(pad_or_trim(feats, frames))
        prev = self.tok.encode(" " + prompt.strip()) if prompt else []
        start = self.model.get_prompt(self.tok, prev, without_timestamps=True)
        return Encoded(out, n_frames, tuple(start))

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
        tokens = self.tok.encode(text)
        if not tokens:
            return float("-inf")
        res = self.model.model.align(enc.output, list(enc.start), [tokens], enc.n_frames, median_filter_width=1)[0]
        p = np.clip(np.asarray(res.text_token_probs, dtype=np.float64), 1e-12, 1.0)
        return float(np.log(p).sum())

    def first_token_logprobs(self, enc: Encoded, prefix: str = "") -> np.ndarray:
        """log P(next token | clip, prompt, ``prefix`` already written) over the vocabulary."""
        written = self.tok.encode(prefix) if prefix else []
        start = list(enc.start) + written
        res = self.model.model.generate(enc.output, [start], beam_size=1, max_length=len(start) + 1,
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
