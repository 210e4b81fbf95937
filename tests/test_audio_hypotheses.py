"""Hypotheses, not a transcript: n-best from the real recognisers on espeak-ng speech made at test
time, expected answers scored by Whisper's forced decoding, repair alternatives, the readings a
channel hands the dialogue, and a recorded session that must never ground a wrong object."""
from __future__ import annotations

import pytest

from audio import Hypothesis, Transcript, load_wav
from audio.backend_vosk import vosk_hypotheses
from audio.channels import RecordedChannel, readings, transcript_utterance
from audio.recognition import make_recogniser
from audio.repair import repair_options
from dialogue.channel import Expectation
from perception.language.vocabulary import choice_words

from audio_fixtures import needs_espeak, synth, whisper  # noqa: F401

OPTIONS = ("the green cup on the table", "the white cup next to the laptop", "the red cup on the sofa")
CHOICE = Expectation("reply", vocabulary=tuple(sorted({w for o in OPTIONS for w in o.split()})),
                     replies=choice_words(3), options=OPTIONS)
YESNO = Expectation("reply", replies=("yes", "no", "yeah", "nope", "that's it", "not that one", "repeat", "cancel"))
SCENE = ("cup", "laptop", "lamp", "remote", "plant", "sofa", "table", "red", "green", "white", "black", "on")


# --- pure parts ----------------------------------------------------------------------------------
def test_repair_proposes_alternatives_instead_of_overwriting():
    opts = repair_options("the rent cut on the sofa", SCENE + ("cup",))
    texts = [r.text for r in opts]
    assert texts[0] == "the remote cup on the sofa" and "the red cup on the sofa" in texts
    assert repair_options("the red cup", SCENE)[0].text == "the red cup"


def test_readings_combine_hypotheses_and_repairs():
    tr = Transcript("the rent cut", "The rent cut.", "whisper", 0.1, 1.0,
                    alternatives=(Hypothesis("the rent cut", 0.7), Hypothesis("the red cup", 0.3)))
    expect = Expectation("command", vocabulary=SCENE)
    rs = dict(readings(tr, expect, repair=True))
    assert set(rs) >= {"the remote cup", "the red cup"} and sum(rs.values()) == pytest.approx(1.0, abs=1e-3)
    assert rs["the red cup"] > rs["the remote cup"]        # two routes lead to it
    utt = transcript_utterance(tr, expect)
    assert utt.text == "the remote cup" and len(utt.alternatives) >= 2 and utt.heard_text == "the rent cut"


def test_vosk_alternatives_become_hypotheses():
    hyps = vosk_hypotheses({"alternatives": [{"text": "grab the laptop", "confidence": -10.0},
                                             {"text": "grab the lamp top", "confidence": -11.0},
                                             {"text": "[unk]", "confidence": -12.0}]})
    assert [h.text for h in hyps] == ["grab the laptop", "grab the lamp top"]
    assert hyps[0].probability == pytest.approx(0.731, abs=1e-3)
    assert vosk_hypotheses({"alternatives": [{"text": "two", "confidence": -3.0}, {"text": "the", "confidence": -2.0}]},
                           ("one", "two")) == [Hypothesis("two", 1.0, -3.0, "nbest", "two")]


# --- real recognisers ----------------------------------------------------------------------------
@needs_espeak
@pytest.mark.parametrize("said,want", [("two", "two"), ("the third one", "the third one")])
def test_whisper_scores_the_expected_answers(whisper, synth, said, want, monkeypatch):
    """Forced scoring of the expected answers (the beam's shortcut and the quick first look turned off)."""
    monkeypatch.setattr(whisper, "beam_sure", 1.01)
    monkeypatch.setattr(whisper, "quick", False)
    tr = whisper.transcribe(load_wav(synth(said, "en-gb")), CHOICE)
    assert tr.answer == want and tr.text == want, tr
    assert tr.alternatives[0].source == "answer" and len(tr.alternatives) >= 2
    assert sum(h.probability for h in tr.alternatives) == pytest.approx(1.0, abs=1e-3)
    assert tr.confidence is not None and tr.confidence > 0.5


