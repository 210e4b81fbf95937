"""Parity: a recorded speech session (espeak-ng WAVs -> whisper -> repair) gives the same dialogue
as the same words typed: the same sequence of event kinds and the same grounded object."""
from __future__ import annotations

from pathlib import Path

import pytest

from audio import RecordedChannel
from dialogue.options import DialogueOptions
from dialogue.session import Session

from audio_fixtures import synth, whisper  # noqa: F401  (fixtures)

DEMO = Path(__file__).resolve().parents[1] / "perception" / "data" / "demo_scene.json"

CASES = [
    pytest.param("grab the cup", "the second one", id="vague-ordinal"),
    pytest.param("grab the cup", "two", id="vague-number"),
    pytest.param("grab the cup", "the one on the sofa", id="vague-description"),
    pytest.param("grab the remote on the table", "yes", id="validation-yes"),
    pytest.param("grab the remote on the table", "no", id="validation-no"),
]


@pytest.fixture(scope="module")
def scene():
    from perception.loaders import load_scene
    return load_scene(DEMO)


def _run(scene, channel):
    report = Session(scene, channel, DialogueOptions()).run()
    return report.kinds(), [r.object_id for r in report.results], report


@pytest.mark.parametrize("voices", [("en-us", "en-gb"), ("en-gb", "en-us")], ids=["us-gb", "gb-us"])
@pytest.mark.parametrize("command,reply", CASES)
def test_speech_session_matches_text_session(scene, whisper, synth, tmp_path, command, reply, voices):
    from assistant.channels import ScriptedChannel

    text_kinds, text_objects, _ = _run(scene, ScriptedChannel([command, reply]))
    assert "asked" in text_kinds                     # the case really asks a question
    wavs = [synth(command, voices[0]), synth(reply, voices[1])]
    channel = RecordedChannel(wavs, out_dir=tmp_path / "out", recognisers=(whisper, whisper))
    speech_kinds, speech_objects, report = _run(scene, channel)
    heard = [e.data.get("text") for e in report.events if e.kind == "heard"]
    assert speech_kinds == text_kinds, heard
    assert speech_objects == text_objects, heard
    assert (tmp_path / "out" / "prompt_001.wav").is_file()
