"""faster-whisper backend: Whisper tiny.en, int8 on CPU, biased by a prompt of expected words.

Settings from measurement (see /work/shared/notes/speech-recognition.md and scripts/bench_speech.py):
beam 5, temperature 0 (no fallback retries), without timestamps, a ``max_new_tokens`` cap whenever
a prompt is given (prompts without a cap loop: "three three three ..."), 0.3 s of silence padding
around every clip, and a Silero VAD gate so that silence and noise give "" instead of "Thank you.".

Clips up to LONG_CLIP_S are encoded once and decoded below ``transcribe`` (audio/whisper_decode.py):
the beam's n-best becomes the transcript's hypotheses; while a question is open the expected
answers are scored against the clip by forced decoding and the best one is taken unless the
open transcription beats it by ANSWER_MARGIN nats ("Today." for a clear "two" is scored as
"two"), except when the beam's best already is an expected answer holding BEAM_SURE of the beam
(a clear "two": no forced decoding, which is most of an answer's latency); a command's words the scene does not know get scene words in their place, scored the
same way (audio/rescoring.py).
"""
from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np

from dialogue.channel import Expectation

from audio.biasing import answer_phrases, command_words, reply_phrases, unoffered_answers
from audio.closed_set import QUICK_MAX_CLIP_S, QUICK_MAX_SPEECH_S, QUICK_WINDOW_S, quick_answer
from audio.rescoring import rescored
from audio.text import HALLUCINATIONS, normalise_transcript
from audio.transcript import Hypothesis, ModelCache, Transcript, merged_hypotheses, shares
from audio.vad import GATE_THRESHOLD, speech_spans_s
from audio.wav import pad_silence
from audio.whisper_decode import WhisperDecoder, surface_form

__all__ = ["WhisperRecogniser", "whisper_prompt", "score_answers", "beam_hypotheses", "words_first"]

_MODELS = ModelCache("whisper", "faster-whisper")
_DECODER_LOCK = threading.Lock()

REPLY_MAX_TOKENS = 12
COMMAND_MAX_TOKENS = 48
PAD_S = 0.3
LONG_CLIP_S = 4.0          # clips longer than this go through whisper's own vad_filter (one hypothesis)
ANSWER_MARGIN = 3.0        # nats an expected answer may score below the open transcription
SHORTLIST = 3              # expected answers scored per clip (by their first token's likelihood)
OVERLAP_SHORTLIST = 2      # and those sharing the most words with what the beam heard
OFF_TOPIC_MARGIN = 8.0     # the margin when the open transcription is short and answers nothing
# A reply clip whose voice activity stays under the gate but reaches FAINT_THRESHOLD (a digit
# cut to 0.3 s) is decoded, and kept only when the open beam's best is itself an expected answer
# with Whisper's no-speech probability at most FAINT_NO_SPEECH: never forced onto an answer.
FAINT_THRESHOLD = 0.15
FAINT_NO_SPEECH = 0.5
BEAM_SURE = 0.9            # the beam's best is an expected answer with this share: no forced scoring
# A command is encoded in a window holding its padded clip and WINDOW_MARGIN_S more (at least
# WINDOW_MIN_S), spliced with the encoding of silence up to 30 s (audio/whisper_decode.py): the
# encoder's cost falls with the window. Open transcription of 125 clips (the 16 human sentences and
# 109 dev-suite commands in four espeak-ng voice names, three distinct voices), word error rate / time: 30 s window 0.168 / 1x,
# spliced at least 3 s 0.146 / 0.24x, at least 5 s 0.132 / 0.24x (without splicing, 6 s: 0.255,
# the decoder repeating the command).
WINDOW_MIN_S = 5.0
WINDOW_MARGIN_S = 1.0
# An answer the question does not offer ("four" to a choice of three) is scored too, when the open
# transcription is no expected answer, if its first token alone is within this many nats of the best
# answer's score (a text scores at most its first token's log-probability, so one further below
# holds under 1 % of the best answer's share)
UNOFFERED_BOUND = 5.0
_CONTROL = frozenset({"quit", "exit", "stop", "cancel", "repeat", "goodbye", "bye"})


