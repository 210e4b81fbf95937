"""The reasoning and ask modules on the paper's examples, with the real parser and embeddings."""
from __future__ import annotations

import pytest

from conftest import make_scene
from dialogue.asking import find_relation, phrase_options
from dialogue.grounding.matching import match_default
from dialogue.options import DialogueOptions, make_policy
from dialogue.policies.paper import match_object, match_paper
from dialogue.policy import Progress
from perception.language.parser import parse


def test_match_object_returns_edges_on_the_table(paper_scene, sim):
    graph = parse("cat on the table")
    edges = match_object(graph.edges[0], graph, list(paper_scene.relations), paper_scene, sim)
    texts = {(paper_scene.object(r.subject_id).name, r.predicate, paper_scene.object(r.object_id).name) for r in edges}
    assert ("plate", "on", "table") in texts and ("lamp", "next to", "table") in texts
    assert all(t[2] == "table" for t in texts)


def test_paper_cat_on_the_table_asks_among_what_is_at_the_table(paper_scene, sim):
    # no cat is on the table: Algorithm 1 finds the table edges, no subject match, asks over them
    result = match_paper(parse("the cat on the table"), paper_scene, sim)
    assert {2, 3, 4, 6}.issubset(set(result.ids))
    assert not any(c.exact for c in result.candidates)


def test_three_white_plates_are_asked_apart_by_distinct_relations(paper_scene, sim):
    for policy in ("paper", "default"):
        opts = DialogueOptions(policy=policy)
        result = (match_paper if policy == "paper" else match_default)(parse("grab the white plate"), paper_scene, sim)
        assert sorted(result.ids) == [2, 3, 4]
        move = make_policy(opts).next_move(Progress(parse("the white plate"), result, result.candidates), paper_scene)
        assert move.kind == "choice"
        texts = [o.text for o in move.options]
        assert len(set(texts)) == 3, texts
        assert any("cat" in t for t in texts) and any("lamp" in t for t in texts) and any("fork" in t for t in texts)


def test_find_relation_picks_the_least_shared_edge(paper_scene):
    chosen = find_relation([2, 3, 4], paper_scene)
    assert chosen == {2: ("near", "cat"), 3: ("next to", "lamp"), 4: ("next to", "fork")}


def test_yellow_thing_on_the_table_reaches_the_yellow_cup(paper_scene, sim):
    result = match_default(parse("the yellow thing on the table"), paper_scene, sim)
    assert result.ids == [8] and result.candidates[0].exact
    paper = match_paper(parse("the yellow thing on the table"), paper_scene, sim)
    assert 8 in paper.ids


def test_two_edges_intersect_on_the_subject(sim):
    scene = make_scene(
        [(1, "bag", ["black"], (100, 100, 40, 40)), (2, "car", [], (50, 50, 300, 200)),
         (3, "bag", ["red"], (150, 100, 40, 40)), (4, "bag", ["black"], (400, 100, 40, 40)),
         (5, "car", [], (380, 50, 300, 200)), (6, "bag", ["black"], (600, 400, 40, 40))],
        [(1, "in", 2), (1, "next to", 3), (4, "in", 5), (6, "next to", 3)])
    graph = parse("black bag in the car next to the red bag")
    assert len(graph.edges) == 2
    assert match_paper(graph, scene, sim).ids == [1]
    assert match_default(graph, scene, sim).ids == [1]


def test_colours_never_cross(sim, demo):
    assert sim.attribute("green", ("red",)).how == "contradiction"
    assert sim.attribute("grey", ("gray",)).ok
    result = match_default(parse("the green cup"), demo, sim)
    assert result.ids == [4]
    result = match_default(parse("the yellow cup"), demo, sim)
    assert sorted(result.ids) == [4, 5, 6] and not any(c.exact for c in result.candidates)


def test_synonyms_and_embeddings(sim, demo):
    assert match_default(parse("the couch"), demo, sim).ids == [1]          # lexicon synonym
    assert match_default(parse("grab the mug on the sofa"), demo, sim).ids == [6]
    assert sim.name("couch", ["sofa"]).ok and sim.cosine("sofa", "couch") > 0.8
    assert not sim.name("table", ["chair"]).ok


def test_duplicate_annotations_are_one_candidate(sim):
    scene = make_scene([(1, "cup", ["red"], (100, 100, 50, 50)), (2, "mug", [], (102, 101, 50, 50)),
                        (3, "cup", ["blue"], (300, 100, 50, 50))], [])
    result = match_default(parse("the cup"), scene, sim)
    assert sorted(result.ids) == [1, 3] and result.candidates[0].duplicates == (2,)
    assert sorted(match_paper(parse("the cup"), scene, sim).ids) == [1, 3]


