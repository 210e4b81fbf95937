"""WordNet: located by one function, derived once and cached, degrading to nothing when absent."""
from __future__ import annotations

import logging

import pytest

from perception.language import wordnet, wordnet_source
from perception.language.words import Words, default_words


def need_wordnet():
    try:
        wordnet_source.locate_wordnet()
    except wordnet_source.WordNetError as exc:
        pytest.skip(f"needs WordNet 3.0 (apt-get install wordnet-base wordnet-sense-index): {exc}")
    wn = default_words().wordnet
    if wn is None:
        pytest.skip("WordNet is installed but nltk could not read it")
    return wn


def test_lexnames_file_has_the_45_lexicographer_files():
    lines = wordnet_source.lexnames_text().splitlines()
    assert len(lines) == 45
    assert lines[0] == "00\tadj.all\t3"
    assert lines[6] == "06\tnoun.artifact\t1"
    assert lines[29] == "29\tverb.body\t2"
    assert lines[44] == "44\tadj.ppl\t3"


def test_an_explicit_folder_without_wordnet_is_refused_with_what_it_lacks(tmp_path):
    with pytest.raises(wordnet_source.WordNetError, match="expected a WordNet 3.0 database folder.*lacks data.noun"):
        wordnet_source.locate_wordnet(tmp_path)


def test_the_environment_variable_comes_before_debian(tmp_path, monkeypatch):
    monkeypatch.setenv("ASSISTANT_WORDNET", str(tmp_path))
    with pytest.raises(wordnet_source.WordNetError, match=str(tmp_path)):
        wordnet_source.locate_wordnet()


def test_missing_wordnet_logs_one_line_and_answers_dont_know(tmp_path, monkeypatch, caplog):
    from dialogue.grounding.similarity import Similarity
    from perception.language.lexicon import hypernym_covers
    from perception.language.parser import parse

    monkeypatch.setenv("ASSISTANT_WORDNET", str(tmp_path / "nowhere"))
    words = Words.load()
    with caplog.at_level(logging.WARNING, logger="perception.language.wordnet"):
        assert words.wordnet is None and words.wordnet is None      # looked for once
        sim = Similarity(use_embeddings=False, words=words)
        assert sim.wordnet() is None and sim.closeness("cup", "mug") == 0.0
        assert not sim.name("armchair", ("chair",)).ok and sim.name("couch", ("sofa",)).ok   # the lexicon still knows
        assert hypernym_covers("dog", "hot dog", words.wordnet)     # no WordNet to say a hot dog is no dog
        assert parse("the umprella on the left", words).target_node().name == "umprella"   # no spelling repair
    lines = [r for r in caplog.records if r.name == "perception.language.wordnet"]
    assert len(lines) == 1 and "WordNet unavailable" in lines[0].getMessage()


def test_words_read_wordnet_in_the_background_and_readers_wait_for_it(monkeypatch):
    need_wordnet()
    calls = []

    def slow(path=None):
        import time
        time.sleep(0.2)
        calls.append(path)
        return default_words().wordnet
    monkeypatch.setattr(wordnet, "load_or_none", slow)
    words = Words.load("/somewhere")
    words.preload()
    assert words.wordnet is default_words().wordnet and calls == ["/somewhere"]
    words.preload()                                                # nothing left to read
    assert calls == ["/somewhere"]
    assert Words(None).wordnet is None and Words(default_words().wordnet).wordnet is default_words().wordnet


def test_kinds_synonyms_and_plurals():
    wn = need_wordnet()
    for kind, general in (("armchair", "chair"), ("recliner", "chair"), ("rocking chair", "chair"),
                          ("lawn chair", "chair"), ("urn", "vase"), ("tumbler", "glass"), ("man", "person"),
                          ("tree", "plant"), ("alarm clock", "clock"), ("remote", "device")):
        assert wn.is_kind_of(kind, general), (kind, general)
    for a, b in (("chair", "armchair"), ("cup", "sofa"), ("vase", "urn"), ("chair", "chair")):
        assert not wn.is_kind_of(a, b), (a, b)
    assert "couch" in wn.synonyms("sofa")
    assert "remote control" in wn.synonyms("remote")
    assert wn.noun_lemma("REMOTES".lower()) == "remote"
    assert wn.noun_lemma("mice") == "mouse"
    assert wn.noun_lemma("lawn chairs") == "lawn chair"
    assert wn.noun_lemma("lavendar") is None