@needs_espeak
def test_a_clear_answer_from_the_beam_skips_the_forced_scoring(whisper, synth, monkeypatch):
    """When the beam's best already is an expected answer holding most of the beam, it is the
    answer and no forced decoding runs (the latency of a clear "two" is one encoding and a beam)."""
    calls = []
    monkeypatch.setattr(whisper, "quick", False)   # the full recogniser (audio/closed_set.py comes first otherwise)
    monkeypatch.setattr(type(whisper.decoder()), "score", lambda self, enc, text: calls.append(text) or 0.0)
    tr = whisper.transcribe(load_wav(synth("two", "en-us")), CHOICE)
    assert tr.answer == "two" and tr.text == "two" and not calls, (tr, calls)
    assert tr.alternatives[0].source == "beam" and tr.confidence >= whisper.beam_sure


@needs_espeak
def test_whisper_takes_open_transcription_when_no_answer_fits(whisper, synth):
    """A new command instead of an answer stays what it is; an option said by what sets it
    apart is one of the expected answers."""
    tr = whisper.transcribe(load_wav(synth("grab the laptop", "en-us")), CHOICE)
    assert tr.answer is None and "laptop" in tr.text.split(), tr
    tr = whisper.transcribe(load_wav(synth("the one on the sofa", "en-us")), CHOICE)
    assert tr.answer == "the one on the sofa", tr


@needs_espeak
def test_whisper_keeps_the_beam_alternatives_of_a_command(whisper, synth):
    """The beam's hypotheses that read alike once normalised ("Grab the cup." / "Grab the cup,")
    are one hypothesis; the distinct ones stay, with shares summing to 1."""
    tr = whisper.transcribe(load_wav(synth("grab the laptop next to the lamp", "en-us")),
                            Expectation("command", vocabulary=SCENE))
    texts = [h.text for h in tr.alternatives]
    assert texts and texts[0] == tr.text and len(set(texts)) == len(texts) and tr.answer is None
    assert all(h.source == "beam" and h.logprob is not None for h in tr.alternatives)
    assert sum(h.probability for h in tr.alternatives) == pytest.approx(1.0, abs=1e-3)


@needs_espeak
def test_whisper_yes_and_no_are_answers(whisper, synth):
    for said in ("yes", "no"):
        tr = whisper.transcribe(load_wav(synth(said, "en-us")), YESNO)
        assert tr.answer == said, tr


@needs_espeak
def test_pocketsphinx_gives_an_n_best(synth):
    from audio.backend_pocketsphinx import nbest_hypotheses

    rec = make_recogniser("pocketsphinx")
    tr = rec.transcribe(load_wav(synth("grab the red cup", "en-us")), Expectation("command"))
    hyps = nbest_hypotheses(rec.load())          # the decoder still holds this utterance
    assert len(hyps) >= 2 and len({h.text for h in hyps}) == len(hyps)
    assert sum(h.probability for h in hyps) == pytest.approx(1.0, abs=1e-3)
    if tr.alternatives:
        assert tr.alternatives[0].text == tr.text and all(h.source == "nbest" for h in tr.alternatives)


@needs_espeak
def test_recorded_session_never_grounds_a_wrong_object_silently(whisper, synth, demo, sim, tmp_path):
    """A spoken command through the recorded channel: the belief is logged, and the object handed
    over is the laptop, at once or after the questions a simulated person answers aloud."""
    from assistant.simuser import SimulatedUser
    from dialogue.engine import DialogueEngine

    engine = DialogueEngine(demo, sim=sim)
    user = SimulatedUser(demo, demo.object(3).box_xywh, seed=1)
    wavs = [synth("grab the laptop", "en-us")]
    channel = RecordedChannel(wavs, recognisers=(whisper, whisper), out_dir=tmp_path)
    turn = engine.handle(channel.hear(engine.expect_command()))
    assert turn.events[0].kind == "heard"
    for _ in range(3):
        if turn.result is not None:
            break
        answer = user(turn.prompts[-1], turn.expect)
        channel.files.append(synth(answer, "en-us"))
        turn = engine.handle(channel.hear(turn.expect))
    assert turn.result is not None and turn.result.object_id == 3, [e.kind for e in turn.events]
    log = (tmp_path / "transcript.jsonl").read_text()
    assert '"hypotheses"' in log and '"readings"' in log


def test_scene_variants_replace_unknown_words_by_nearest_scene_words():
    from audio.rescoring import scene_variants, unknown_words

    vocab = ("chair", "door", "floor", "cable", "wall", "book")
    assert unknown_words("The cat closest to the door.", vocab) == [1]
    variants = scene_variants("The cat closest to the door.", vocab)
    assert "The chair closest to the door." in variants and len(variants) <= 3
    assert scene_variants("The chair closest to the door.", vocab) == []