def test_positional_words_resolve_from_boxes(sim, demo):
    assert match_default(parse("the leftmost cup"), demo, sim).ids == [6]
    assert match_default(parse("the cup on the right"), demo, sim).ids == [5]
    assert match_default(parse("the second cup from the left"), demo, sim).ids == [4]
    assert match_default(parse("the biggest cup"), demo, sim).ids == [5]
    assert match_default(parse("the cup closest to the laptop"), demo, sim).ids == [5]
    # the paper's algorithm has no positional reasoning: it asks
    assert len(match_paper(parse("the leftmost cup"), demo, sim).ids) == 3


def test_validation_when_the_only_candidate_matches_approximately(paper_scene, sim):
    for policy in ("paper", "default"):
        graph = parse("the green cup under the table")
        m = (match_paper if policy == "paper" else match_default)(graph, paper_scene, sim)
        move = make_policy(DialogueOptions(policy=policy)).next_move(Progress(graph, m, m.candidates), paper_scene)
        assert move.kind == "validate", (policy, m.ids)
        assert move.text == "Do you mean the green cup on the table?"


def test_nothing_matches(sim, demo):
    graph = parse("the banana")
    m = match_default(graph, demo, sim)
    move = make_policy(DialogueOptions()).next_move(Progress(graph, m, ()), demo)
    assert move.kind == "not_found"
    assert move.text.startswith("I can't see a banana. I can see: a sofa, a table")


def test_options_are_distinct_even_without_relations(sim):
    scene = make_scene([(1, "cup", [], (10, 10, 20, 20)), (2, "cup", [], (300, 10, 20, 20))], [])
    texts = [o.text for o in phrase_options([1, 2], scene)]
    assert texts == ["the cup on the left", "the cup on the right"]


def test_labels_are_embedded_once(sim, demo):
    from dialogue.grounding import similarity

    sim.warm({"sofa", "cup"})
    before = similarity.cache_size()
    for _ in range(3):
        match_default(parse("the couch next to the lamp"), demo, sim)
    after_first = similarity.cache_size()
    for _ in range(3):
        match_default(parse("the couch next to the lamp"), demo, sim)
    assert similarity.cache_size() == after_first >= before


def test_a_positional_word_asks_between_boxes_it_cannot_tell_apart(sim):
    # a detector's two boxes of one plant (a sliver inside the whole) sit at nearly the same height:
    # "the top plant" cannot choose between them by their boxes, a third plant far below is out
    scene = make_scene([(1, "plant", [], (420, 182, 59, 90)), (2, "plant", [], (462, 184, 17, 81)),
                        (3, "plant", [], (350, 400, 60, 70))], [])
    result = match_default(parse("the top plant"), scene, sim)
    assert sorted(result.ids) == [1, 2] and not result.positional_resolved
    assert any("a tie of 2" in t for t in result.trace)
    # "the bottom plant" is clear: the third one is far lower than both
    result = match_default(parse("the bottom plant"), scene, sim)
    assert result.ids == [3] and result.positional_resolved


def test_clear_positional_differences_still_resolve_without_a_question(sim):
    # two cups side by side, well apart for their width; sizes clearly different
    scene = make_scene([(1, "cup", [], (100, 300, 40, 50)), (2, "cup", [], (150, 300, 40, 50)),
                        (3, "cup", [], (400, 290, 60, 70)), (4, "bowl", [], (90, 360, 60, 30))], [])
    assert match_default(parse("the leftmost cup"), scene, sim).ids == [1]
    assert match_default(parse("the rightmost cup"), scene, sim).ids == [3]
    assert match_default(parse("the biggest cup"), scene, sim).ids == [3]
    assert match_default(parse("the cup closest to the bowl"), scene, sim).ids == [1]


@pytest.mark.parametrize("command, tied", [
    ("the box closest to the lamp", [1, 2]),     # 100.5 and 100.7 px from the lamp
    ("the leftmost box", [1, 2]),                # centres 3 px apart on 50 px wide boxes
    ("the box farthest from the lamp", [3]),     # clear
    ("the biggest box", [2]),                    # sizes are compared as they are (2,550 px > 2,500)
])
def test_near_ties_of_positional_words_are_asked(sim, command, tied):
    scene = make_scene([(1, "box", [], (100, 100, 50, 50)), (2, "box", [], (97, 300, 50, 51)),
                        (3, "box", [], (600, 200, 30, 30)), (4, "lamp", [], (100, 210, 30, 30))], [])
    result = match_default(parse(command), scene, sim)
    assert sorted(result.ids) == tied and result.positional_resolved == (len(tied) == 1), result.trace


def test_an_answer_among_the_options_still_picks_by_position(sim):
    # the options are on show: "the top one" between two near-tied boxes takes the one whose box
    # centre is higher (the sliver's, 224.5 against 227), as before
    from dialogue.grounding.matching import describe_among

    scene = make_scene([(1, "plant", [], (420, 182, 59, 90)), (2, "plant", [], (462, 184, 17, 81))], [])
    assert describe_among(parse("the top one"), [1, 2], scene, sim) == [2]
