"""Closed-set replies (audio/closed_set.py): a one-word answer read from the first word on a short
encoder window, with the full recogniser whenever that is unsure; the real Whisper on espeak-ng
speech made at test time, quick and full paths compared."""
from __future__ import annotations

import numpy as np
import pytest

from audio import load_wav
from audio.backend_whisper import whisper_prompt
from audio.closed_set import QUICK_SHARE, QUICK_WINDOW_S, one_word_answers, quick_answer
from audio.biasing import answer_phrases
from audio.wav import pad_silence
from dialogue.channel import Expectation
from perception.language.vocabulary import choice_words

from audio_fixtures import needs_espeak, synth, whisper  # noqa: F401

OPTIONS = ("the green cup on the table", "the white cup next to the laptop", "the red cup on the sofa")
CHOICE = Expectation("reply", vocabulary=tuple(sorted({w for o in OPTIONS for w in o.split()})),
                     replies=choice_words(3), options=OPTIONS)
YESNO = Expectation("reply", replies=("yes", "no", "yeah", "nope", "that's it", "not that one", "repeat", "cancel"))


def test_only_one_word_answers_can_be_read_from_a_first_word():
    assert one_word_answers(("yes", "no", "not that one", "the second one", "")) == {"yes", "no"}
    assert one_word_answers(choice_words(2)) == {"one", "two", "neither", "repeat", "cancel"}


def _padded(path):
    return pad_silence(np.asarray(load_wav(path), np.float32), 0.3)


@needs_espeak
def test_the_short_window_holds_the_clip_and_is_shorter_than_thirty_seconds(whisper, synth):
    dec = whisper.decoder()
    clip = _padded(synth("two"))
    short = dec.encode(clip, None, window_s=QUICK_WINDOW_S)
    full = dec.encode(clip, None)
    assert short.n_frames == full.n_frames
    assert full.output.shape[1] == 1500 and short.output.shape[1] < 1500
    assert short.output.shape[1] * 2 >= short.n_frames          # the whole clip is inside the window


@needs_espeak
@pytest.mark.parametrize("said,expect", [("two", CHOICE), ("three", CHOICE), ("yes", YESNO), ("no", YESNO)])
def test_quick_and_full_recognisers_agree_on_one_word_answers(whisper, synth, said, expect, monkeypatch):
    path = synth(said, "en-gb")
    quick = whisper.transcribe(load_wav(path), expect)
    monkeypatch.setattr(whisper, "quick", False)
    full = whisper.transcribe(load_wav(path), expect)
    assert quick.text == full.text == said and quick.answer == full.answer == said, (quick, full)
    if quick.alternatives[0].source == "answer" and len(quick.alternatives) == 1:  # read from the first word
        assert quick.confidence >= QUICK_SHARE      # sure among the words: no confirmation follows


@needs_espeak
def test_phrases_commands_and_ambiguous_first_words_go_to_the_full_recogniser(whisper, synth):
    dec = whisper.decoder()
    prompt, _ = whisper_prompt(CHOICE)
    assert quick_answer(dec, _padded(synth("the third one")), prompt, answer_phrases(CHOICE)) is None
    # "no" begins another answer: its first word decides nothing
    assert quick_answer(dec, _padded(synth("no")), None, ("no", "no thanks", "yes")) is None
    assert quick_answer(dec, _padded(synth("no")), None, ("the first one", "the second one")) is None
    tr = whisper.transcribe(load_wav(synth("two")), Expectation("command", vocabulary=("cup", "two")))
    assert tr.answer is None                                      # a command is never read as an answer


@needs_espeak
@pytest.mark.parametrize("said,expect,first", [("yes that's it", YESNO, "yes"), ("no the red one", YESNO, "no"),
                                               ("two of them", CHOICE, "two")])
def test_a_phrase_that_begins_with_an_answer_is_not_cut_to_its_first_word(whisper, synth, said, expect, first):
    tr = whisper.transcribe(load_wav(synth(said)), expect)
    assert tr.raw_text != first, tr     # the quick path's raw text is the bare word; Whisper's own is "Yes, that's it."
