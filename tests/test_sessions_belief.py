"""Whole sessions for issue 21, one group per kind: the typed belief offering on after a "no"
(a thing called by another word, a thing that is not there), the last-resort list, two scene
nouns with nothing between them, and the head-noun kinds (a material or brand word before the
noun, a count or measure phrase, a compound whose last word is what it is for, capitals and
hyphenated modifiers). Real parser, WordNet and embeddings over a hallway scene written here;
every sentence is invented for these tests."""
from __future__ import annotations

import pytest

from perception.scene import Relation, SceneGraph, SceneObject
from test_sessions_human import flow, need_wordnet, said  # noqa: F401  (need_wordnet is a fixture)


@pytest.fixture(scope="module")
def hall() -> SceneGraph:
    objs = (
        SceneObject(1, "bag", (100, 300, 120, 140), ("red", "fabric")),
        SceneObject(2, "rack", (300, 380, 260, 120), ("wooden", "brown")),
        SceneObject(3, "shoe", (320, 340, 80, 40), ("white",)),
        SceneObject(4, "umbrella", (600, 250, 60, 250), ("blue",)),
        SceneObject(5, "scissors", (760, 330, 60, 30), ("silver", "metal")),
        SceneObject(6, "dresser", (700, 360, 300, 260), ("white", "wooden")),
        SceneObject(7, "book", (860, 300, 60, 20), ("green",)),
        SceneObject(8, "refrigerator", (1080, 100, 180, 520), ("silver",), ("fridge",)),
        SceneObject(9, "mirror", (720, 60, 200, 200), ("round",)),
        SceneObject(10, "basket", (40, 500, 120, 120), ("wicker", "brown")),
        SceneObject(11, "door", (440, 40, 140, 560), ("green",)),
        SceneObject(12, "lamp", (960, 180, 60, 120), ("black",)),
    )
    rels = (Relation(3, "on", 2), Relation(4, "next to", 11), Relation(5, "on", 6), Relation(7, "on", 6),
            Relation(9, "above", 6), Relation(1, "next to", 2), Relation(10, "next to", 1), Relation(12, "on", 6))
    return SceneGraph(objs, rels, (1280, 720), "test-hall")


def offered(report, i):
    return set(report.prompts[i].option_ids)


# --- the belief after a "no" ------------------------------------------------------------------
def test_a_thing_called_by_another_word_is_offered_on_after_a_no(engine_for, hall, need_wordnet):
    # "the wicker thing by the rack": the first offer may be wrong; the person turns down every
    # offer without the basket, and the belief offers on until the basket comes (never a turned-down one)
    from dialogue.channel import Utterance
    engine = engine_for(hall)
    turn, seen = engine.handle(Utterance("the wicker thing by the rack")), []
    while turn.result is None:
        ids = list(turn.prompts[-1].option_ids)
        assert not set(ids) & set(seen)         # nothing turned down is offered again
        seen += [] if 10 in ids else ids
        reply = ("yes" if len(ids) == 1 else f"the {('first', 'second', 'third', 'fourth')[ids.index(10)]} one") if 10 in ids else "none of them"
        turn = engine.handle(Utterance(reply))
    assert turn.result.status == "grounded" and turn.result.object_id == 10


def test_after_the_policys_offers_are_turned_down_the_belief_offers_the_next_likely(run_session, hall,
                                                                                   need_wordnet):
    r = run_session(hall, ["the laundry hamper next to the bag", "none of them", "none of them"])
    assert len(r.prompts) == 3 and not offered(r, 0) & offered(r, 1)
    assert r.results[0].status == "not_found" and r.results[0].questions == 2


def test_something_absent_gets_one_more_offer_then_a_short_list_likely_first(run_session, hall, need_wordnet):
    r = run_session(hall, ["the hairbrush on the dresser", "no", "no"])
    res = r.results[0]
    assert res.status == "not_found" and res.questions == 2
    last = said(r)[-1]
    assert "I can see:" in last and last.split("I can see:")[1].count(",") <= 5
    firsts = set().union(*(offered(r, i) for i in range(len(r.prompts) - 1)))
    assert len(firsts) >= 2            # the second question offered what the first did not


def test_two_scene_nouns_with_nothing_between_them_ask_which(run_session, hall):
    # a misheard verb read as a noun ("mirror" for "bring her"): both are things the scene has
    r = run_session(hall, ["mirror the umbrella", "the umbrella"])
    assert flow(r)[:4] == ["heard", "parsed", "matched", "asked"]
    assert offered(r, 0) == {9, 4}
    assert r.results[0].object_id == 4


def test_a_relation_between_two_scene_nouns_still_hands_over(run_session, hall):
    r = run_session(hall, ["the umbrella next to the door"])
    assert r.results[0].status == "grounded" and r.results[0].object_id == 4 and r.results[0].questions == 0


# --- head nouns -----------------------------------------------------------------------------
def test_a_material_or_brand_word_before_the_noun_is_not_the_head(run_session, hall):
    r = run_session(hall, ["grab the suede bag", "fetch the adidas shoe on the rack"])
    assert [x.object_id for x in r.results] == [1, 3]


def test_a_count_or_measure_phrase_before_the_noun_is_not_the_head(run_session, hall):
    r = run_session(hall, ["hand me the pair of scissors", "a stack of books on the dresser"])
    assert [x.object_id for x in r.results] == [5, 7]


def test_a_compound_made_for_a_scene_thing_is_not_that_thing(run_session, hall, need_wordnet):
    # an umbrella stand is no umbrella: the umbrella is not offered as if it were the one named
    r = run_session(hall, ["the umbrella stand", "none of them"])
    assert 4 not in offered(r, 0) and 2 in offered(r, 0)     # the rack (a support), not the umbrella
    assert r.results[0].status == "not_found"


def test_capitals_and_hyphenated_modifiers(run_session, hall):
    r = run_session(hall, ["GET ME THE TWO-DOOR FRIDGE", "the three-drawer dresser", "THE SIX-INCH SCISSORS"])
    assert [x.object_id for x in r.results] == [8, 6, 5]
    assert all(x.questions == 0 for x in r.results)
