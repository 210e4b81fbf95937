"""Whole sessions with the way other people describe things (issue 10), one group per kind of
failure: compounds taken as the name, adjectives and numbers read as the noun, synonyms and kinds
that embeddings miss, a missing name, long descriptions, descriptions taken for stray replies, and
shouted, plural and sloppy text. Real parser, WordNet and embeddings, over the scenes of the
human-style suite (``suites/scenes``); a missing WordNet degrades without a crash."""
from __future__ import annotations

import logging
from pathlib import Path

import pytest

from conftest import ROOT

SCENES = ROOT / "suites" / "scenes"


@pytest.fixture(scope="module")
def rooms():
    from perception.loaders import load_scene

    return {name: load_scene(SCENES / f"human_{name}.json") for name in ("living", "bedroom", "kitchen", "porch")}


@pytest.fixture(scope="module")
def need_wordnet():
    from perception.language.words import default_words

    if default_words().wordnet is None:
        pytest.skip("needs WordNet 3.0 (apt-get install wordnet-base wordnet-sense-index)")


def flow(report):
    return report.kinds(said=False)


def said(report):
    return [p.text for p in report.prompts]


def grounded(report):
    res = report.results[0]
    return (res.status, res.object_id, res.questions)


# --- the whole compound taken as the name ---------------------------------------------------------
@pytest.mark.parametrize("room, command, target", [
    ("living", "the tv remote control on the coffee table", 4),
    ("living", "universal remote lying on the sofa next to the laptop", 5),
    ("living", "an apple brand laptop", 17),
    ("living", "the macbook laptop on the couch", 17),
    ("bedroom", "the desk chair", 9),
    ("bedroom", "black leather office chair in front of the desk", 9),
])
def test_the_head_noun_is_the_name_and_modifiers_never_veto(run_session, rooms, need_wordnet, room, command, target):
    r = run_session(rooms[room], [command])
    assert flow(r) == ["heard", "parsed", "matched", "grounded", "ended"]
    assert grounded(r) == ("grounded", target, 0)


def test_a_compound_over_look_alikes_asks_between_them(run_session, rooms, need_wordnet):
    r = run_session(rooms["bedroom"], ["the alarm clock", "the one on the nightstand"])
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]
    assert said(r)[0] == "Do you mean the white clock on the nightstand or the black clock above the desk?"
    assert grounded(r) == ("grounded", 5, 1)


# --- adjectives, participles and numbers read as the noun ------------------------------------------
@pytest.mark.parametrize("room, command, target", [
    ("bedroom", "the solid white computer mouse", 11),
    ("kitchen", "silver, 4 slice toaster", 14),
    ("living", "many buttoned black remote on the wooden table", 4),
    ("kitchen", "the ripe yellow bannanas", 13),
])
def test_adjectives_participles_and_numbers_are_not_the_noun(run_session, rooms, need_wordnet, room, command, target):
    r = run_session(rooms[room], [command])
    assert flow(r) == ["heard", "parsed", "matched", "grounded", "ended"]
    assert grounded(r) == ("grounded", target, 0)


# --- synonyms and kinds that embeddings miss -------------------------------------------------------
@pytest.mark.parametrize("room, command, target", [
    ("living", "a blue glass urn on the tv stand", 12),     # urn -> vase
    ("living", "a brown leather recliner", 2),              # recliner -> armchair
    ("living", "the tree in the corner", 11),               # tree -> potted plant
    ("porch", "a ginger tabby cat", 8),                     # tabby -> cat
    ("porch", "the wooden rocking chair with the cat on it", 7),
])
def test_wordnet_kinds_name_the_object(run_session, rooms, need_wordnet, room, command, target):
    r = run_session(rooms[room], [command])
    assert flow(r) == ["heard", "parsed", "matched", "grounded", "ended"]
    assert grounded(r) == ("grounded", target, 0)


def test_without_wordnet_a_kind_is_not_a_name_and_nothing_crashes(run_session_with, rooms, monkeypatch, tmp_path,
                                                                  caplog):
    from perception.language.words import Words

    monkeypatch.setenv("ASSISTANT_WORDNET", str(tmp_path / "no-wordnet"))
    with caplog.at_level(logging.WARNING, logger="perception.language.wordnet"):
        r = run_session_with(Words.load(), rooms["living"], ["a brown leather recliner", "no"])
    assert r.results[0].status in ("not_found", "no_reply")
    assert not any(res.object_id == 2 and res.questions == 0 for res in r.results)
    lines = [rec for rec in caplog.records if rec.name == "perception.language.wordnet"]
    assert len(lines) == 1 and "WordNet unavailable" in lines[0].getMessage()


# --- a missing name offers the closest objects ------------------------------------------------------
def test_a_missing_name_offers_the_closest_object_as_a_yes_no_question(run_session, rooms, need_wordnet):
    r = run_session(rooms["living"], ["the white tv cabinet under the television", "yes"])
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]
    assert said(r)[0] == "I can't see a cabinet. Do you mean the white tv stand under the tv?"
    assert grounded(r) == ("grounded", 7, 1)


def test_a_missing_name_offers_the_closest_kinds_as_a_choice(run_session, rooms, need_wordnet):
    r = run_session(rooms["bedroom"], ["the keyboard", "none of them", "none of them"])
    assert flow(r)[:4] == ["heard", "parsed", "matched", "asked"]
    first = said(r)[0]
    # the laptop first: WordNet says a keyboard is a part of a computer; then the same kind of thing
    assert first.startswith("I can't see a keyboard. Do you mean the black laptop")
    assert "the white mouse" in first and "I can see:" not in first
    assert r.results[0].status == "not_found" and "I can see:" in said(r)[-1]