def _load(path: Path, cpu_threads: int):
    def build():
        from faster_whisper import WhisperModel  # heavy (CTranslate2): loaded with the first model
        return WhisperModel(str(path), device="cpu", compute_type="int8", cpu_threads=cpu_threads)

    return _MODELS.get((str(path), int(cpu_threads)), build,
                       lambda first: f"expected a loadable whisper model in {path}, got: {first}")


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
    """``make_recogniser("whisper")``. ``bias`` False turns prompting off (for benchmarks);
    ``score_answers`` False turns off scoring the expected answers (open transcription only);
    ``n_best``: how many beam hypotheses are kept; ``answer_margin``: how many nats an expected
    answer may score below the open transcription and still be taken; ``rescore``: score scene
    words in place of a command's unknown words (audio/rescoring.py); ``quick``: a one-word reply
    read first from a short encoder window when it is clear (audio/closed_set.py); ``short_window``:
    a command encoded in a window just holding it, spliced with silence (``WINDOW_MIN_S``)."""

    name = "whisper"

    def __init__(self, model_path: Path, *, cpu_threads: int = 2, beam_size: int = 5,
                 bias: bool = True, pad_s: float = PAD_S, score_answers: bool = True,
                 n_best: int = 5, answer_margin: float = ANSWER_MARGIN, rescore: bool = True,
                 beam_sure: float = BEAM_SURE, quick: bool = True, short_window: bool = True) -> None:
        self.model_path = Path(model_path)
        self.cpu_threads = cpu_threads
        self.beam_size = beam_size
        self.bias = bias
        self.pad_s = pad_s
        self.score_answers = score_answers
        self.n_best = n_best
        self.answer_margin = answer_margin
        self.rescore = rescore
        self.beam_sure = beam_sure
        self.quick = quick
        self.short_window = short_window
        self._decoder = None
        self._heard = False      # an utterance came: warming skips its silent clip

    def warm(self) -> None:
        """Load the model, the decoder and the voice-activity model, then (unless an utterance
        came first) run half a second of silence through the encoder (a short window) and one
        decoder step, so the first utterance pays no one-time cost (audio/warm.py)."""
        dec = self.decoder()
        if self.short_window:
            dec.silence()            # read (or made once, then kept) before the first command
        speech_spans_s(np.zeros(8000, np.float32), GATE_THRESHOLD)
        if not self._heard:  # a short window: the first utterance must not wait behind a 30 s encoding
            enc = dec.encode(np.zeros(8000, np.float32), None, window_s=QUICK_WINDOW_S)
            dec.first_token_logprobs(enc)

    def load(self):
        """Load (or fetch the cached) model now; returns it."""
        return _load(self.model_path, self.cpu_threads)

    def decoder(self):
        if self._decoder is None:
            model = self.load()
            with _DECODER_LOCK:  # warming and the first utterance may ask at once
                if self._decoder is None:
                    self._decoder = WhisperDecoder(model, self.model_path)
        return self._decoder

    def transcribe(self, samples_16k: np.ndarray, expect: Expectation) -> Transcript:
        t0 = time.perf_counter()
        self._heard = True
        a = np.asarray(samples_16k, dtype=np.float32).reshape(-1)
        duration_s = a.size / 16000.0
        prompt, max_tokens = whisper_prompt(expect) if self.bias else (None, None)
        padded = pad_silence(a, self.pad_s)
        faint = False
        spans = speech_spans_s(padded, GATE_THRESHOLD)
        if not spans:   # a faint reply may still be heard: see FAINT_THRESHOLD
            faint = (expect.kind == "reply" and bool(reply_phrases(expect)) and duration_s <= LONG_CLIP_S
                     and bool(speech_spans_s(padded, FAINT_THRESHOLD)))
            if not faint:
                return Transcript("", "", self.name, time.perf_counter() - t0, duration_s,
                                  rejected="no speech" if a.size else None, bias=prompt)
        if duration_s > LONG_CLIP_S:
            return self._transcribe_long(padded, expect, prompt, max_tokens, t0, duration_s)
        dec = self.decoder()
        if self.quick and not faint and expect.kind == "reply" and duration_s <= QUICK_MAX_CLIP_S \
                and spans[-1][1] - spans[0][0] <= QUICK_MAX_SPEECH_S:
            quick = quick_answer(dec, padded, prompt, answer_phrases(expect))
            if quick is not None:
                word, p = quick
                hyp = Hypothesis(word, 1.0, float(np.log(p)), "answer", word)
                return Transcript(word, word, self.name, time.perf_counter() - t0, duration_s, confidence=p,
                                  bias=prompt or None, alternatives=(hyp,), answer=word)
        if self.short_window and expect.kind == "command":
            enc = dec.encode(padded, prompt, window_s=max(WINDOW_MIN_S, padded.size / 16000 + WINDOW_MARGIN_S),
                             spliced=True)
        else:
            enc = dec.encode(padded, prompt)
        nbest, no_speech = dec.nbest(enc, beam_size=self.beam_size, n=self.n_best,
                                     max_new_tokens=max_tokens if prompt else None)
        raw, top_lp = nbest[0] if nbest else ("", float("-inf"))
        n_tokens = max(1, len(dec.tok.encode(" " + raw)) + 1)
        if no_speech > 0.6 and top_lp / n_tokens < -1.0:      # faster-whisper's own no-speech rule
            return Transcript("", raw, self.name, time.perf_counter() - t0, duration_s,
                              rejected="no speech", bias=prompt)
        allowed = reply_phrases(expect)
        if faint:     # a faint clip counts only when the open beam itself hears an expected answer
            beam = beam_hypotheses(nbest)
            if not beam or beam[0].text not in answer_phrases(expect) or no_speech > FAINT_NO_SPEECH:
                return Transcript("", raw, self.name, time.perf_counter() - t0, duration_s,
                                  rejected="no speech", bias=prompt)
            hyps, answer = beam, beam[0].text
        elif expect.kind == "reply" and allowed and self.score_answers:
            answers = answer_phrases(expect)
            beam = beam_hypotheses(nbest)
            if beam and beam[0].text in answers and beam[0].probability >= self.beam_sure:
                hyps, answer = beam, beam[0].text      # the beam itself heard an answer, surely
            else:
                hyps, answer = score_answers(dec, enc, nbest, answers, self.answer_margin,
                                             unoffered=unoffered_answers(expect))
        else:
            hyps, answer = beam_hypotheses(nbest), None
            if expect.kind == "command" and expect.vocabulary and self.rescore and nbest:
                hyps = rescored(hyps, lambda texts: dec.score_many(enc, texts), nbest[0][0], expect.vocabulary,
                                next_token_scorer(dec, enc))
        text, rejected = (hyps[0].text if hyps else ""), None
        if not answer and text in HALLUCINATIONS and text not in set(allowed) and text:
            hyps = words_first(hyps) if expect.kind == "command" else []
            text = hyps[0].text if hyps else ""
            rejected = None if hyps else "hallucination"
        conf = hyps[0].probability if (hyps and answer) else float(np.exp(top_lp / n_tokens))
        return Transcript(text, raw, self.name, time.perf_counter() - t0, duration_s, confidence=conf,
                          rejected=rejected, bias=prompt or None, alternatives=tuple(hyps) if text else (),
                          answer=answer)

    def _transcribe_long(self, padded, expect, prompt, max_tokens, t0, duration_s) -> Transcript:
        """Clips over LONG_CLIP_S: faster-whisper's own path with its VAD filter, one hypothesis."""
        model = self.load()
        segments, _info = model.transcribe(
            padded, language="en", beam_size=self.beam_size, temperature=0.0,
            without_timestamps=True, condition_on_previous_text=False, initial_prompt=prompt,
            max_new_tokens=max_tokens if prompt else None, vad_filter=True,
            vad_parameters={"threshold": 0.25, "speech_pad_ms": 300})
        segs = list(segments)         # decoding happens while iterating
        raw = " ".join(s.text.strip() for s in segs).strip()
        text = normalise_transcript(raw)
        logprob = float(np.mean([s.avg_logprob for s in segs])) if segs else None
        rejected = None
        if text in HALLUCINATIONS and text not in set(reply_phrases(expect)) and text:
            text, rejected = "", "hallucination"
        return Transcript(text, raw, self.name, time.perf_counter() - t0, duration_s,
                          confidence=None if logprob is None else float(np.exp(logprob)),
                          rejected=rejected, bias=prompt or None)


