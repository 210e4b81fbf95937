"""Unit tests of the rule-based language scene graph parser (perception.language.parser)."""
from __future__ import annotations


import pytest

from perception.language_graph import POSITIONAL_KINDS, Edge, LanguageGraph, Node, Positional
from perception.language.parser import parse


def names(g: LanguageGraph) -> list[str]:
    return [n.name for n in g.nodes]


def triples(g: LanguageGraph) -> set[tuple[str, str, str]]:
    return {(g.nodes[e.subject].name, e.predicate, g.nodes[e.object].name) for e in g.edges}


def pos(g: LanguageGraph) -> list[tuple[str, str, int, str | None]]:
    return [(g.nodes[p.node].name, p.kind, p.rank,
             None if p.reference is None else g.nodes[p.reference].name) for p in g.positionals]


# --- the paper's examples and the basic shape ---------------------------------------------------
def test_paper_example_two_edges_on_the_black_bag():
    g = parse("black bag in the car next to the red bag")
    assert g.nodes == (Node("bag", ("black",)), Node("car"), Node("bag", ("red",)))
    assert g.edges == (Edge(0, "in", 1), Edge(0, "next to", 2))
    assert g.target == 0 and g.positionals == ()


def test_green_cup_on_the_table():
    g = parse("Grab the green cup on the table.")
    assert g.nodes == (Node("cup", ("green",)), Node("table"))
    assert g.edges == (Edge(0, "on", 1),)
    assert g.target == 0
    assert g.triplets() == [("cup", "on", "table"), ("cup", "is", "green")]


def test_two_edges_on_cup():
    g = parse("the cup on the table next to the laptop")
    assert names(g) == ["cup", "table", "laptop"]
    assert g.edges == (Edge(0, "on", 1), Edge(0, "next to", 2))


# --- commands and politeness -------------------------------------------------------------------
@pytest.mark.parametrize("prefix", [
    "grab", "pick up", "bring me", "hand me", "get", "give me", "can you give me",
    "could you please pass me", "please", "where is", "find", "show me", "I want", "fetch", "take",
    "point to", "i would like", "can you please bring me", "hey robot, get me", "please grab",
])
def test_command_prefixes_are_stripped(prefix):
    g = parse(f"{prefix} the red mug")
    assert g.nodes == (Node("mug", ("red",)),)
    assert g.target == 0 and g.edges == ()


def test_trailing_politeness_and_particle():
    assert parse("pick the cup up please").nodes == (Node("cup"),)
    assert parse("bring me the remote control, thanks").nodes == (Node("remote control"),)


@pytest.mark.parametrize("det", ["the", "a", "that", "this", "my", "some", "an", "your"])
def test_determiners(det):
    assert parse(f"{det} bottle on the shelf").nodes == (Node("bottle"), Node("shelf"))


# --- predicates ----------------------------------------------------------------------------------
@pytest.mark.parametrize("pred", [
    "next to", "in front of", "on top of", "to the left of", "to the right of", "close to",
    "in back of", "on the side of", "inside of", "underneath", "beside", "near", "behind", "under",
    "above", "below", "against", "at", "with", "by",
])
def test_multiword_predicates(pred):
    g = parse(f"the cup {pred} the plate")
    assert names(g) == ["cup", "plate"]
    assert g.edges == (Edge(0, pred, 1),)


def test_auxiliary_dropped():
    assert triples(parse("the cup is on the table")) == {("cup", "on", "table")}
    assert triples(parse("the cup that is next to the laptop")) == {("cup", "next to", "laptop")}


@pytest.mark.parametrize("text, edge", [
    ("the cup that is on the table", ("cup", "on", "table")),
    ("the bag which is in the car", ("bag", "in", "car")),
    ("the man who is wearing a hat", ("man", "wearing", "hat")),
    ("the man wearing glasses", ("man", "wearing", "glasses")),
    ("the car parked on the street", ("car", "parked on", "street")),
    ("the cup sitting on the table", ("cup", "sitting on", "table")),
    ("the lamp standing next to the sofa", ("lamp", "standing next to", "sofa")),
    ("the man with glasses", ("man", "with", "glasses")),
    ("the cup is sitting on the table", ("cup", "sitting on", "table")),
])
def test_relative_clauses_and_participles(text, edge):
    g = parse(text)
    assert triples(g) == {edge}
    assert g.nodes[g.target].name == edge[0]


def test_relative_clause_attaches_to_the_noun_before_it():
    g = parse("the cup on the table that is next to the laptop")
    assert triples(g) == {("cup", "on", "table"), ("table", "next to", "laptop")}
    assert g.target == 0


