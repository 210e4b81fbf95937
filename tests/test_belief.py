"""The belief over what was heard and meant: the distribution, its moves, and whole sessions.

Sessions drive the real engine (parser, matcher, embeddings) with speech utterances that carry
several readings, as the speech channels produce them; the recognisers themselves are exercised
in tests/test_audio_hypotheses.py."""
from __future__ import annotations

import pytest

from dialogue.grounding.belief import Belief, BeliefOptions, ReadingFit
from dialogue.channel import Utterance
from dialogue.engine import DialogueEngine

LAMP, LAPTOP, REMOTE, PLANT, RED_CUP = 8, 3, 9, 15, 6


def fits(*rows):
    return [ReadingFit(t, p, f, ids, "") for t, p, f, ids in rows]


# --- the distribution ----------------------------------------------------------------------------
def test_one_certain_reading_is_the_candidates_themselves():
    b = Belief.from_readings(fits(("the cup", 1.0, 1.0, (4, 5, 6))))
    assert [o for o, _ in b.probs] == [4, 5, 6] and b.misheard == 0.0
    assert b.p(4) == pytest.approx(1 / 3)


def test_readings_that_name_nothing_become_misheard_mass():
    """Weighed by how rarely people ask for what is not there (absent_prior 0.25)."""
    b = Belief.from_readings(fits(("and leave the red book", 0.6, 0.0, ()), ("hand me the red book", 0.4, 1.0, (12,))))
    assert b.top == (12, pytest.approx(0.4 / 0.55)) and b.misheard == pytest.approx(0.15 / 0.55)
    sure_absent = Belief.from_readings(fits(("and leave", 0.6, 0.0, ()), ("hand me the book", 0.4, 1.0, (12,))), 1.0)
    assert sure_absent.top == (12, pytest.approx(0.4))


def test_sure_belief_hands_over_and_shaky_one_confirms():
    sure = Belief.from_readings(fits(("grab the remote", 0.9, 1.0, (REMOTE,)), ("drop the remote", 0.1, 1.0, (REMOTE,))))
    assert sure.next_move() == ("hand_over", (REMOTE,))
    shaky = Belief.from_readings(fits(("hand me the book", 0.25, 1.0, (12,)), ("and leave", 0.75, 0.0, ())))
    assert shaky.next_move() == ("confirm", (12,))


def test_split_belief_asks_a_choice_among_the_likely_objects():
    b = Belief.from_readings(fits(("grab the lamp top", 0.55, 1.0, (LAMP,)), ("grab the laptop", 0.45, 1.0, (LAPTOP,))))
    kind, ids = b.next_move()
    assert kind == "choice" and set(ids) == {LAMP, LAPTOP}


def test_answers_update_with_their_confidence():
    b = Belief(((1, 1 / 3), (2, 1 / 3), (3, 1 / 3)))
    assert b.answered(2, [1, 2, 3], 0.98).p(2) > 0.95
    shaky = b.answered(2, [1, 2, 3], 0.5)
    assert shaky.p(2) == pytest.approx(0.5) and shaky.next_move()[0] != "hand_over"
    assert b.without([1]).p(2) == pytest.approx(0.5)


def test_cost_of_a_wrong_hand_over_sets_how_sure_is_sure():
    b = Belief(((1, 0.8), (2, 0.2)))
    assert b.next_move(BeliefOptions(wrong_cost=3.0))[0] == "hand_over"
    assert b.next_move(BeliefOptions(wrong_cost=10.0))[0] != "hand_over"


# --- sessions ------------------------------------------------------------------------------------
def speech(text, alternatives=(), confidence=None, heard=None):
    return Utterance(text, source="speech", heard_text=heard or text, alternatives=tuple(alternatives),
                     confidence=confidence)


def kinds(turn):
    return [e.kind for e in turn.events]