def words_first(hyps: list[Hypothesis]) -> list[Hypothesis]:
    """A command whose likeliest hypothesis is a filler Whisper invents ("Okay.") while others are
    words ("Take care.", "The camera."): the words first, the fillers kept after them as readings
    that name nothing; [] when every hypothesis is a filler (then nothing was heard)."""
    words = [h for h in hyps if h.text not in HALLUCINATIONS]
    return words + [h for h in hyps if h.text in HALLUCINATIONS] if words else []


def off_topic(text: str, answers: tuple[str, ...]) -> bool:
    """A short open transcription that shares no word with any expected answer and is no control
    word ("Today.", "Please.", "What?", "Mm." while a choice is open)."""
    words = text.split()
    known = {w for a in answers for w in a.split()}
    return len(words) <= 2 and not (set(words) & known) and text not in _CONTROL


def next_token_scorer(dec, enc):
    """``(prefix, word) -> log P(word's first token | clip, prefix)``, one decoder step per prefix."""
    cache: dict[str, np.ndarray] = {}

    def lp(prefix: str, word: str) -> float:
        if prefix not in cache:
            cache[prefix] = dec.first_token_logprobs(enc, prefix)
        t = dec.first_token(word)
        return float(cache[prefix][t]) if t is not None and t < cache[prefix].size else float("-inf")
    return lp