@pytest.mark.parametrize("text, edge, target", [
    ("the chair with clothes on it", ("clothes", "on", "chair"), "chair"),
    ("the backpack the man is wearing", ("man", "wearing", "backpack"), "backpack"),
    ("the table that has a laptop on it", ("laptop", "on", "table"), "table"),
    ("the bowl with flowers in it", ("flower", "in", "bowl"), "bowl"),
    ("the cup the woman is holding", ("woman", "holding", "cup"), "cup"),
])
def test_inverse_forms(text, edge, target):
    g = parse(text)
    assert triples(g) == {edge}
    assert g.nodes[g.target].name == target
    assert len(g.nodes) == 2


def test_possessive_and_of():
    g = parse("the man's hat")
    assert triples(g) == {("man", "has", "hat")} and g.nodes[g.target].name == "hat"
    g = parse("the handle of the mug")
    assert triples(g) == {("mug", "has", "handle")} and g.nodes[g.target].name == "handle"
    g = parse("a cup of coffee")
    assert triples(g) == {("cup", "of", "coffee")} and g.nodes[g.target].name == "cup"
    g = parse("a bunch of bananas on the counter")
    assert names(g) == ["banana", "counter"] and g.edges == (Edge(0, "on", 1),)


def test_unknown_noun_is_a_noun():
    g = parse("the blorft on the table")
    assert g.nodes == (Node("blorft"), Node("table")) and g.edges == (Edge(0, "on", 1),)
    assert parse("grab the zorbling").nodes == (Node("zorbling"),)


# --- attributes and compounds ------------------------------------------------------------------
@pytest.mark.parametrize("text, node", [
    ("the big wooden box", Node("box", ("big", "wooden"))),
    ("the small striped cup", Node("cup", ("small", "striped"))),
    ("the tall empty bottle", Node("bottle", ("tall", "empty"))),
    ("the open laptop", Node("laptop", ("open",))),
    ("the green and white mug", Node("mug", ("green", "white"))),
    ("the cup that is green", Node("cup", ("green",))),
    ("the mug is red and white", Node("mug", ("red", "white"))),
    ("the dark blue plate", Node("plate", ("dark blue",))),
    ("the glass table", Node("table", ("glass",))),
    ("the coffee cup", Node("coffee cup")),
    ("the wine glass", Node("wine glass")),
    ("the tv remote", Node("tv remote")),
    ("the coffee table", Node("coffee table")),
    ("the teddy bear", Node("teddy bear")),
    ("the parking meter", Node("parking meter")),
    ("the remote control", Node("remote control")),
    ("the Coffee Cups", Node("coffee cup")),
    ("the glass", Node("glass")),
    ("the orange", Node("orange")),
    ("the orange cup", Node("cup", ("orange",))),
    ("the really big cup", Node("cup", ("big",))),
])
def test_attributes_and_compounds(text, node):
    g = parse(text)
    assert g.nodes == (node,)
    assert g.edges == () and g.positionals == ()


# --- positionals -------------------------------------------------------------------------------
@pytest.mark.parametrize("text, expected", [
    ("the leftmost cup", [("cup", "leftmost", 1, None)]),
    ("the rightmost cup", [("cup", "rightmost", 1, None)]),
    ("the topmost book", [("book", "top", 1, None)]),
    ("the bottom drawer", [("drawer", "bottom", 1, None)]),
    ("the middle cup", [("cup", "middle", 1, None)]),
    ("the cup in the center", [("cup", "middle", 1, None)]),
    ("the cup on the left", [("cup", "leftmost", 1, None)]),
    ("the cup on the right", [("cup", "rightmost", 1, None)]),
    ("the book at the top", [("book", "top", 1, None)]),
    ("the cup in the middle", [("cup", "middle", 1, None)]),
    ("the left cup", [("cup", "leftmost", 1, None)]),
    ("the cup second from the left", [("cup", "leftmost", 2, None)]),
    ("the second cup from the left", [("cup", "leftmost", 2, None)]),
    ("third from the right", [("one", "rightmost", 3, None)]),
    ("the last one on the right", [("one", "rightmost", 1, None)]),
    ("third left", [("one", "leftmost", 3, None)]),
    ("the second cup", [("cup", "leftmost", 2, None)]),
    ("the biggest cup", [("cup", "biggest", 1, None)]),
    ("the largest box", [("box", "biggest", 1, None)]),
    ("the smallest bowl", [("bowl", "smallest", 1, None)]),
    ("the tiniest bowl", [("bowl", "smallest", 1, None)]),
    ("the nearest cup", [("cup", "closest", 1, None)]),
    ("the farthest chair", [("chair", "farthest", 1, None)]),
    ("the furthest chair", [("chair", "farthest", 1, None)]),
    ("the cup closest to the lamp", [("cup", "closest", 1, "lamp")]),
    ("the cup nearest to the lamp", [("cup", "closest", 1, "lamp")]),
    ("the cup nearest the lamp", [("cup", "closest", 1, "lamp")]),
    ("the nearest cup to the lamp", [("cup", "closest", 1, "lamp")]),
    ("the chair farthest from the door", [("chair", "farthest", 1, "door")]),
    ("the cup closest to me", [("cup", "closest", 1, None)]),
    ("the biggest of the cups", [("cup", "biggest", 1, None)]),
    ("the left one", [("one", "leftmost", 1, None)]),
    ("the cup that is biggest", [("cup", "biggest", 1, None)]),
])
def test_positionals(text, expected):
    g = parse(text)
    assert pos(g) == expected
    assert g.edges == ()
    assert all(n.name not in ("left", "right", "top", "middle", "center") for n in g.nodes)
    assert all(p.kind in POSITIONAL_KINDS for p in g.positionals)
    assert g.target == g.positionals[0].node


