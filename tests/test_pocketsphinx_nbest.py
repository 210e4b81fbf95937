"""Pocketsphinx's n-best on real replies: a clip whose n-best iterator ends in empty paths still
gives a transcript (it raised a traceback), and the grammar's answer is among the hypotheses."""
from __future__ import annotations

from pathlib import Path

import pytest

from audio.backend_pocketsphinx import PocketsphinxRecogniser
from audio.recognition import locate_model
from audio.wav import load_wav
from dialogue.channel import Expectation

CLIPS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "speech" / "one_two_three"


@pytest.mark.skipif(not CLIPS.is_dir(), reason="needs ../shared/data/speech/one_two_three")
def test_every_one_two_three_clip_gives_a_transcript_without_a_traceback():
    pytest.importorskip("pocketsphinx")
    rec = PocketsphinxRecogniser(locate_model("pocketsphinx"))
    expect = Expectation("reply", replies=("one", "two", "three", "yes", "no"), options=("the cup", "the bowl", "the plate"))
    clips = sorted(CLIPS.glob("*/*.wav"))
    assert clips
    right = 0
    for clip in clips:
        heard = rec.transcribe(load_wav(clip), expect)
        assert all(h.text for h in heard.alternatives)
        right += heard.text == clip.parent.name
    assert right / len(clips) > 0.8
