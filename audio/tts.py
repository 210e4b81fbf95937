"""Speech output: pyttsx3 (espeak-ng driver) for prompts, the espeak-ng CLI for test/eval audio.

:class:`Speaker` writes each prompt as a WAV (``save_to_file`` + ``runAndWait``, one file per
``runAndWait``) and, in live mode, plays that WAV through sounddevice and waits until it ends, so
the channel never listens while speaking. When TTS cannot start or play it prints the prompt
instead and says why, once. :func:`synthesise` speaks text to a WAV with the espeak-ng CLI in a
chosen voice (several voices make test audio less uniform).
"""
from __future__ import annotations

import contextlib
import io
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TextIO

import pyttsx3
import soundfile as sf

__all__ = ["Speaker", "TTSError", "synthesise", "espeak_available"]



class TTSError(RuntimeError):
    """Speech synthesis that cannot run; the message is one line saying what to install."""


def espeak_available() -> bool:
    return shutil.which("espeak-ng") is not None


def synthesise(text: str, path: str | Path, voice: str = "en-us", rate_wpm: int = 160,
               pitch: int | None = None) -> Path:
    """Speak ``text`` into a WAV file with ``espeak-ng -v VOICE -s RATE -w PATH``; returns the path."""
    if not isinstance(text, str) or not text.strip():
        raise TTSError(f"expected some text to synthesise, got {text!r}")
    exe = shutil.which("espeak-ng")
    if exe is None:
        raise TTSError("espeak-ng not found: sudo apt-get install espeak-ng (or run scripts/setup.sh)")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    cmd = [exe, "-v", voice, "-s", str(int(rate_wpm)), "-w", str(p)]
    if pitch is not None:
        cmd += ["-p", str(int(pitch))]
    res = subprocess.run([*cmd, text], capture_output=True, text=True, timeout=60)
    if res.returncode != 0 or not p.is_file() or p.stat().st_size <= 44:
        why = (res.stderr.strip().splitlines() or [f"exit status {res.returncode}"])[0]
        raise TTSError(f"espeak-ng could not synthesise with voice {voice!r}: {why}")
    return p


def _find_voice(engine, voice: str):
    """A pyttsx3 voice id for "en-us", "en-gb", a voice id or a name; None when unknown."""
    want = voice.lower()
    for v in engine.getProperty("voices"):
        langs = [str(x).lower() for x in (v.languages or [])]
        if want in (str(v.id).lower(), str(v.name).lower()) or want in langs \
                or str(v.id).lower().endswith("/" + want):
            return v.id
    return None


class Speaker:
    """Say prompts. ``out_dir`` given: recorded mode, each prompt becomes ``prompt_NNN.wav`` there
    (and nothing plays). ``out_dir`` None: live mode, prompts are played and waited for.

    ``echo``: where prompts are printed as text when speech is unavailable (default stdout).
    """

    def __init__(self, out_dir: str | Path | None = None, *, voice: str | None = None,
                 rate_wpm: int | None = None, echo: TextIO | None = None) -> None:
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.voice = voice
        self.rate_wpm = rate_wpm
        self.echo = echo
        # a reused folder keeps the earlier prompts: number on from them instead of overwriting
        self.count = len(list(self.out_dir.glob("prompt_*.wav"))) if self.out_dir is not None and self.out_dir.is_dir() else 0
        self.unavailable: str | None = None     # why speech is off, once known
        self._engine = None
        self._warned = False

    @property
    def mode(self) -> str:
        return "recorded" if self.out_dir is not None else "live"

    def _out(self) -> TextIO:
        return self.echo if self.echo is not None else sys.stdout

    def _disable(self, why: str) -> None:
        self.unavailable = why
        if not self._warned:
            self._warned = True
            print(f"speech output unavailable ({why}); prompts are printed instead", file=self._out())

    def _engine_or_none(self):
        if self._engine is None and self.unavailable is None:
            try:
                engine = pyttsx3.init("espeak")
                if self.voice:
                    vid = _find_voice(engine, self.voice)
                    if vid is None:
                        raise TTSError(f"no espeak-ng voice {self.voice!r}")
                    engine.setProperty("voice", vid)
                if self.rate_wpm:
                    engine.setProperty("rate", int(self.rate_wpm))
                self._engine = engine
            except Exception as exc:
                self._disable(f"pyttsx3/espeak-ng did not start: {(str(exc).splitlines() or [type(exc).__name__])[0]}")
        return self._engine

    def _render(self, text: str, path: Path) -> bool:
        """Write ``text`` as a WAV. Recorded mode uses the espeak-ng command (synchronous, one file
        per call, nothing printed); live mode pyttsx3, with the command as a fallback when
        pyttsx3 writes no audio (it sometimes leaves a bare header when called often)."""
        if self.out_dir is not None and self._cli_render(text, path):
            return True
        engine = self._engine_or_none() if self.unavailable is None else None
        if engine is None:
            return self._cli_render(text, path)
        try:
            with contextlib.redirect_stdout(io.StringIO()):   # pyttsx3 prints "Audio saved to ..."
                engine.save_to_file(text, str(path))
                engine.runAndWait()
        except Exception as exc:
            self._disable(f"pyttsx3 failed: {(str(exc).splitlines() or [type(exc).__name__])[0]}")
            return False
        if not path.is_file() or path.stat().st_size <= 44:
            if self._cli_render(text, path):
                return True
            self._disable("pyttsx3 wrote no audio")
            return False
        return True

    def _cli_render(self, text: str, path: Path) -> bool:
        if shutil.which("espeak-ng") is None:
            return False
        try:
            synthesise(text, path, voice=self.voice or "en-us", rate_wpm=self.rate_wpm or 160)
        except TTSError:
            return False
        return path.is_file() and path.stat().st_size > 44

    def speak(self, text: str) -> Path | None:
        """Say one prompt; returns the WAV written (recorded mode) or None."""
        text = str(text).strip()
        if not text:
            return None
        self.count += 1
        if self.out_dir is not None:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            path = self.out_dir / f"prompt_{self.count:03d}.wav"
            if self._render(text, path):
                return path
            print(text, file=self._out())
            return None
        if self.unavailable is None:
            with tempfile.TemporaryDirectory() as tmp:
                wav = Path(tmp) / "prompt.wav"
                if self._render(text, wav) and self._play(wav):
                    return None
        print(text, file=self._out())
        return None

    def _play(self, wav: Path) -> bool:
        try:
            import sounddevice as sd  # heavy (PortAudio): only when a prompt is played
            data, rate = sf.read(str(wav), dtype="float32")
            sd.play(data, rate)
            sd.wait()                      # block: never listen while speaking
            return True
        except Exception as exc:
            self._disable(f"cannot play audio: {(str(exc).splitlines() or [type(exc).__name__])[0]}")
            return False

    def close(self) -> None:
        self._engine = None
