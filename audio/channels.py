"""Speech channels: :class:`RecordedChannel` (WAV scripts, unattended) and :class:`LiveChannel`
(microphone + speaker), both implementing :class:`dialogue.channel.Channel`.

Both recognise with the expectation's biasing, repair words against the scene vocabulary and
return an :class:`~dialogue.channel.Utterance` with ``source="speech"``, ``heard_text`` (the
recogniser's normalised words before repair), ``repairs``, ``duration_s`` and ``audio_path``.
"""
from __future__ import annotations

import json
import queue
import sys
import time
from collections import deque
from pathlib import Path
from typing import Callable, Iterator, TextIO

import numpy as np
import yaml

from dialogue.channel import Channel, Expectation, Prompt, Utterance
from dialogue.lines import LineWriter, one_line

from audio.options import SpeechOptions, make_recognisers
from audio.transcript import Recogniser, RecogniserError, Transcript
from audio.repair import repair_for, repair_options_for
from audio.tts import Speaker
from audio.vad import Endpointer
from audio.wav import AudioError, load_wav, to_mono_16k

__all__ = ["RecordedChannel", "LiveChannel", "open_live_channel", "read_script", "ScriptError", "transcript_utterance",
           "readings"]


class ScriptError(ValueError):
    """A session script that cannot be read; one line naming the file."""


MAX_SCRIPT_BYTES = 16 << 20


def read_script(script: str | Path) -> list[Path]:
    """The WAV paths of a session script: a folder (``*.wav`` sorted by name), a JSON or YAML
    list (or ``{"audio": [...]}``), or a text file with one path per line. Relative paths are
    relative to the script. The first WAV is the command, then each reply in order. Paths are
    not checked here: a missing file ends the session when it is reached."""
    p = Path(script)
    try:
        is_dir, is_file = p.is_dir(), p.is_file()
        size = p.stat().st_size if is_file else 0
    except (OSError, ValueError) as exc:
        raise ScriptError(f"expected a session script, got an unusable path ({getattr(exc, 'strerror', None) or exc}): "
                          f"{str(p)[:200]!r}") from None
    if is_dir:
        wavs = sorted(p.glob("*.wav"), key=lambda x: x.name)
        if not wavs:
            raise ScriptError(f"expected WAV files in the session folder, found none: {p}")
        return wavs
    if not is_file:
        what = "no such path" if not p.exists() else "a FIFO or device"
        raise ScriptError(f"expected a session script (folder, .json, .yaml or .txt), got {what}: {p}")
    if size > MAX_SCRIPT_BYTES:
        raise ScriptError(f"expected a session script of at most {MAX_SCRIPT_BYTES >> 20} MiB, got {size >> 20} MiB: {p}")
    text = p.read_text(encoding="utf-8", errors="replace")
    try:
        if p.suffix.lower() in (".yaml", ".yml"):
            data = yaml.safe_load(text)
        elif p.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    except Exception as exc:
        raise ScriptError(f"expected a JSON/YAML list of WAV paths, got unreadable {p.name} "
                          f"({(str(exc).splitlines() or ['?'])[0]}): {p}") from None
    if isinstance(data, dict):
        data = data.get("audio", data.get("wavs"))
    if not isinstance(data, list) or not all(isinstance(x, str) for x in data):
        raise ScriptError(f"expected a list of WAV paths, got {type(data).__name__}: {p}")
    if not data:
        raise ScriptError(f"expected at least one WAV (the command) in the session script, got none: {p}")
    bad = next((x for x in data if not x.strip() or "\x00" in x or len(x) > 4096), None)
    if bad is not None:
        raise ScriptError(f"expected WAV paths in the session script, got {bad[:60]!r}: {p}")
    return [(p.parent / x) if not Path(x).is_absolute() else Path(x) for x in data]


ALTERNATIVE_WEIGHT = 0.5   # a repair's alternative entry, against its first choice
MAX_READINGS = 8


def readings(tr: Transcript, expect: Expectation, repair: bool) -> tuple[tuple[str, float], ...]:
    """Every reading of a transcript: each hypothesis (or the text alone), repaired into its
    alternatives, with probabilities (hypothesis share x repair share), merged, most probable
    first."""
    hyps = [(h.text, h.probability) for h in tr.alternatives if h.text] or ([(tr.text, 1.0)] if tr.text else [])
    acc: dict[str, float] = {}
    for text, p in hyps:
        fixes = repair_options_for(text, expect) if repair else ()
        texts = [f.text for f in fixes] or [text]
        weights = [1.0] + [ALTERNATIVE_WEIGHT] * (len(texts) - 1)
        total = sum(weights)
        for t, w in zip(texts, weights):
            if t:
                acc[t] = acc.get(t, 0.0) + p * w / total
    z = sum(acc.values()) or 1.0
    ranked = sorted(acc.items(), key=lambda kv: -kv[1])[:MAX_READINGS]
    return tuple((t, round(p / z, 4)) for t, p in ranked)


