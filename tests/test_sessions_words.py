"""Whole sessions for how the head noun meets a detector's classes (issue 10, second part): kinds
WordNet files deeper than three links under a class ("a goose" for a bird), young animals ("the
black lamb" for a sheep), proper names left out ("a burger" is the sandwich, not the judge),
signals ("the stoplight"), parts and clothing offered as the whole they belong to when the scene
has no such part ("a hand ...", "the red sweater", "the tabletop"), an object's other names read
in the sense of its own ("the person" never names a knife through "blade"), and head-finding in
long descriptions ("a slightly eaten pizza", "half a sandwich", "the left side of the bench").

Scenes are written here the way the detector's scene graphs are: COCO class names, with the
everyday names (``lexicon.everyday_names``) as aliases. Real parser, WordNet and embeddings."""
from __future__ import annotations

import pytest
from test_sessions_human import flow, said
from test_sessions_human import grounded as result

from perception.language.lexicon import everyday_names
from perception.scene import Relation, SceneGraph, SceneObject


@pytest.fixture(scope="module", autouse=True)
def need_wordnet():
    from perception.language.words import default_words

    if default_words().wordnet is None:
        pytest.skip("needs WordNet 3.0 (apt-get install wordnet-base wordnet-sense-index)")


def scene(*objects, relations=()):
    """Objects as (class, attributes, x): boxes side by side, ids from 1."""
    objs = tuple(SceneObject(i, name, (float(x), 300.0, 120.0, 160.0), tuple(attrs), everyday_names(name))
                 for i, (name, attrs, x) in enumerate(objects, start=1))
    return SceneGraph(objs, tuple(Relation(s, p, o) for s, p, o in relations), image_size_wh=(1280, 720))


def grounds_at_once(run_session, objects, command, target):
    r = run_session(scene(*objects), [command])
    assert flow(r) == STRAIGHT, said(r)
    assert result(r) == ("grounded", target, 0)


STRAIGHT = ["heard", "parsed", "matched", "grounded", "ended"]
ASKED_YES = ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]


# --- kinds of a detector class at any depth, young animals, proper names, signals -----------------
@pytest.mark.parametrize("objects, command, target", [
    ((("person", (), 100), ("bird", ("white",), 400), ("dog", (), 700)), "a goose", 2),
    ((("bird", ("brown",), 100), ("cat", (), 400)), "the brown duck", 1),
    ((("sheep", ("white",), 100), ("sheep", ("black",), 400), ("dog", ("black",), 700)), "the black lamb", 2),
    ((("horse", ("brown",), 100), ("dog", ("brown",), 400)), "a brown foal", 1),
    ((("pizza", (), 100), ("sandwich", (), 400), ("cup", (), 700)), "a burger", 2),
    ((("car", ("red",), 100), ("traffic light", (), 400)), "the stoplight", 2),
    ((("car", ("red",), 100), ("truck", ("white",), 400)), "the white van", 2),
])
def test_a_kind_of_a_detector_class_grounds_it_at_once(run_session, objects, command, target):
    grounds_at_once(run_session, objects, command, target)