def test_positional_with_an_edge():
    g = parse("the cup on the left next to the plate")
    assert triples(g) == {("cup", "next to", "plate")}
    assert g.positionals == (Positional(0, "leftmost", 1),)
    g = parse("the cup to the left of the plate")
    assert triples(g) == {("cup", "to the left of", "plate")} and g.positionals == ()


# --- replies ----------------------------------------------------------------------------------
@pytest.mark.parametrize("text, nodes, edges", [
    ("the one on the sofa", ["one", "sofa"], {("one", "on", "sofa")}),
    ("on the sofa", ["one", "sofa"], {("one", "on", "sofa")}),
    ("the one next to the laptop", ["one", "laptop"], {("one", "next to", "laptop")}),
    ("the mug", ["mug"], set()),
    ("it's the one under the chair", ["one", "chair"], {("one", "under", "chair")}),
    ("the one that is on the sofa", ["one", "sofa"], {("one", "on", "sofa")}),
])
def test_replies(text, nodes, edges):
    g = parse(text)
    assert names(g) == nodes and triples(g) == edges and g.target == 0


def test_red_one_and_left_one():
    assert parse("the red one").nodes == (Node("one", ("red",)),)
    g = parse("the left one")
    assert g.nodes == (Node("one"),) and g.positionals == (Positional(0, "leftmost", 1),)
    g = parse("on the left")
    assert g.nodes == (Node("one"),) and g.positionals == (Positional(0, "leftmost", 1),)


def test_negation_and_conjunction_do_not_crash():
    assert parse("not the red one").nodes == (Node("one", ("red",)),)
    assert parse("no, the red one").nodes == (Node("one", ("red",)),)
    g = parse("the cup and the plate on the table")
    assert names(g)[:2] == ["cup", "plate"] and g.target == 0
    assert triples(g) == {("cup", "on", "table"), ("plate", "on", "table")}
    g = parse("a plate containing a lemon and a banana")
    assert triples(g) == {("plate", "containing", "lemon"), ("plate", "containing", "banana")}


# --- robustness ---------------------------------------------------------------------------------
@pytest.mark.parametrize("text", [
    "", " ", "\n\t  ", "...", "?!,;:", "12345", "3 4 5", "the", "a an the", "please", "'s", "n't",
])
def test_nothing_to_parse_gives_empty_graph(text):
    g = parse(text)
    assert isinstance(g, LanguageGraph) and g.is_empty and g.edges == () and g.positionals == ()


@pytest.mark.parametrize("text", [
    "x" * 10_000, "the cup on " * 1000, "ünïcødé 日本語 🙂 ☕", "#$%^&*()" * 50,
    " ".join(["of", "and", "it", "with", "that", "second", "left", "'s", "is"] * 300),
    "on it", "with it on it", "the the the", "left right top", "of of of", "it", "me",
])
def test_never_raises(text):
    g = parse(text)
    assert isinstance(g, LanguageGraph)
    for e in g.edges:
        assert 0 <= e.subject < len(g.nodes) and 0 <= e.object < len(g.nodes)
    for p in g.positionals:
        assert 0 <= p.node < len(g.nodes) and p.kind in POSITIONAL_KINDS
    assert not g.nodes or 0 <= g.target < len(g.nodes)