def transcript_utterance(tr: Transcript, expect: Expectation, repair: bool = True, audio_path: str | None = None,
                         **info) -> Utterance:
    """The :class:`Utterance` a speech channel hands the dialogue for one transcript: the top
    hypothesis repaired as ``text``, every reading in ``alternatives`` (only when there are
    several), the recogniser's confidence, and what it did in ``info``."""
    fixed = repair_for(tr.text, expect) if repair and tr.text else None
    text = fixed.text if fixed else tr.text
    alts = readings(tr, expect, repair) if text else ()
    return Utterance(
        text=text, source="speech", heard_text=tr.text,
        repairs=fixed.pairs if fixed else (), confidence=tr.confidence, duration_s=tr.duration_s,
        audio_path=audio_path, alternatives=alts if len(alts) > 1 else (),
        info={"backend": tr.backend, "raw_text": tr.raw_text, "latency_s": round(tr.latency_s, 4),
              "rejected": tr.rejected, **({"answer": tr.answer} if tr.answer else {}), **info})


class _Log:
    """JSON-lines transcript, one object per line, written whole (a full disk is said once)."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self._out = LineWriter(path, name=f"the transcript {path}") if path is not None else None

    def write(self, **record) -> None:
        if self._out is not None:
            record = {"t": round(time.time(), 3), **record}
            self._out.write_line(json.dumps(record, ensure_ascii=False))

    def close(self) -> None:
        if self._out is not None:
            self._out.close()
            self._out = None


class RecordedChannel:
    """Run a session from WAV files, unattended.

    ``hear`` recognises the next WAV of the script; a file that cannot be read is one line on
    ``err`` (logged) and skipped; when the script has run out it returns None. ``say`` writes each prompt
    as ``prompt_NNN.wav`` into ``out_dir`` (when given) and ``transcript.jsonl`` there records
    what was heard and said.
    """

    def __init__(self, script: str | Path | list, *, options: SpeechOptions | None = None,
                 out_dir: str | Path | None = None,
                 recognisers: tuple[Recogniser, Recogniser] | None = None,
                 speaker: Speaker | None = None, err: TextIO | None = None) -> None:
        self.options = options or SpeechOptions()
        self.files = [Path(x) for x in script] if isinstance(script, (list, tuple)) else read_script(script)
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self._recognisers = recognisers
        self.speaker = speaker if speaker is not None else (
            Speaker(self.out_dir, voice=self.options.voice, rate_wpm=self.options.rate_wpm)
            if self.out_dir is not None else None)
        self.err = err
        self.log = _Log(self.out_dir / "transcript.jsonl" if self.out_dir is not None else None)
        self.log.write(event="start", script=[str(f) for f in self.files])  # sessions apart in a reused folder
        self.index = 0
        self.ended: str | None = None         # why input ended, once it has

    def _recogniser(self, expect: Expectation) -> Recogniser:
        if self._recognisers is None:
            self._recognisers = make_recognisers(self.options)
        return self._recognisers[1] if expect.kind == "reply" else self._recognisers[0]

    def _end(self, why: str, error: bool = False) -> None:
        self.ended = why
        self.log.write(event="error" if error else "end", reason=why)
        if error:
            print(one_line(why), file=self.err if self.err is not None else sys.stderr)

    def _skip(self, why: str) -> None:
        from dialogue.lines import one_line

        self.log.write(event="error", reason=why)
        print(one_line(why), file=self.err if self.err is not None else sys.stderr)

    def hear(self, expect: Expectation) -> Utterance | None:
        if self.ended is not None:
            return None
        while True:   # an item that cannot be read is one line, and the script goes on with the next
            if self.index >= len(self.files):
                self._end("script ended: no more replies")
                return None
            path = self.files[self.index]
            self.index += 1
            try:
                samples = load_wav(path)
                break
            except AudioError as exc:
                self._skip(f"session script item {self.index}: {exc}; skipped")
        try:
            tr = self._recogniser(expect).transcribe(samples, expect)
        except RecogniserError as exc:
            self._end(f"session script item {self.index}: {exc}", error=True)
            return None
        utt = transcript_utterance(tr, expect, self.options.repair, str(path))
        self.log.write(event="heard", index=self.index, audio=str(path), expect=expect.kind,
                       backend=tr.backend, raw_text=tr.raw_text, recognised=tr.text,
                       text=utt.text, repairs=[list(p) for p in utt.repairs],
                       rejected=tr.rejected, latency_s=round(tr.latency_s, 4),
                       duration_s=round(tr.duration_s, 4), answer=tr.answer,
                       confidence=None if tr.confidence is None else round(tr.confidence, 4),
                       hypotheses=[[h.text, round(h.probability, 4), h.source] for h in tr.alternatives],
                       readings=[list(r) for r in utt.alternatives])
        return utt

    def say(self, prompt: Prompt) -> None:
        wav = self.speaker.speak(prompt.text) if self.speaker is not None else None
        self.log.write(event="said", kind=prompt.kind, text=prompt.text, options=list(prompt.options),
                       audio=str(wav) if wav else None)

    def close(self) -> None:
        self.log.close()
        if self.speaker is not None:
            self.speaker.close()


BlockSource = Callable[[], Iterator[np.ndarray]]


def _microphone(options: SpeechOptions) -> BlockSource:
    def blocks() -> Iterator[np.ndarray]:
        import sounddevice as sd  # heavy (PortAudio): only when a microphone opens

        q: queue.Queue = queue.Queue()
        with sd.InputStream(samplerate=options.sample_rate_hz, channels=1, dtype="float32",
                            blocksize=512, callback=lambda data, *_: q.put(data[:, 0].copy())):
            while True:
                yield q.get()
    return blocks


class LiveChannel:
    """Microphone in, speaker out. Prompts are spoken (and waited for) before listening; an
    utterance ends after ``options.silence_s`` of silence; nobody speaking for
    ``options.no_speech_timeout_s`` gives an Utterance with text "" (the dialogue re-asks);
    Ctrl-C makes ``hear`` return None. ``source`` replaces the microphone (tests)."""

    def __init__(self, options: SpeechOptions | None = None, *,
                 recognisers: tuple[Recogniser, Recogniser] | None = None,
                 speaker: Speaker | None = None, source: BlockSource | None = None,
                 endpointer_factory: Callable | None = None) -> None:
        self.options = options or SpeechOptions()
        self.recognisers = recognisers or make_recognisers(self.options)
        self.speaker = speaker or Speaker(None, voice=self.options.voice, rate_wpm=self.options.rate_wpm)
        self.source = source or _microphone(self.options)
        self._endpointer_factory = endpointer_factory
        self.closed = False

    def _endpointer(self):
        if self._endpointer_factory is not None:
            return self._endpointer_factory()
        return Endpointer(silence_s=self.options.silence_s)

    def record(self) -> tuple[np.ndarray | None, bool]:
        """(16 kHz samples of one utterance, timed_out); (None, False) on Ctrl-C."""
        rate = self.options.sample_rate_hz
        ep = self._endpointer()
        pre: deque = deque(maxlen=max(1, int(0.3 * rate / 512)))   # keep the onset
        got: list[np.ndarray] = []
        heard_s = 0.0
        blocks = self.source()
        try:
            for block in blocks:
                block = to_mono_16k(np.asarray(block, dtype=np.float32), rate) if rate != 16000 else block
                heard_s += len(block) / 16000.0
                ep.feed(block)
                if ep.started:
                    if not got:
                        got.extend(pre)
                    got.append(block)
                else:
                    pre.append(block)
                    if heard_s >= self.options.no_speech_timeout_s:
                        return np.zeros(0, dtype=np.float32), True
                if ep.done or (got and sum(map(len, got)) / 16000.0 >= self.options.max_utterance_s):
                    break
        except KeyboardInterrupt:
            return None, False
        finally:
            close = getattr(blocks, "close", None)
            if close is not None:
                close()                 # stops the microphone stream right away
        if not got:
            return np.zeros(0, dtype=np.float32), True
        return np.concatenate(got).astype(np.float32), False

    def hear(self, expect: Expectation) -> Utterance | None:
        if self.closed:
            return None
        samples, timed_out = self.record()
        if samples is None:
            self.closed = True
            return None
        if timed_out:
            return Utterance(text="", source="speech", heard_text="", duration_s=0.0,
                             info={"timeout": True})
        rec = self.recognisers[1] if expect.kind == "reply" else self.recognisers[0]
        try:
            tr = rec.transcribe(samples, expect)
        except KeyboardInterrupt:
            self.closed = True
            return None
        return transcript_utterance(tr, expect, self.options.repair, None)

    def say(self, prompt: Prompt) -> None:
        try:
            self.speaker.speak(prompt.text)
        except KeyboardInterrupt:
            self.closed = True

    def close(self) -> None:
        self.closed = True
        self.speaker.close()


def _no_input_reason() -> str | None:
    try:
        import sounddevice as sd  # heavy (PortAudio), and it fails where there is none: the reason is said
    except (ImportError, OSError) as exc:
        return f"no PortAudio ({(str(exc).splitlines() or ['?'])[0]}; sudo apt-get install libportaudio2)"
    try:
        dev = sd.query_devices(kind="input")
    except Exception:
        return "no microphone (no audio input device found)"
    if not dev or int(dev.get("max_input_channels", 0)) < 1:
        return "no microphone (the default device has no input channels)"
    return None


def open_live_channel(options: SpeechOptions, fallback: Channel, *, out: TextIO | None = None) -> Channel:
    """A :class:`LiveChannel`, or ``fallback`` (the caller's text channel) after printing one line
    saying why voice input is unavailable (no PortAudio, no input device, no recogniser)."""
    reason = _no_input_reason()
    channel = None
    if reason is None:
        try:
            channel = LiveChannel(options)
        except RecogniserError as exc:
            reason = f"no recogniser ({exc})"
    if channel is None:
        print(f"voice input unavailable: {reason}; using text input instead",
              file=out if out is not None else sys.stderr)
        return fallback
    return channel