def test_a_joining_word_is_tried_in_place_of_an_unknown_word_after_a_noun():
    """ "the sign map says walk": the recogniser's likelihood may put "that" where it heard "map";
    after an article only scene words are tried ("the that" is no reading)."""
    from audio.rescoring import scene_variants

    vocab = ("sign", "walk", "man", "car")
    likes_that = lambda prefix, word: 0.0 if word.strip() == "that" else -10.0   # noqa: E731
    assert "The sign that says, walk." in scene_variants("The sign map says, walk.", vocab, likes_that)
    assert not any(" that " in v for v in scene_variants("The map says walk.", vocab, likes_that))


def test_a_filler_over_words_in_a_command_goes_last_and_all_fillers_are_nothing():
    from audio.backend_whisper import words_first

    hyps = [Hypothesis("okay", 0.56), Hypothesis("take care", 0.29), Hypothesis("the camera", 0.15)]
    assert [h.text for h in words_first(hyps)] == ["take care", "the camera", "okay"]
    assert words_first([Hypothesis("thank you", 0.7), Hypothesis("okay", 0.3)]) == []


@needs_espeak
def test_whisper_scores_scene_words_in_place_of_a_misheard_noun(whisper, synth):
    """Forced decoding of the real model: on a clip of "the chair ...", the scene variant of a
    misheard "cat" scores above the mishearing itself and takes the first place."""
    from audio.rescoring import rescored

    vocab = ("chair", "door", "floor", "cable", "wall", "book")
    dec = whisper.decoder()
    from audio.wav import pad_silence
    enc = dec.encode(pad_silence(load_wav(synth("the chair closest to the door", "en-us")), 0.3), None)
    heard = [Hypothesis("the cat closest to the door", 1.0, None, "beam", "The cat closest to the door.")]
    out = rescored(heard, lambda texts: dec.score_many(enc, texts), "The cat closest to the door.", vocab)
    assert out[0].text == "the chair closest to the door" and out[0].source == "rescored"
    assert sum(h.probability for h in out) == pytest.approx(1.0, abs=1e-3)


@needs_espeak
def test_a_faint_reply_counts_only_when_the_beam_hears_an_expected_answer(whisper, synth, monkeypatch):
    """A reply whose voice activity stays under the gate (as a digit cut to 0.3 s does) but
    reaches the faint threshold is decoded: kept when the open beam hears an expected answer,
    "no speech" otherwise; never forced onto an answer. The gate's own verdict is what is
    replaced here: the clip counts as faint (the real VAD still runs at the faint threshold)."""
    import audio.backend_whisper as bw

    real = bw.speech_spans_s
    monkeypatch.setattr(bw, "speech_spans_s", lambda a, threshold=bw.GATE_THRESHOLD, **k:
                        [] if threshold == bw.GATE_THRESHOLD else real(a, threshold, **k))
    tr = whisper.transcribe(load_wav(synth("three", "en-us")), CHOICE)
    assert tr.answer == "three" and tr.text == "three", tr
    tr = whisper.transcribe(load_wav(synth("grab the laptop", "en-us")), CHOICE)
    assert tr.text == "" and tr.rejected == "no speech" and tr.answer is None, tr
    tr = whisper.transcribe(load_wav(synth("two", "en-us")), Expectation("command", vocabulary=SCENE))
    assert tr.text == "" and tr.rejected == "no speech", tr     # a faint command is never taken


@needs_espeak
def test_next_token_likelihood_is_the_forced_score_of_that_token(whisper, synth):
    """The look-ahead used to shortlist words (after a prefix already written) is the model's own
    probability of the next token: it agrees with the difference of two forced scores."""
    from audio.backend_whisper import next_token_scorer, whisper_prompt
    from audio.wav import pad_silence

    dec = whisper.decoder()
    expect = Expectation("command", vocabulary=SCENE)
    enc = dec.encode(pad_silence(load_wav(synth("grab the laptop next to the lamp", "en-us")), 0.3),
                     whisper_prompt(expect)[0])
    lp = next_token_scorer(dec, enc)
    for prefix, word in ((" Grab the", " laptop"), (" Grab the", " lamp"), ("", " Grab")):
        forced = dec.score(enc, prefix + word) - (dec.score(enc, prefix) if prefix else 0.0)
        assert lp(prefix, word) == pytest.approx(forced, abs=1.0), (prefix, word)   # int8: not exact
    assert lp(" Grab the", " laptop") > lp(" Grab the", " sofa")