def test_non_string_input():
    assert parse(None).is_empty  # type: ignore[arg-type]


@pytest.mark.parametrize("cased, spoken", [
    ("Grab the green cup on the table, please.", "grab the green cup on the table please"),
    ("Could you pass me the man's hat?", "could you pass me the man's hat"),
    ("The chair with clothes on it.", "the chair with clothes on it"),
    ("Black bag in the car, next to the red bag!", "black bag in the car next to the red bag"),
    ("The cup second from the LEFT.", "the cup second from the left"),
    ("Where's the TV remote?", "where's the tv remote"),
])
def test_lower_case_unpunctuated_parity(cased, spoken):
    a, b = parse(cased), parse(spoken)
    assert (a.nodes, a.edges, a.positionals, a.target) == (b.nodes, b.edges, b.positionals, b.target)


@pytest.mark.parametrize("text, edges, target", [
    ("the cup on the left wall", {("cup", "on", "wall")}, "cup"),
    ("the paper the doughnut is on", {("doughnut", "on", "paper")}, "paper"),
    ("the sidewalk that the people are walking on", {("person", "walking on", "sidewalk")}, "sidewalk"),
    ("the knife in the man's hand", {("knife", "in", "hand"), ("man", "has", "hand")}, "knife"),
    ("a dog chases the horse", {("dog", "chases", "horse")}, "dog"),
    ("the man sitting on the bench who is wearing a hat",
     {("man", "sitting on", "bench"), ("man", "wearing", "hat")}, "man"),
    ("the bottle at the edge of the table", {("bottle", "at the edge of", "table")}, "bottle"),
    ("the cup with its handle broken", {("cup", "with", "handle")}, "cup"),
])
def test_more_forms(text, edges, target):
    g = parse(text)
    assert triples(g) == edges and g.nodes[g.target].name == target


def test_side_word_before_a_noun_is_positional_on_that_noun():
    g = parse("the book on the top shelf")
    assert triples(g) == {("book", "on", "shelf")}
    assert pos(g) == [("shelf", "top", 1, None)]
    assert parse("the cup with its handle broken").nodes[1] == Node("handle", ("broken",))


def test_attribute_list_after_a_verb():
    g = parse("leaves on the trees are red, yellow and orange")
    assert g.nodes[0] == Node("leaf", ("red", "yellow", "orange")) and triples(g) == {("leaf", "on", "tree")}


def test_closest_to_me_and_in_front_of_me():
    assert pos(parse("the bottle in front of me")) == [("bottle", "closest", 1, None)]
    assert pos(parse("pick up the bottle that is closest to the sink")) == [("bottle", "closest", 1, "sink")]
    g = parse("the second bottle from the right on the shelf")
    assert pos(g) == [("bottle", "rightmost", 2, None)] and triples(g) == {("bottle", "on", "shelf")}


