"""Real recognisers on real audio: espeak-ng speech synthesised at test time in two voices, and the
shared human clips (../shared/data/speech) when present. The whisper model loads once per module."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest

from audio import RecordedChannel, Speaker, load_wav, make_recogniser
from audio.channels import LiveChannel
from audio.options import SpeechOptions
from audio.repair import repair_for
from dialogue.channel import Expectation, Prompt
from dialogue.reply_forms import reply_form
from perception.language.vocabulary import choice_words
from perception.language_graph import LanguageGraph

from audio_fixtures import SHARED_SPEECH, VOICES, needs_shared, synth, whisper  # noqa: F401

OPTIONS3 = ("the red cup", "the white cup", "the cup on the sofa")
CHOICE = Expectation("reply", vocabulary=("red", "white", "cup", "on", "the", "sofa"),
                     replies=choice_words(3), options=OPTIONS3)
YESNO = Expectation("reply", replies=("yes", "no", "yeah", "nope", "that's it", "not that one"))
SCENE_WORDS = ("cup", "table", "coffee table", "laptop", "sofa", "lamp", "plate", "green", "white", "red",
               "on", "next to")
COMMAND = Expectation("command", vocabulary=SCENE_WORDS)


def meaning(text: str, question: str, n: int = 3) -> str:
    r = reply_form(text, question, n, lambda t: LanguageGraph(t, ()))
    return str(r.index) if r.kind == "choice" else r.kind


def hear(rec, samples, expect):
    tr = rec.transcribe(samples, expect)
    return tr, (repair_for(tr.text, expect).text if tr.text else "")


# --- synthetic speech (espeak-ng, two voices) --------------------------------------------------
@pytest.mark.parametrize("voice", VOICES)
@pytest.mark.parametrize("said,want", [("the second one", "1"), ("two", "1"), ("number three", "2")])
def test_whisper_choice_replies(whisper, synth, voice, said, want):
    tr, text = hear(whisper, load_wav(synth(said, voice)), CHOICE)
    assert meaning(text, "choice") == want, tr


@pytest.mark.parametrize("voice", VOICES)
@pytest.mark.parametrize("said,want", [("yes", "yes"), ("no", "no")])
def test_whisper_yes_no(whisper, synth, voice, said, want):
    tr, text = hear(whisper, load_wav(synth(said, voice)), YESNO)
    assert meaning(text, "validation") == want, tr


@pytest.mark.parametrize("voice", VOICES)
def test_whisper_description_reply(whisper, synth, voice):
    tr, text = hear(whisper, load_wav(synth("the one on the sofa", voice)), CHOICE)
    assert "sofa" in text.split() and "on" in text.split(), tr


@pytest.mark.parametrize("voice", VOICES)
def test_whisper_command_content_words(whisper, synth, voice):
    tr, text = hear(whisper, load_wav(synth("grab the green cup on the table", voice)), COMMAND)
    words = text.split()
    assert {"green", "cup", "table"} <= set(words), tr
    assert tr.backend == "whisper" and tr.bias and "cup" in tr.bias and tr.latency_s > 0


def test_whisper_silence_and_noise_are_nothing(whisper):
    rng = np.random.default_rng(3)
    for samples in (np.zeros(16000, np.float32), rng.normal(0, 0.05, 16000).astype(np.float32),
                    np.zeros(0, np.float32), np.zeros(100, np.float32)):
        for expect in (YESNO, CHOICE, COMMAND):
            assert whisper.transcribe(samples, expect).text == ""


def test_pocketsphinx_grammar_replies(synth):
    pytest.importorskip("pocketsphinx")
    rec = make_recogniser("pocketsphinx")
    for voice in VOICES:
        for said, want in (("two", "1"), ("the third one", "2")):
            tr = rec.transcribe(load_wav(synth(said, voice)), CHOICE)
            assert meaning(tr.text, "choice") == want and tr.bias.startswith("grammar: "), tr
        # the answer is not in this grammar: whatever partial path comes out is rejected
        assert rec.transcribe(load_wav(synth("yes", voice)), CHOICE).text in CHOICE.replies + OPTIONS3 + ("",)
    assert rec.transcribe(np.zeros(16000, np.float32), YESNO).text == ""
    # a command goes to the language model, not the reply grammar
    tr = rec.transcribe(load_wav(synth("the green cup", "en-us")), COMMAND)
    assert tr.bias is None and tr.raw_text


# --- recorded session: real recogniser, prompts as WAVs, transcript log ----------------------
def test_recorded_channel_with_whisper(whisper, synth, tmp_path):
    cmd = synth("grab the green cup on the table", "en-us")
    reply = synth("the second one", "en-gb")
    ch = RecordedChannel([cmd, reply], out_dir=tmp_path / "out", recognisers=(whisper, whisper))
    u = ch.hear(COMMAND)
    assert {"green", "cup", "table"} <= set(u.text.split()) and u.source == "speech"
    assert u.heard_text is not None and u.audio_path == str(cmd) and u.duration_s > 1
    ch.say(Prompt("Which one: the red cup, the white cup, or the cup on the sofa?", "question", OPTIONS3))
    u2 = ch.hear(CHOICE)
    assert meaning(u2.text, "choice") == "1"
    assert ch.hear(CHOICE) is None
    ch.close()
    assert len(load_wav(tmp_path / "out" / "prompt_001.wav")) > 16000
    log = [json.loads(x) for x in (tmp_path / "out" / "transcript.jsonl").read_text().splitlines()]
    assert log[0]["event"] == "start"
    log = log[1:]
    assert [r["event"] for r in log] == ["heard", "said", "heard", "end"]
    assert log[1]["audio"].endswith("prompt_001.wav") and log[0]["backend"] == "whisper"


def test_live_channel_with_real_vad_and_whisper(whisper, synth):
    """Microphone replaced by blocks of a WAV then silence: Silero endpointing ends the reply."""
    speech = load_wav(synth("number three", "en-us"))
    audio = np.concatenate([np.zeros(8000, np.float32), speech, np.zeros(48000, np.float32)])
    blocks = [audio[i:i + 512] for i in range(0, len(audio) - 511, 512)]
    spk = Speaker(None, echo=io.StringIO())
    spk.unavailable = "test"
    ch = LiveChannel(SpeechOptions(silence_s=0.6), recognisers=(whisper, whisper), speaker=spk,
                     source=lambda: iter(blocks))
    u = ch.hear(CHOICE)
    assert meaning(u.text, "choice") == "2"
    assert u.duration_s < len(audio) / 16000 - 1.5        # it stopped listening after the silence


# --- human speech (shared data) --------------------------------------------------------------
@needs_shared
def test_speech_commands_yes_no_and_silence_noise(whisper):
    d = SHARED_SPEECH / "speech_commands" / "tflite_micro"
    for word in ("yes", "no"):
        _, text = hear(whisper, load_wav(d / f"{word}_1000ms.wav"), YESNO)
        assert meaning(text, "validation") == word
    for clip in ("silence", "noise"):
        for expect in (YESNO, CHOICE):
            assert whisper.transcribe(load_wav(d / f"{clip}_1000ms.wav"), expect).text == ""