def test_closeness_orders_near_kinds_before_far_ones():
    wn = need_wordnet()
    assert wn.closeness("cup", "cup") == 1.0
    assert wn.closeness("urn", "vase") > wn.closeness("urn", "sofa")
    assert wn.closeness("armchair", "sofa") > wn.closeness("armchair", "banana")
    assert wn.closeness("blorft", "cup") == 0.0


def test_wholes_come_from_part_holonyms_and_body_parts_and_clothing_are_a_persons():
    wn = need_wordnet()
    assert "table" in wn.wholes("tabletop")
    assert "clock" in wn.wholes("clock face")
    assert "car" in wn.wholes("car window")
    assert "arm" in wn.wholes("hand") and "person" in wn.wholes("hand")
    for worn in ("sweater", "jeans", "hat"):
        assert "person" in wn.wholes(worn), worn
    assert wn.wholes("cup") == () and wn.wholes("blorft") == ()
    assert "tabletop" not in wn.wholes("tabletop")


def test_a_part_is_found_in_any_of_its_senses_and_of_the_wholes_kinds():
    wn = need_wordnet()
    assert wn.is_part_of("hood", "car")             # the bonnet, though "hood" is usually a hoodlum
    assert wn.is_part_of("wheel", "bicycle")        # a part of a wheeled vehicle, which a bicycle is
    assert wn.is_part_of("leg", "table") and wn.is_part_of("arm", "man")
    assert not wn.is_part_of("tie", "man") and not wn.is_part_of("cup", "table")
    assert not wn.is_part_of("hood", "blorft") and not wn.is_part_of("blorft", "car")


def test_young_animals_are_kinds_of_their_animal_from_the_glosses():
    wn = need_wordnet()
    for young, animal in (("lamb", "sheep"), ("foal", "horse"), ("kitten", "cat"), ("puppy", "dog")):
        assert wn.is_kind_of(young, animal), (young, animal)
    assert not wn.is_kind_of("lamb", "horse")


def test_proper_names_are_no_things_and_untagged_words_are_things_before_people():
    wn = need_wordnet()
    assert all(not wn.is_instance(i) for i in wn.senses("burger"))
    assert wn.is_kind_of("burger", "sandwich")          # the hamburger, not Warren Burger
    assert wn.is_kind_of("van", "truck")                # every untagged artifact sense of "van"
    assert {wn.lexname(i) for i in wn.senses("hot dog", dominant=True)} == {"noun.food"}
    assert "traffic light" in wn.synonyms("stoplight")  # a signal, filed under communication


def test_another_name_of_an_object_is_read_in_the_sense_of_its_own():
    wn = need_wordnet()
    assert {wn.lexname(i) for i in wn.name_senses("controller", "remote")} == {"noun.artifact"}
    assert "noun.person" not in {wn.lexname(i) for i in wn.name_senses("blade", "knife")}
    assert all(wn.is_kind_of(wn.lemmas(i)[0], "person") for i in wn.name_senses("kid", "person"))
    assert wn.name_senses("animal", "teddy bear") == ()   # no sense of "animal" fits a toy
    assert wn.name_senses("cat") == wn.senses("cat", dominant=True)


def test_the_matcher_reads_names_in_their_usual_sense():
    from dialogue.grounding.similarity import Similarity
    from perception.language.lexicon import everyday_names

    need_wordnet()
    sim = Similarity(use_embeddings=False)

    def names(cls):
        return (cls, *everyday_names(cls))
    for said, cls in (("goose", "bird"), ("lamb", "sheep"), ("flower", "potted plant"), ("stoplight", "traffic light"),
                      ("burger", "sandwich"), ("tumbler", "cup"), ("armchair", "chair"), ("catcher", "person")):
        assert sim.name(said, names(cls)).ok, (said, cls)
    for said, cls in (("person", "knife"), ("person", "remote"), ("person", "hot dog"), ("cat", "person"),
                      ("guy", "cat"), ("dog", "teddy bear"), ("sofa", "chair"), ("door", "tv"), ("giraffe", "bird"),
                      ("dog", "hot dog"), ("cup", "wine glass")):
        assert not sim.name(said, names(cls)).ok, (said, cls)


def test_parts_of_speech_tell_adjectives_and_participles_from_nouns():
    wn = need_wordnet()
    assert "n" not in wn.parts_of_speech("buttoned") and "a" in wn.parts_of_speech("buttoned")
    assert wn.parts_of_speech("computer") == "n"
    assert "n" in wn.parts_of_speech("silver") and "a" in wn.parts_of_speech("silver")


def test_imagenet_ids_map_to_lemmas():
    wn = need_wordnet()
    assert wn.lemmas_of("n04074963") == ("remote control", "remote")
    assert wn.lemmas_of(4074963) == ("remote control", "remote")
    assert "tabby" in wn.lemmas_of("n02123045")
    assert wn.lemmas_of("n99999999") == () and wn.lemmas_of("x") == ()