# --- an object's other names are read in the sense of its own -----------------------------------------
def test_the_person_is_not_a_knife_nor_a_remote_nor_a_hot_dog(run_session):
    # "blade", "controller" and "hot dog" each have a sense that is a person in WordNet
    r = run_session(scene(("knife", (), 100), ("remote", (), 300), ("hot dog", (), 500), ("person", (), 800)),
                    ["the person"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 4, 0)


def test_a_cat_is_not_a_guy_and_a_dog_is_not_a_toy(run_session):
    r = run_session(scene(("person", (), 100), ("cat", (), 400)), ["the cat"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 2, 0)
    r = run_session(scene(("teddy bear", (), 100), ("dog", (), 400)), ["the dog"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 2, 0)
    r = run_session(scene(("hot dog", (), 100), ("dog", (), 400)), ["the dog"])     # a hot dog is no dog
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 2, 0)


def test_a_sofa_is_not_the_chair_its_seat_alias_covers(run_session):
    # "seat" is an everyday name of the chair class; a sofa is a kind of seat, not a chair: asked
    r = run_session(scene(("chair", ("brown",), 100), ("dog", (), 600)), ["the sofa", "yes"])
    assert flow(r)[:4] == ["heard", "parsed", "matched", "asked"]
    assert said(r)[0].startswith("I can't see a sofa. Do you mean the brown chair")
    assert result(r) == ("grounded", 1, 1)


# --- a missing part or piece of clothing offers the whole it belongs to -----------------------------
@pytest.mark.parametrize("command, noun", [
    ("a hand holding a corn dog", "hand"),
    ("the right arm", "arm"),
    ("the red sweater", "sweater"),
])
def test_a_missing_body_part_or_garment_offers_the_person(run_session, command, noun):
    r = run_session(scene(("person", ("red",), 100), ("umbrella", ("blue",), 700)), [command, "yes"])
    assert flow(r) == ASKED_YES, said(r)
    assert said(r)[0].startswith(f"I can't see {'an' if noun[0] in 'aeiou' else 'a'} {noun}"), said(r)
    assert "Do you mean the red person" in said(r)[0]
    assert result(r) == ("grounded", 1, 1)


def test_without_wordnet_a_missing_part_lists_the_scene_as_before(run_session_with):
    from perception.language.words import Words

    r = run_session_with(Words(None), scene(("person", ("red",), 100), ("umbrella", ("blue",), 700)), ["a hand holding a corn dog"])
    assert flow(r) == ["heard", "parsed", "matched", "not_found", "ended"], said(r)
    assert "I can see:" in said(r)[0]


def test_a_missing_tabletop_offers_the_table(run_session):
    r = run_session(scene(("cup", ("white",), 100), ("dining table", ("wooden",), 400)), ["the tabletop", "yes"])
    assert flow(r) == ASKED_YES, said(r)
    assert said(r)[0].startswith("I can't see a tabletop. Do you mean the wooden dining table")
    assert result(r) == ("grounded", 2, 1)


def test_a_part_named_with_its_whole_offers_the_whole_the_command_names(run_session):
    # "the trunk of the elephant": the whole the command names, not WordNet's (a tree's trunk)
    r = run_session(scene(("elephant", ("grey",), 100), ("potted plant", (), 600)),
                    ["the trunk of the elephant", "yes"])
    assert flow(r) == ASKED_YES, said(r)
    assert "Do you mean the grey elephant" in said(r)[0]
    assert result(r) == ("grounded", 1, 1)


def test_a_part_of_a_named_whole_is_read_as_the_part_not_as_another_sense(run_session):
    # "hood" is usually a hoodlum (a kind of person); of a car it is the bonnet: the whole is offered,
    # the one whose colour the command gives
    r = run_session(scene(("person", (), 100), ("car", ("blue",), 400), ("car", ("red",), 700)),
                    ["the hood of the red car", "yes"])
    assert flow(r) == ASKED_YES, said(r)
    assert said(r)[0] == "I can't see a hood. Do you mean the red car?"
    assert result(r) == ("grounded", 3, 1)


def test_a_class_name_never_names_another_class_through_a_synonym_of_its_alias(run_session):
    # "book" and the laptop's alias "notebook" are lexicon synonyms (a paper notebook), but a book
    # is a detector class of its own: the laptop is no book
    r = run_session(scene(("laptop", (), 100), ("book", (), 400)), ["the book"])
    assert flow(r) == STRAIGHT, said(r)
    assert result(r) == ("grounded", 2, 0)
    r = run_session(scene(("laptop", (), 100), ("cup", (), 400)), ["the book"])
    assert said(r)[0] == "I can't see a book. I can see: a laptop, a cup.", said(r)


@pytest.mark.parametrize("objects, command", [
    ((("person", (), 100), ("cup", (), 400)), "the controller"),    # a remote's; also an accountant
    ((("person", (), 100), ("cup", (), 400)), "the blade"),         # a knife's; also a dashing young man
    ((("boat", (), 100), ("cup", (), 400)), "the scooter"),         # a motorcycle's; also a water scooter
    ((("bench", (), 100), ("cup", (), 400)), "the settee"),         # a couch's
    ((("dog", (), 100), ("cup", (), 400)), "the stuffed animal"),   # a teddy bear's
])
def test_an_everyday_name_of_one_class_never_grounds_another_class(run_session, objects, command):
    r = run_session(scene(*objects), [command])
    assert said(r)[0].startswith(f"I can't see a {command.split(' ', 1)[1]}."), said(r)
    assert "grounded" not in flow(r)


@pytest.mark.parametrize("command", ["the fan", "the speaker", "the pitcher", "the guard", "the ruler"])
def test_a_word_that_also_names_a_made_thing_never_grounds_a_person_at_once(run_session, command):
    # a fan, a loudspeaker, a jug, a safety guard, a rule: a robot asked for one must not reach for a person
    r = run_session(scene(("person", (), 100), ("cup", (), 400)), [command, "no"])
    assert said(r)[0].startswith(f"I can't see a {command.split(' ', 1)[1]}."), said(r)
    assert "grounded" not in flow(r)


def test_a_driver_is_a_person_though_wordnet_files_it_under_operators(run_session):
    grounds_at_once(run_session, (("car", (), 100), ("person", (), 400)), "the driver", 2)


def test_a_bike_is_a_bicycle_or_a_motorcycle(run_session):
    r = run_session(scene(("bicycle", (), 100), ("motorcycle", (), 400)), ["the bike", "the second one"])
    assert said(r)[0] == "Do you mean the bicycle or the motorcycle?"
    assert result(r) == ("grounded", 2, 1)


# --- what a detector's class covers that WordNet files elsewhere, and product names ----------------
@pytest.mark.parametrize("objects, command, target", [
    ((("person", (), 100), ("boat", (), 400), ("motorcycle", (), 700)), "the scooter", 3),
    ((("book", (), 100), ("laptop", (), 400)), "the macbook", 2),
    ((("car", (), 100), ("boat", (), 400)), "the ship", 2),
    ((("sink", (), 100), ("toilet", (), 400)), "the urinal", 2),
    ((("cell phone", (), 100), ("remote", (), 400)), "the wiimote", 2),
    ((("person", (), 100), ("potted plant", (), 400), ("vase", (), 700)), "the planter", 2),
])
def test_what_a_detector_class_covers_grounds_it_at_once(run_session, objects, command, target):
    grounds_at_once(run_session, objects, command, target)


# --- the head of a long description ---------------------------------------------------------------
@pytest.mark.parametrize("objects, command, target", [
    ((("pizza", (), 100), ("dining table", (), 400), ("cup", (), 700)), "a slightly eaten pizza", 1),
    ((("sandwich", (), 100), ("cup", (), 400)), "half a sandwich", 1),
    ((("donut", (), 100), ("cup", (), 700)), "a frosted sprinkled donut , one out of four", 1),
    ((("bench", (), 100), ("bench", (), 600), ("dog", (), 900)), "the left side of a bench", 1),
    ((("person", (), 100), ("cake", (), 400)), "a nicely dressed man", 1),
    ((("tv", ("black",), 100), ("chair", (), 400)), "tv screen thats black", 1),
    ((("cat", ("black",), 100), ("dog", ("black",), 400)), "the dark brown and / or black cat", 1),
    ((("truck", ("white",), 100), ("truck", ("red",), 400), ("car", ("red",), 700)),
     "a lovingly restored old red truck", 2),
    ((("horse", ("white",), 100), ("horse", ("brown",), 400)), "a fully grown brown horse", 2),
    ((("bus", ("red",), 100), ("bus", ("gray",), 400)), "the two story gray bus", 2),
    ((("bowl", ("white",), 100), ("bowl", ("blue",), 400)), "an off white bowl", 1),
])
def test_the_head_of_a_long_description_is_found(run_session, objects, command, target):
    grounds_at_once(run_session, objects, command, target)


def test_an_orange_sitting_in_a_bowl_is_the_fruit(run_session):
    objects = (("orange", (), 100), ("bowl", ("white",), 100), ("cup", ("orange",), 700))
    r = run_session(scene(*objects, relations=((1, "in", 2),)), ["the orange sitting in the bowl"])
    assert flow(r) == STRAIGHT, said(r)
    assert result(r) == ("grounded", 1, 0)


def test_out_of_focus_is_how_a_thing_looks_not_where_it_is(run_session):
    objects = (("dog", (), 100), ("sheep", (), 400), ("sheep", (), 700))
    r = run_session(scene(*objects, relations=((2, "behind", 1),)), ["out of focus sheep behind the dog"])
    assert flow(r) == STRAIGHT, said(r)
    assert result(r) == ("grounded", 2, 0)


def test_one_of_the_cups_is_the_cups(run_session):
    r = run_session(scene(("cup", ("red",), 100), ("cup", ("blue",), 400), ("bowl", (), 700)),
                    ["one of the cups", "the red one"])
    assert flow(r) == ["heard", "parsed", "matched", "asked", "heard", "reply", "grounded", "ended"]
    assert said(r)[0] == "Do you mean the red cup or the blue cup?"
    assert result(r) == ("grounded", 1, 1)


# --- this round: misspelt nouns, names read in a sense only filed with the own, hidden heads ---------
@pytest.mark.parametrize("objects, command, target", [
    ((("knife", (), 100), ("scissors", (), 400)), "the scissore", 2),
    ((("snowboard", (), 100), ("skis", (), 400), ("person", (), 700)), "the skiis", 2),
    ((("dog", ("black",), 100), ("person", ("black",), 400)), "the black peron", 2),
    ((("cat", (), 100), ("dog", ("white",), 400)), "a husky", 2),
    ((("couch", (), 100), ("chair", ("red",), 400), ("dining table", (), 700)),
     "a red and taupe patterned chair", 2),
    ((("person", (), 100), ("skis", (), 400), ("skis", (), 700), ("skis", (), 1000)), "middle set of skis", 3),
])
def test_a_misspelt_or_hidden_head_grounds_at_once(run_session, objects, command, target):
    grounds_at_once(run_session, objects, command, target)


def test_a_tie_between_two_nouns_is_not_guessed(run_session):
    # "cate" is one edit from both cat and cake: not corrected, so nothing is grounded at once
    r = run_session(scene(("cat", (), 100), ("cake", (), 400)), ["the white cate"])
    assert "grounded" not in flow(r)[:4], said(r)
    assert said(r)[0].startswith("I can't see a cate"), said(r)


def test_a_wheel_is_not_the_remote_through_its_controller_alias(run_session):
    # a steering wheel is a kind of control; the remote's "controller" is the mechanism only filed
    # with it, so "the wheel" never names the remote; "the controller" still does
    objects = (("remote", (), 100), ("bicycle", (), 500))
    r = run_session(scene(*objects), ["the front wheel of the bicycle", "yes"])
    assert "remote" not in said(r)[0], said(r)
    assert result(r) == ("grounded", 2, 1), said(r)
    r = run_session(scene(*objects), ["the controller"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 1, 0)


@pytest.mark.parametrize("objects, command, target", [
    ((("sandwich", (), 100), ("cup", (), 400)), "the sandwich inthe front", 1),
    ((("motorcycle", (), 100), ("car", ("blue",), 400), ("car", ("red",), 700)), "ablue car", 2),
    ((("person", ("blue",), 100), ("truck", ("white",), 400)), "a white truck follows", 2),
])
def test_words_run_together_or_inflected_ground_at_once(run_session, objects, command, target):
    grounds_at_once(run_session, objects, command, target)


def test_the_second_from_the_right_before_the_noun(run_session):
    objects = (("zebra", (), 100), ("zebra", (), 400), ("zebra", (), 700), ("person", (), 1000))
    r = run_session(scene(*objects), ["the seond from the right zebra"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 2, 0), said(r)
    r = run_session(scene(*objects), ["the second to the left zebra"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 2, 0), said(r)


@pytest.mark.parametrize("objects, command, target", [
    ((("sandwich", (), 100), ("cup", (), 400)), "the back half of the sandwich", 1),
    ((("horse", ("gray",), 100), ("horse", ("brown",), 400)), "a dapple grey horse", 1),
    ((("surfboard", ("white",), 100), ("surfboard", ("white",), 400)), "left hand white surfboard", 1),
])
def test_a_head_behind_a_shade_or_a_half_grounds_at_once(run_session, objects, command, target):
    grounds_at_once(run_session, objects, command, target)


def test_a_class_name_grounds_its_class_without_asking_about_another(run_session):
    # a vase is a kind of jar, a bottle's other name; "the vase" is the vase, at once
    r = run_session(scene(("bottle", ("green",), 100), ("vase", ("white",), 400)), ["the vase"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 2, 0), said(r)
    # with no sandwich, "the sandwich" offers the hot dog as the closest thing, with one question
    r = run_session(scene(("hot dog", (), 100), ("cup", (), 400)), ["the sandwich", "yes"])
    assert flow(r) == ASKED_YES, said(r)
    assert said(r)[0].startswith("I can't see a sandwich. Do you mean the hot dog"), said(r)
    assert result(r) == ("grounded", 1, 1)


def test_an_upside_down_glass_is_the_glass(run_session):
    r = run_session(scene(("wine glass", (), 100), ("bottle", (), 400)), ["an upside - down wine glass"])
    assert flow(r) == STRAIGHT and result(r) == ("grounded", 1, 0), said(r)


# --- a participle with its particle before the noun ("the blurred out man") ------------------------
@pytest.mark.parametrize("objects, command, target", [
    ((("dog", (), 100), ("person", (), 400), ("chair", (), 700)), "the blurred out man", 2),
    ((("cup", (), 100), ("chair", ("brown",), 400)), "the pulled out brown chair", 2),
    ((("bowl", (), 100), ("wine glass", (), 400)), "a knocked over glass", 2),
])
def test_a_participle_and_its_particle_describe_the_noun(run_session, objects, command, target):
    grounds_at_once(run_session, objects, command, target)


@pytest.mark.parametrize("text, head, attrs, edges", [
    ("the zoomed in picture", "picture", ("zoomed",), []),
    ("the folded up napkin", "napkin", ("folded",), []),
    ("the man blurred out", "man", ("blurred",), []),           # after its noun: nothing to drop
    ("the cup filled up with tea", "cup", (), ["filled up with"]),  # a relation after the noun stays
])
def test_a_particle_goes_only_before_the_noun(text, head, attrs, edges):
    from perception.language.parser import parse

    g = parse(text)
    node = g.target_node()
    assert (node.name, node.attributes, [e.predicate for e in g.edges]) == (head, attrs, edges)


def test_a_noun_that_is_also_an_adjective_before_a_position_is_a_command(run_session):
    # "husky" is a WordNet adjective and noun: before "on the right" it names the dog, so the line
    # is a command, not an answer with no open question
    objects = (("dog", ("white",), 100), ("cat", (), 400), ("dog", ("black",), 700))
    grounds_at_once(run_session, objects, "husky on the right", 3)