def test_typed_command_is_unchanged_by_the_belief(demo, sim):
    typed = DialogueEngine(demo, sim=sim).handle(Utterance("grab the laptop"))
    assert kinds(typed) == ["heard", "parsed", "matched", "grounded"] and typed.result.object_id == LAPTOP


def test_reading_that_names_something_wins_and_is_confirmed(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    utt = speech("and leave the red book on the shelf", [("and leave the red book on the shelf", 0.8),
                                                         ("hand me the red book on the shelf", 0.2)])
    turn = engine.handle(utt)
    assert kinds(turn) == ["heard", "belief", "parsed", "matched", "belief", "asked"]
    assert turn.events[1].data["step"] == "reading" and turn.events[1].data["text"] == "hand me the red book on the shelf"
    assert turn.events[4].data["step"] == "validate" and turn.prompts[0].kind == "validation"
    assert turn.prompts[0].option_ids == (12,)
    done = engine.handle(speech("yes", confidence=0.99))
    assert kinds(done) == ["heard", "reply", "grounded"] and done.result.object_id == 12


def test_split_hearing_asks_which_and_no_wrong_object_goes_out_silently(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    turn = engine.handle(speech("plant the remote", [("plant the remote", 0.5), ("grab the remote", 0.3),
                                                     ("grab the plant", 0.2)]))
    assert turn.result is None and turn.prompts[0].kind in ("question", "validation")
    assert REMOTE in turn.prompts[0].option_ids


def test_no_to_a_confirmation_moves_to_the_next_reading(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    turn = engine.handle(speech("grab the lamp", [("grab the lamp", 0.62), ("grab the laptop", 0.38)]))
    asked = turn.prompts[0]
    assert set(asked.option_ids) <= {LAMP, LAPTOP} and turn.result is None
    if len(asked.option_ids) == 2:
        answer = speech(["first", "second"][asked.option_ids.index(LAPTOP)] + " one", confidence=0.99)
        answer = speech(f"the {answer.text}", confidence=0.99)
    else:
        answer = speech("no" if asked.option_ids == (LAMP,) else "yes", confidence=0.99)
    after = engine.handle(answer)
    while after.result is None and after.prompts and after.prompts[0].option_ids:
        after = engine.handle(speech("yes" if after.prompts[0].option_ids[0] == LAPTOP else "no", confidence=0.99))
    assert after.result is not None and after.result.object_id == LAPTOP


def test_a_shaky_spoken_answer_is_confirmed_before_the_hand_over(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    assert first.prompts[0].kind == "question" and len(first.prompts[0].option_ids) == 3
    shaky = engine.handle(speech("two", confidence=0.4))
    assert kinds(shaky) == ["heard", "reply", "belief", "asked"] and shaky.prompts[0].kind == "validation"
    assert shaky.prompts[0].option_ids == (first.prompts[0].option_ids[1],)
    done = engine.handle(speech("yes", confidence=0.99))
    assert done.result.object_id == first.prompts[0].option_ids[1] and done.result.questions == 2


def test_a_clear_spoken_answer_is_taken_at_once(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    done = engine.handle(speech("two", confidence=0.97))
    assert kinds(done) == ["heard", "reply", "grounded"] and done.result.object_id == first.prompts[0].option_ids[1]


@pytest.mark.parametrize("other", ["what", "for", "both", "the blue one", "okay"])
def test_readings_of_an_answer_that_pick_nothing_do_not_make_a_weak_pick_sure(demo, sim, other):
    """ "what" / "for" (four, not offered) / "both" / "the blue one" (none is blue) / "okay" (0.75)
    or "one" (0.25): each of the others says something that is not the first option, so "one",
    the only reading that picks, has an absolute probability of 0.25: it is confirmed, not handed
    over (and no other option gains)."""
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    shaky = engine.handle(speech("one", [(other, 0.75), ("one", 0.25)], confidence=0.25))
    assert kinds(shaky) == ["heard", "reply", "belief", "asked"]
    assert shaky.prompts[0].text == f"Do you mean {first.prompts[0].options[0]}?"
    done = engine.handle(speech("yes", confidence=0.99))
    assert done.result.object_id == first.prompts[0].option_ids[0]


@pytest.mark.parametrize("filler", ["well", "thank you", "today", "mm"])
def test_a_reading_that_says_nothing_is_no_evidence_against_the_answer(demo, sim, filler):
    """A short answer the recogniser's open transcription heard as a filler or another word
    (0.98) while scoring the answers preferred "three" (0.015): the filler is no reply at all, so
    among what the hearing does say, "three" holds nearly everything and is handed over."""
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    done = engine.handle(speech("three", [(filler, 0.98), ("three", 0.015), ("two", 0.0004)], confidence=0.015))
    assert kinds(done) == ["heard", "reply", "grounded"] and done.result.object_id == first.prompts[0].option_ids[2]


def test_an_answer_not_offered_that_scores_beside_the_pick_keeps_it_unsure(demo, sim):
    """The same, but the recogniser also scored "four" (a number the choice of three does not
    offer) about as well as "three": what was said may not be an option, so it is confirmed."""
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    shaky = engine.handle(speech("three", [("today", 0.97), ("three", 0.015), ("four", 0.012), ("two", 0.003)],
                                 confidence=0.015))
    assert kinds(shaky) == ["heard", "reply", "belief", "asked"] and shaky.result is None
    assert shaky.prompts[0].option_ids == (first.prompts[0].option_ids[2],)


def test_an_answer_heard_two_ways_is_confirmed(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    shaky = engine.handle(speech("two", [("two", 0.5), ("three", 0.45), ("well", 0.05)], confidence=0.5))
    assert kinds(shaky) == ["heard", "reply", "belief", "asked"]
    assert shaky.prompts[0].text == f"Do you mean {first.prompts[0].options[1]}?"


def test_an_option_heard_only_as_a_faint_reading_is_confirmed_not_handed_over(demo, sim):
    """No hand-over on weak evidence: "four" to a choice of three, heard as "for" (0.997) and
    taken as "three" (0.0022): among the readings that pick an option "three" has nearly all the
    share, but "for" says a number the question does not offer, so the absolute probability of
    "three" is tiny and the option is confirmed first."""
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    shaky = engine.handle(speech("three", [("for", 0.997), ("three", 0.0022), ("two", 0.00002)], confidence=0.002))
    assert kinds(shaky) == ["heard", "reply", "belief", "asked"] and shaky.result is None
    assert shaky.prompts[0].option_ids == (first.prompts[0].option_ids[2],)
    assert engine.handle(speech("no", confidence=0.99)).result is None   # turned down: not handed over


def test_a_sure_spoken_pick_among_the_picking_readings_is_still_taken(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    done = engine.handle(speech("two", [("two", 0.9), ("to", 0.1)], confidence=0.9))
    assert kinds(done) == ["heard", "reply", "grounded"] and done.result.object_id == first.prompts[0].option_ids[1]


def test_a_reading_that_fits_several_options_supports_none(demo, sim):
    engine = DialogueEngine(demo, sim=sim)
    first = engine.handle(speech("the cup"))
    done = engine.handle(speech("the one on the sofa", [("the one on the sofa", 0.9), ("the cup", 0.1)],
                                confidence=0.9))
    assert kinds(done) == ["heard", "reply", "grounded"] and done.result.object_id == 6 and first.result is None
    # at 0.6 the pick's absolute probability is below the bar: it is confirmed ("the cup" picks none)
    engine = DialogueEngine(demo, sim=sim)
    engine.handle(speech("the cup"))
    shaky = engine.handle(speech("the one on the sofa", [("the one on the sofa", 0.6), ("the cup", 0.4)],
                                 confidence=0.6))
    assert kinds(shaky) == ["heard", "reply", "belief", "asked"] and shaky.prompts[0].option_ids == (6,)


def test_none_of_them_offers_what_other_readings_of_the_command_named(demo, sim):
    """ "the plate" (0.7) or "the plant" (0.3): the two plates are asked about; "none of them"
    leaves the policy nothing, and the plant the other reading named is offered instead of "I can't
    find it" (confirmed: it was heard only as the less likely reading). Typed text has no other
    readings: after "none of them" its scene-wide belief offers once what fits next (never a plate
    turned down), and a second "none of them" ends the command."""
    engine = DialogueEngine(demo, sim=sim)
    turn = engine.handle(speech("the plate", [("the plate", 0.7), ("the plant", 0.3)]))
    assert set(turn.prompts[0].option_ids) == {7, 14} and turn.result is None
    after = engine.handle(speech("none of them", confidence=0.99))
    assert "widened" in kinds(after) and after.result is None and after.prompts[0].option_ids == (15,)
    assert engine.handle(speech("yes", confidence=0.99)).result.object_id == 15
    typed = DialogueEngine(demo, sim=sim)
    typed.handle(Utterance("the plate"))
    again = typed.handle(Utterance("none of them"))
    assert again.result is None and again.prompts[0].option_ids and not {7, 14} & set(again.prompts[0].option_ids)
    last = typed.handle(Utterance("none of them"))
    assert last.result.status == "not_found" and last.result.object_id is None


def test_still_believed_keeps_likely_objects_not_turned_down():
    from dialogue.hearing import still_believed

    b = Belief(((5, 0.5), (6, 0.3), (7, 0.02)), 0.18)
    assert [c.object_id for c in still_believed(b, {5})] == [6]
    assert still_believed(None, set()) == []


def test_a_misheard_verb_read_as_a_scene_noun_asks_which_instead_of_handing_over(demo, sim):
    """ "plant the remote" (a misheard "hand me the remote"): two things the scene has and nothing
    between them; neither is handed over without a question."""
    engine = DialogueEngine(demo, sim=sim)
    turn = engine.handle(speech("plant the remote", confidence=0.9))
    assert turn.result is None and set(turn.prompts[-1].option_ids) == {PLANT, REMOTE}
    done = engine.handle(speech("the remote", confidence=0.95))
    assert done.result is not None and done.result.object_id == REMOTE


# --- the typed prior -----------------------------------------------------------------------------
def test_the_typed_prior_covers_every_object_and_keeps_mass_for_something_absent(demo, sim):
    from dialogue.grounding.matching import match_default
    from dialogue.grounding.prior import scene_prior
    from perception.language.parser import parse

    graph = parse("the drinking vessel on the sofa")
    b = scene_prior(graph, demo, sim, match_default(graph, demo, sim))
    assert {o for o, _ in b.probs} == {o.id for o in demo.objects} and 0 < b.misheard < 1
    assert sum(p for _, p in b.probs) + b.misheard == pytest.approx(1.0)
    ranked = [o for o, _ in b.probs]
    assert ranked.index(RED_CUP) < ranked.index(LAMP)     # a cup, and on the sofa: before a lamp


def test_still_believed_gives_up_when_absent_outweighs_what_is_left():
    from dialogue.hearing import still_believed

    b = Belief.from_weights({1: 0.6, 2: 0.3, 3: 0.01}, 0.05)
    assert [c.object_id for c in still_believed(b, {1})] == [2]              # the next most likely, alone
    assert [c.object_id for c in still_believed(b, {1, 2})] == []            # only absent is left
    assert still_believed(b, {1}, questions_left=0) == []                    # the budget is spent
    split = Belief.from_weights({1: 0.5, 2: 0.3, 3: 0.3, 4: 0.3}, 0.05)
    assert {c.object_id for c in still_believed(split, {1})} == {2, 3, 4}    # a choice among the likely
    assert all(not c.exact for c in still_believed(split, {1}))              # confirmed, never handed over