def test_a_second_load_reads_the_cache_without_nltk(monkeypatch):
    need_wordnet()
    root = wordnet_source.locate_wordnet()
    cached = wordnet.derived_path(root, wordnet.cache_dir())
    assert cached.is_file()
    from perception.language import wordnet_derive

    monkeypatch.setattr(wordnet_derive, "derive", lambda *a: pytest.fail("derived again although cached"))
    assert wordnet.load().is_kind_of("urn", "vase")


def test_a_damaged_cache_is_derived_again_and_written_atomically(tmp_path, monkeypatch):
    root = tmp_path / "dict"
    root.mkdir()
    for name in ("data.noun", "index.noun", "data.verb", "index.verb", "data.adj", "index.adj",
                 "data.adv", "index.adv", "noun.exc", "verb.exc", "adj.exc", "adv.exc"):
        (root / name).write_text("")
    cache = tmp_path / "cache"
    cache.mkdir()
    derived = wordnet.derived_path(root, cache)
    derived.write_text("not a table file")
    tiny = {"format": wordnet_source.FORMAT, "source": {}, "lexnames": list(wordnet_source.LEXNAMES),
            "synsets": [[1, 3, ["entity"], []], [2, 6, ["vase"], [0]], [3, 6, ["urn"], [1]]],
            "nouns": {"entity": [0], "vase": [1], "urn": [2]}, "pos": {}, "noun_exc": {}}
    calls = []
    from perception.language import wordnet_derive

    monkeypatch.setattr(wordnet_derive, "derive", lambda r, w: calls.append(r) or tiny)
    wn = wordnet.load(root, cache)
    assert calls == [root]
    assert wn.is_kind_of("urn", "vase") and not wn.is_kind_of("vase", "urn")
    from perception.language.wordnet_store import open_tables

    assert open_tables(derived, wordnet_source.FORMAT)["nouns"]["urn"] == [2]
    again = wordnet.load(root, cache)                                # read from the file this time
    assert again.is_kind_of("urn", "vase") and again.lemmas_of(3) == ("urn",) and calls == [root]
    assert [p.name for p in cache.iterdir()] == [derived.name]     # no temporary file left behind


def test_the_head_word_of_a_compound_covers_it_unless_wordnet_knows_it_as_another_thing():
    from perception.language.lexicon import hypernym_covers

    wn = need_wordnet()
    for general, specific in (("table", "coffee table"), ("cup", "coffee cup"), ("glass", "wine glass"),
                              ("light", "traffic light"), ("bat", "baseball bat"), ("table", "glass table")):
        assert hypernym_covers(general, specific, wn), (general, specific)
    assert not hypernym_covers("dog", "hot dog", wn) and not hypernym_covers("bear", "teddy bear", wn)


def test_a_misspelt_noun_is_read_as_the_one_noun_it_is_close_to():
    """One edit from five letters ("scissore": scissor and scissors are one noun, no tie), a letter
    typed twice ("skiis"), a word WordNet knows only as a proper name ("peron": Juan Peron); a
    short word or a tie between two nouns is left as it is ("cate": cat or cake, "boad": boat or road)."""
    need_wordnet()
    from perception.language.parser import parse

    def head(text):
        return parse(text).target_node().name
    assert head("the scissore that have the protector plastic on it") == "scissors"
    assert head("the skiis on the left") == "skis"
    assert head("a peron in a black shirt") == "person"
    assert head("the white cate") == "cate"
    assert head("a red boad") == "boad"
    assert head("a pile of small bunches of bananas") == "banana"     # "bunches" is no Ralph Bunche
    wn = default_words().wordnet
    assert wn.is_proper_name("peron") and not wn.is_proper_name("dell") and not wn.is_proper_name("bunches")


def test_a_name_read_in_a_sense_only_filed_with_the_own_takes_near_kinds_only():
    """A remote's "controller" is read as the mechanism (filed with the remote control, no kin of
    it): it names the remote, and a steering wheel (two links under the controls) does not; a cake's
    "pastry" still takes a pie, and a cup's "glass" a shot glass (one link)."""
    need_wordnet()
    from dialogue.grounding.similarity import Similarity
    from perception.language.lexicon import everyday_names

    sim = Similarity(use_embeddings=False)

    def names(c):
        return (c, *everyday_names(c))
    assert sim.name("controller", names("remote")).ok
    assert not sim.name("wheel", names("remote")).ok
    assert not sim.name("steering wheel", names("remote")).ok
    assert sim.name("pie", names("cake")).ok
    assert sim.name("shot glass", names("cup")).ok