def test_a_planter_is_offered_the_plant_it_stands_by(run_session, rooms, need_wordnet):
    r = run_session(rooms["porch"], ["a large planter next to the vase", "yes"])
    assert said(r)[0] == "I can't see a planter. Do you mean the green potted plant next to the vase?"
    assert grounded(r) == ("grounded", 5, 1)


def test_only_when_nothing_is_close_the_scene_is_listed(run_session, rooms, need_wordnet):
    r = run_session(rooms["living"], ["a toaster"])
    assert flow(r) == ["heard", "parsed", "matched", "not_found", "ended"]
    # the list is the last resort: short, the objects the belief makes likely first
    assert said(r)[0].startswith("I can't see a toaster. I can see: two remotes")
    assert said(r)[0].count(",") <= 5


# --- long descriptions with details the scene graph lacks -----------------------------------------
def test_a_long_description_keeps_what_matches(run_session, rooms, need_wordnet):
    r = run_session(rooms["bedroom"], [
        "the white round topped alarm clock with red numbers on the table beside the bed", "yes"])
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]
    assert said(r)[0].endswith("Do you mean the white clock on the nightstand?")
    assert grounded(r) == ("grounded", 5, 1)


def test_a_feature_the_graph_holds_as_an_attribute_counts(run_session, rooms, need_wordnet):
    r = run_session(rooms["living"], ["white with grey stripes pillow"])
    assert flow(r) == ["heard", "parsed", "matched", "grounded", "ended"]
    assert grounded(r) == ("grounded", 9, 0)


# --- a description taken for a stray reply ----------------------------------------------------------
def test_a_description_naming_an_object_is_a_new_command_during_a_question(run_session, rooms, need_wordnet):
    r = run_session(rooms["living"], ["the remote", "white with grey stripes pillow"])
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "ignored", "not_found", "parsed",
                       "matched", "grounded", "ended"]  # the remote ends as replaced: one result line per command
    assert [r.status for r in r.results] == ["replaced", "grounded"]
    assert (r.results[1].status, r.results[1].object_id, r.results[1].questions) == ("grounded", 9, 0)


def test_with_no_question_open_a_described_one_is_a_command(run_session, rooms, need_wordnet):
    r = run_session(rooms["kitchen"], ["the silver one on the table", "the knife"])
    assert flow(r)[:4] == ["heard", "parsed", "matched", "asked"]
    assert said(r)[0] == "Do you mean the silver knife on the table or the silver toaster on the counter?"
    assert r.results[0].object_id == 8
    r = run_session(rooms["kitchen"], ["the one on the left"])        # only where: still an answer
    assert said(r) == ["There is no open question. What should I get?"]


# --- shouted, plural and sloppy text ------------------------------------------------------------------
def test_shouted_text_grounds(run_session, rooms, need_wordnet):
    r = run_session(rooms["living"], ["GREY SOFA WITH WHITE PILLOW"])
    assert flow(r) == ["heard", "parsed", "matched", "grounded", "ended"]
    assert grounded(r) == ("grounded", 1, 0)


@pytest.mark.parametrize("room, command, answer, target", [
    ("living", "REMOTES", "the silver one", 5),
    ("porch", "lawn chairs", "the second one", 2),
])
def test_plurals_ask_among_the_look_alikes(run_session, rooms, need_wordnet, room, command, answer, target):
    r = run_session(rooms[room], [command, answer])
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]
    assert grounded(r) == ("grounded", target, 1)


def test_misspelt_colours_are_read_as_colours(run_session, rooms, need_wordnet):
    r = run_session(rooms["living"], ["the silvr remote"])
    assert grounded(r) == ("grounded", 5, 0)
    r = run_session(rooms["porch"], ["the lavendar cushion", "yes"])
    assert said(r)[0] == "I can't see a lavender cushion. Do you mean the yellow cushion on the chair?"
    assert grounded(r) == ("grounded", 13, 1)


def test_scenes_of_the_suite_are_shipped():
    assert sorted(p.name for p in Path(SCENES).glob("human_*.json")) == [
        "human_bedroom.json", "human_kitchen.json", "human_living.json", "human_porch.json"]


def test_a_rare_synonym_does_not_hand_over_another_thing(run_session, need_wordnet):
    """WordNet lists "machine" among car's lemmas; a machine is not usually a car, so "the car" in
    an office with a fax machine must not ground the fax machine without asking (found on VG 5)."""
    from perception.language.words import default_words
    from perception.loaders import scene_from_dict

    wn = default_words().wordnet
    assert "machine" not in wn.synonyms("car") and "couch" in wn.synonyms("sofa")
    office = scene_from_dict({"format": "igsg-scene/1", "image_id": "office", "image_size_wh": [800, 600], "objects": [
        {"id": 1, "name": "fax machine", "box_xywh": [300, 380, 90, 35]},
        {"id": 2, "name": "chair", "attributes": ["black"], "box_xywh": [500, 300, 120, 200]},
        {"id": 3, "name": "desk", "box_xywh": [250, 400, 400, 150]}],
        "relations": [{"subject": 1, "predicate": "on", "object": 3}]})
    report = run_session(office, ["the car"])
    assert "grounded" not in flow(report)
    assert any(p.startswith("I can't see a car") for p in said(report)), said(report)