def test_benchmark_exits_2_without_shared(tmp_path, capsys):
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "scripts" / "bench_parser.py"
    spec = importlib.util.spec_from_file_location("bench_parser", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    bench.SHARED = tmp_path / "no-shared"
    assert bench.main([]) == 2
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and "not found" in out[0]
    assert bench.norm_predicate("is sitting in") == "sit in"
    assert bench.norm_triplet("Coffee Cups", "parked on", "Tables") == ("coffee cup", "park on", "table")


@pytest.mark.parametrize("text", ["the left-most cup", "the left most cup", "the Leftmost cup!"])
def test_leftmost_spellings(text):
    g = parse(text)
    assert g.nodes == (Node("cup"),) and g.positionals == (Positional(0, "leftmost", 1),)


# --- the word lists ----------------------------------------------------------------------------
def test_no_word_sits_in_two_tag_lists_whose_order_decides():
    """``_tag_word`` consults the lists in order: a word in two of them is read by the first only."""
    from itertools import combinations

    from perception.language.word_lists import TAG_PRECEDENCE
    clashes = {f"{a}/{b}": sorted(x & y) for (a, x), (b, y) in combinations(TAG_PRECEDENCE, 2) if x & y}
    assert clashes == {}


@pytest.mark.parametrize("verb", ["grab", "pick", "take", "bring", "give", "get", "show", "find", "fetch", "locate",
                                  "select", "choose"])
def test_every_command_verb_is_stripped(verb):
    from perception.language.vocabulary import COMMAND_VERBS, NOUN_LIKE_VERBS

    assert verb in COMMAND_VERBS and verb not in NOUN_LIKE_VERBS
    assert parse(f"{verb} the red cup").nodes == (Node("cup", ("red",)),)


@pytest.mark.parametrize("text", ["hand me the red cup", "pass me the red cup", "point to the red cup"])
def test_noun_like_verbs_are_stripped_with_what_follows(text):
    assert parse(text).nodes == (Node("cup", ("red",)),)


def test_one_folding_for_every_normaliser():
    from audio.text import normalise_transcript
    from perception.language.lexicon import normalise_name
    from perception.language.tagger import split_words
    from perception.language.vocabulary import fold_text, normalise_utterance
    from perception.language.words import Words

    assert fold_text("ｔｈｅ Cüp") == "the cup"
    assert normalise_utterance("ｔｈｅ Cüp!") == "the cup"
    assert split_words("ｔｈｅ Cüp", Words(None)) == ["the", "cup"]
    assert normalise_name("Cüps") == "cup"
    assert normalise_transcript("ｔｈｅ Cüp.") == "the cup"


@pytest.mark.parametrize("text, head, attrs", [
    ("a frosted sprinkled cupcake , one out of four to the right", "cupcake", ("frosted", "sprinkled")),
    ("a slightly overweight man in a yellow jersey", "man", ("overweight",)),
    ("a slightly eaten pizza , with a number of black olives", "pizza", ("eaten",)),
    ("a nicely dressed man and woman , cutting a cake together", "man", ("dressed",)),
    ("the only other muffin , between the two cups of coffee", "muffin", ("only",)),
    ("half a sandwich facing away from french fries", "sandwich", ("half",)),
    ("one of the cups", "cup", ()),
    ("far left of the couch the dog is laying on", "couch", ()),
    ("the left side of a parking meter", "parking meter", ()),
    ("tv screen thats on top of a dresser", "screen", ()),
    ("a baby polar bear standing next to its mother", "polar bear", ()),
    ("a gray and camoflaged bag with a hook", "bag", ("gray", "camoflaged")),
    ("the dark brown and / or black cat", "cat", ("dark brown", "black")),
    ("the very big cup", "cup", ("big",)),
    # an adverb WordNet knows only as one, before a participle or adjective, is never the head
    ("a beautifully carved wooden bench", "bench", ("carved", "wooden")),
    ("a fully grown brown horse next to the fence", "horse", ("grown", "brown")),
    ("an oddly shaped , slightly green vase", "vase", ("shaped", "green")),
    ("a neatly folded blue towel", "towel", ("folded", "blue")),
    # a participle after a preposition describes the noun after it
    ("a pair of matching shoes", "shoe", ("matching",)),
    # a singular noun after a number above one is part of a compound adjective
    ("the three story white building", "building", ("white",)),
    ("the two door red car", "car", ("red",)),
    # how a thing looks in the picture, not a place
    ("out of focus dog behind the fence", "dog", ("out of focus",)),
    ("the cat in focus", "cat", ("in focus",)),
    ("an off white bowl", "bowl", ("off white",)),
    # a colour word whose usual thing is a food, before a participle that starts a relation
    ("the orange sitting in a bowl", "orange", ()),
    ("a lemon placed on the table", "lemon", ()),
    ("the orange cup sitting on the table", "cup", ("orange",)),
    # "un" before a participle or adjective WordNet lacks as a whole word
    ("an unpeeled banana on the plate", "banana", ("unpeeled",)),
    ("the uneaten half of the sandwich", "sandwich", ("uneaten", "half")),
])
def test_the_head_of_real_peoples_descriptions(text, head, attrs):
    g = parse(text)
    assert g.target_node().name == head and g.target_node().attributes == attrs


def test_a_side_of_a_thing_is_the_thing_on_that_side():
    g = parse("the left side of a parking meter")
    assert g.target_node().name == "parking meter"
    assert [(p.kind, p.node) for p in g.positionals] == [("leftmost", g.target)]


def test_a_participle_after_a_preposition_describes_the_noun_it_precedes():
    g = parse("the knife in boiling water")
    assert g.target_node().name == "knife"
    assert [(g.nodes[e.subject].name, e.predicate, g.nodes[e.object].name) for e in g.edges] == [("knife", "in", "water")]
    assert g.nodes[g.edges[0].object].attributes == ("boiling",)


def test_off_is_still_a_preposition_before_a_noun():
    g = parse("the cup off the white table")
    assert g.target_node().name == "cup"
    assert [e.predicate for e in g.edges] == ["off"]
