"""Spoken answers the question does not offer, and what a misheard answer says: espeak-ng speech
made at test time answers the demo scene's choice of three cups through the recorded-audio channel,
the real Whisper and the real engine. No answer the choice does not offer is handed over as one of
its options ("four", "five", "the blue one" when no cup is blue, "none of them"); an offered one is.
Whisper scores the answers a choice does not offer beside those it does, but only where they could
matter."""
from __future__ import annotations

import pytest

from audio import load_wav
from audio.biasing import unoffered_answers
from audio.channels import RecordedChannel
from audio.whisper_decode import surface_form
from dialogue.channel import Expectation, Utterance
from dialogue.engine import DialogueEngine
from perception.language.vocabulary import choice_words

from audio_fixtures import synth, whisper  # noqa: F401

OPTIONS = ("the green cup on the table", "the white cup next to the laptop", "the red cup on the sofa")
CHOICE = Expectation("reply", vocabulary=tuple(sorted({w for o in OPTIONS for w in o.split()})),
                     replies=choice_words(3), options=OPTIONS)


def test_the_answers_a_choice_does_not_offer():
    assert unoffered_answers(CHOICE)[:2] == ("four", "five") and "fourth" in unoffered_answers(CHOICE)
    assert {"no", "yes"} <= set(unoffered_answers(CHOICE))
    assert not {"one", "two", "three", "third"} & set(unoffered_answers(CHOICE))
    assert unoffered_answers(Expectation("reply", replies=("yes", "no"))) == ()
    assert unoffered_answers(Expectation("command", vocabulary=("cup",))) == ()


def _answer(engine_scene, sim, whisper, wav):
    engine = DialogueEngine(engine_scene, sim=sim)
    turn = engine.handle(Utterance("the cup"))
    asked = turn.prompts[0]
    assert len(asked.option_ids) == 3, asked
    after = engine.handle(RecordedChannel([wav], recognisers=(whisper, whisper)).hear(turn.expect))
    return asked, after


@pytest.mark.parametrize("voice", ["en-us", "en-gb"])
@pytest.mark.parametrize("said", ["four", "five", "the blue one", "none of them"])
def test_an_answer_the_choice_does_not_offer_is_never_handed_over(demo, sim, whisper, synth, voice, said):
    asked, after = _answer(demo, sim, whisper, synth(said, voice))
    handed = after.result.object_id if after.result is not None else None
    assert handed not in asked.option_ids, [e.data for e in after.events]


@pytest.mark.parametrize("voice", ["en-us", "en-gb"])
@pytest.mark.parametrize("said,index", [("two", 1), ("three", 2), ("the first one", 0)])
def test_an_offered_answer_is_handed_over(demo, sim, whisper, synth, voice, said, index):
    asked, after = _answer(demo, sim, whisper, synth(said, voice))
    assert after.result is not None and after.result.object_id == asked.option_ids[index], \
        [e.data for e in after.events]


def test_a_spoken_four_to_a_choice_of_three_holds_its_share_against_the_options(whisper, synth, monkeypatch):
    """With the scoring of the answers forced (no quick look, no beam shortcut), "four" ends up
    as the likeliest hypothesis: the options' answers hold almost nothing."""
    monkeypatch.setattr(whisper, "quick", False)
    monkeypatch.setattr(whisper, "beam_sure", 1.01)
    tr = whisper.transcribe(load_wav(synth("four", "en-us")), CHOICE)
    four = sum(h.probability for h in tr.alternatives if h.text in ("four", "for", "fourth"))
    offered = sum(h.probability for h in tr.alternatives if h.source == "answer")
    assert four > 0.9 and offered < 0.05, tr


def test_answers_not_offered_are_scored_only_where_they_could_matter(whisper, synth, monkeypatch):
    """A clear "two": no answer the choice does not offer comes near it at the first token, so
    none of them costs a forced decoding."""
    monkeypatch.setattr(whisper, "quick", False)
    monkeypatch.setattr(whisper, "beam_sure", 1.01)
    dec = whisper.decoder()
    scored = []
    real = type(dec).score_many
    monkeypatch.setattr(type(dec), "score_many",
                        lambda self, enc, texts: scored.extend(texts) or real(self, enc, list(texts)))
    tr = whisper.transcribe(load_wav(synth("two", "en-gb")), CHOICE)
    assert tr.answer == "two", tr
    assert scored and not {surface_form(u) for u in unoffered_answers(CHOICE)} & set(scored), scored