@pytest.mark.parametrize("text, name", [
    ("husky with lighter coloring", "husky"),                   # a -y word WordNet knows as a noun
    ("a red and taupe patterned chair by the fireplace", "chair"),   # "taupe" also an adjective
    ("middle set of skis", "skis"),
    ("the left set of skis", "skis"),
    ("the dirty one on the left", "one"),
])
def test_heads_the_words_around_them_hid(text, name):
    need_wordnet()
    from perception.language.parser import parse

    assert parse(text).target_node().name == name


@pytest.mark.parametrize("text, words", [
    ("sandwich inthe front", ["sandwich", "in", "the", "front"]),
    ("ablue mini van", ["a", "blue", "mini", "van"]),
    ("a personholding a kite", ["a", "person", "holding", "a", "kite"]),
    ("frogs hopping fromit", ["frogs", "hopping", "from", "it"]),
    ("the cup infront of the lamp", ["the", "cup", "in", "front", "of", "the", "lamp"]),
    ("she sees herself", ["she", "sees", "herself"]),        # a reflexive pronoun stays
    ("a red honda", ["a", "red", "honda"]),                  # no article after a word
    ("the white cate", ["the", "white", "cate"]),
    ("a firetruck", ["a", "firetruck"]),                     # a run-together name, split later
])
def test_two_words_typed_without_a_space_are_two_words(text, words):
    need_wordnet()
    from perception.language.tagger import split_words

    assert split_words(text, default_words()) == words


def test_a_form_of_a_verb_is_no_misspelt_noun():
    # "follows" is not "fellow" (a person): the van follows, and is the head
    need_wordnet()
    from perception.language.parser import parse

    assert parse("a white commercial van follows right behind an orange sedan").target_node().name == "van"


@pytest.mark.parametrize("text, name, kind, rank", [
    ("the second to the left sheep", "sheep", "leftmost", 2),      # the side before the noun
    ("the third from left elephant", "elephant", "leftmost", 3),
    ("the seond from the right zebra", "zebra", "rightmost", 2),   # a misspelt ordinal
    ("left hand white surfboard", "surfboard", "leftmost", 1),     # "left hand": the left-hand one
])
def test_an_ordinal_or_side_before_the_noun(text, name, kind, rank):
    need_wordnet()
    from perception.language.parser import parse

    g = parse(text)
    assert g.target_node().name == name
    assert [(p.kind, p.rank) for p in g.positionals] == [(kind, rank)]


@pytest.mark.parametrize("text, name", [
    ("the back half of the sandwich", "sandwich"),        # "back" before an adjective is one
    ("a dapple grey horse", "horse"),                     # a noun naming no thing shades the colour
    ("a girl gray dress", "girl"),                        # a girl is a thing: kept as the head
    ("the left hand of the man", "hand"),                 # a hand of a whole stays the hand
])
def test_words_before_an_adjective_or_colour(text, name):
    need_wordnet()
    from perception.language.parser import parse

    assert parse(text).target_node().name == name


@pytest.mark.parametrize("text, words", [
    ("an upside - down wine glass", ["an", "upside-down", "wine", "glass"]),
    ("a dressed - up girl", ["a", "dressed-up", "girl"]),
    ("the far right cup", ["the", "far", "right", "cup"]),        # positional words keep their reading
    ("one person", ["one", "person"]),
    ("a man with a tie on", ["a", "man", "with", "a", "tie", "on"]),
    ("a light blue cup", ["a", "light", "blue", "cup"]),           # colours keep their reading
])
def test_words_wordnet_hyphenates_as_an_adjective_are_one(text, words):
    need_wordnet()
    from perception.language.tagger import split_words

    assert split_words(text, default_words()) == words


def test_one_detector_class_never_names_another_as_a_kind():
    """The detector's classes exclude each other: "vase" is no bottle though a vase is a kind of jar
    (a bottle's other name), nor "sandwich" a hot dog though WordNet files it under sandwiches; a
    word that is no class still names the class it is a kind of ("urn" for a vase)."""
    need_wordnet()
    from dialogue.grounding.similarity import Similarity
    from perception.language.lexicon import everyday_names

    sim = Similarity(use_embeddings=False)

    def names(c):
        return (c, *everyday_names(c))
    assert not sim.name("vase", names("bottle")).ok
    assert not sim.name("sandwich", names("hot dog")).ok
    assert sim.name("vase", names("vase")).how == "exact"
    assert sim.name("urn", names("vase")).ok
    assert sim.name("jar", names("bottle")).ok