def beam_hypotheses(nbest: list[tuple[str, float]]) -> list[Hypothesis]:
    """The beam's n-best as hypotheses (same normalised text merged), best first."""
    return merged_hypotheses(((normalise_transcript(raw), lp, raw) for raw, lp in nbest), "beam")


def score_answers(dec, enc, nbest: list[tuple[str, float]], answers: tuple[str, ...],
                  margin: float, shortlist: int = SHORTLIST,
                  unoffered: tuple[str, ...] = ()) -> tuple[list[Hypothesis], str | None]:
    """Score the clip against the expected answers (forced decoding) and decide.

    The answers whose first token the model finds likeliest (``shortlist`` of them), the two that
    share most words with what the beam heard, and any the beam itself produced, are scored; so is the beam's best open transcription. The best answer
    is taken when it scores no more than ``margin`` nats below the open transcription (or the
    open transcription is itself an answer; OFF_TOPIC_MARGIN when it is short and shares no word
    with any answer); otherwise the open transcription stands. The ``unoffered`` answers
    (audio.biasing.unoffered_answers) whose first token is within UNOFFERED_BOUND of the best
    answer's score (the ``shortlist`` likeliest of them) are scored when the open transcription is
    no expected answer, and kept as hypotheses (source ``unoffered``), never taken as the answer:
    a "four" to a choice of three heard as "Forward." then holds its share against "three". Returns
    (hypotheses with their shares, best first; the answer taken or None)."""

    first = dec.first_token_logprobs(enc)
    tokens = {a: dec.tok.encode(surface_form(a)) for a in answers}
    groups: dict[int, list[str]] = {}
    for a, ts in tokens.items():
        if ts:
            groups.setdefault(ts[0], []).append(a)
    rank = {a: float(first[ts[0]]) if ts else float("-inf") for a, ts in tokens.items()}
    shared = sorted((t for t, g in groups.items() if len(g) > 1), key=lambda t: -first[t])[:2]
    for t in shared:   # answers that begin alike ("The first one", "The one on the sofa"): look one token on
        nxt = dec.first_token_logprobs(enc, dec.tok.decode([t]))
        for a in groups[t]:
            if len(tokens[a]) > 1:
                rank[a] += float(nxt[tokens[a][1]])

    def first_lp(a: str) -> float:
        return rank.get(a, float("-inf"))

    beam_texts = {normalise_transcript(r) for r, _ in nbest}
    heard = {w for t in beam_texts for w in t.split()} - {"the", "one", "a", "an"}
    ranked = sorted(answers, key=lambda a: -first_lp(a))

    def overlap(a: str) -> float:
        words = set(a.split()) - {"the", "one", "a", "an"}
        return len(words & heard) / len(words) if words else 0.0

    near = [a for a in sorted(answers, key=lambda a: -overlap(a)) if overlap(a) > 0][:OVERLAP_SHORTLIST]
    picked = list(dict.fromkeys([*ranked[:shortlist], *near, *(a for a in answers if a in beam_texts)]))
    scores = {a: dec.score(enc, surface_form(a)) for a in picked}
    open_raw = nbest[0][0] if nbest else ""
    open_text = normalise_transcript(open_raw)
    if open_text and open_text not in scores:
        scores[open_text] = dec.score(enc, " " + open_raw.strip())
    if open_text not in answers:   # what else might have been said is scored too
        top = max((scores[a] for a in picked), default=float("-inf"))

        def first_of(u: str) -> float:
            t = dec.first_token(surface_form(u))
            return float(first[t]) if t is not None and t < first.size else float("-inf")

        near_top = sorted((u for u in unoffered if u not in scores and first_of(u) >= top - UNOFFERED_BOUND),
                          key=first_of, reverse=True)[:shortlist]
        if near_top:
            scores.update(zip(near_top, dec.score_many(enc, [surface_form(u) for u in near_top])))
    texts = list(scores)
    ps = shares(scores[t] for t in texts)
    kind = {**{u: "unoffered" for u in unoffered}, **{a: "answer" for a in answers}}
    hyps = sorted((Hypothesis(t, p, scores[t], kind.get(t, "beam"),
                              open_raw if t == open_text else surface_form(t).strip())
                   for t, p in zip(texts, ps)), key=lambda h: -h.probability)
    best = max((a for a in picked), key=lambda a: scores[a], default=None)
    if open_text and off_topic(open_text, answers):   # "Today." for "two": it answers nothing
        margin = max(margin, OFF_TOPIC_MARGIN)
    if open_text in answers:
        answer = open_text
    elif best is not None and (not open_text or scores[best] >= scores[open_text] - margin):
        answer = best
    else:
        return [h for h in hyps if h.text == open_text] + [h for h in hyps if h.text != open_text], None
    return [h for h in hyps if h.text == answer] + [h for h in hyps if h.text != answer], answer
