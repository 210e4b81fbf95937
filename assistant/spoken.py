"""``assistant eval --spoken``: every command and reply is spoken with espeak-ng (four voices, one per case)
and passed through the recogniser, so the evaluation shows the cost of speech."""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import Callable

from dialogue.channel import Channel, Expectation, Prompt, Utterance

__all__ = ["SpokenChannel", "spoken_channel_factory", "VOICES"]

# espeak-ng voices: American, British, each with a variant. espeak-ng 1.51 ignores a variant after
# "en-gb" ("en-gb+f3" speaks as "en-gb"), so the British variant is "en+f3" ("en" is British).
VOICES = ("en-us", "en-gb", "en-us+m3", "en+f3")


class SpokenChannel:
    """Wraps a text channel (the simulated user): what it would type is synthesised, recognised
    with the same biasing as live speech, repaired, and heard as speech."""

    def __init__(self, inner: Channel, recognisers, work_dir: Path, voice: str, repair: bool = True) -> None:
        self.inner = inner
        self.recognisers = recognisers
        self.work_dir = work_dir
        self.voice = voice
        self.repair = repair
        self.count = 0

    def hear(self, expect: Expectation) -> Utterance | None:
        from audio import load_wav, synthesise  # heavy (numpy): only once something is heard
        from audio.channels import transcript_utterance  # heavy (numpy), as above

        said = self.inner.hear(expect)
        if said is None or not said.text.strip():
            return said
        self.count += 1
        wav = synthesise(said.text, self.work_dir / f"utt_{self.count:03d}.wav", voice=self.voice)
        rec = self.recognisers[1] if expect.kind == "reply" else self.recognisers[0]
        tr = rec.transcribe(load_wav(wav), expect)
        return transcript_utterance(tr, expect, self.repair, None, typed=said.text)

    def say(self, prompt: Prompt) -> None:
        self.inner.say(prompt)

    def close(self) -> None:
        self.inner.close()


def spoken_channel_factory(options=None) -> Callable[[Channel], Channel]:
    """A factory for :func:`assistant.evaluate.evaluate`; loads the recognisers once."""
    from audio import SpeechOptions, make_recognisers  # heavy (numpy, recognisers): --spoken only

    if shutil.which("espeak-ng") is None:
        raise RuntimeError("espeak-ng is not installed (sudo apt-get install espeak-ng, or run scripts/setup.sh)")
    opts = options or SpeechOptions()
    recognisers = make_recognisers(opts)
    work = Path(tempfile.mkdtemp(prefix="igsg-spoken-"))
    state = {"n": 0}

    def factory(inner: Channel, seed: int | None = None) -> Channel:
        """``seed`` (the case's, from the evaluation) picks the voice, so that every policy hears a
        case in the same voice; without it the voices rotate case by case."""
        state["n"] += 1
        voice = VOICES[(state["n"] if seed is None else seed + 1) % len(VOICES)]
        return SpokenChannel(inner, recognisers, work / f"case_{state['n']:04d}", voice, repair=opts.repair)
    return factory
