"""Every reply form the assistant understands, with the real parser."""
from __future__ import annotations

import pytest

from dialogue.reply_forms import reply_form, says_nothing
from perception.language.vocabulary import normalise_utterance
from perception.language.parser import parse


HOMOPHONES = {"won", "to", "too", "tree", "for"}


def kind(text, question="choice", n=3, spoken=None):
    spoken = text in HOMOPHONES if spoken is None else spoken  # recogniser homophones: spoken replies only
    r = reply_form(text, question, n, parse, spoken=spoken)
    return r.kind, r.index


@pytest.mark.parametrize("text", ["yes", "Yeah", "yep", "sure", "correct", "that's it", "Yes, that's right.", "yup",
                                  "ok", "exactly", "that one"])
def test_yes_forms(text):
    assert kind(text, "validation", 1) == ("yes", None)


@pytest.mark.parametrize("text", ["no", "nope", "not that one", "wrong", "No.", "nah", "incorrect"])
def test_no_forms(text):
    assert kind(text, "validation", 1)[0] == "no"


@pytest.mark.parametrize("text, index", [
    ("first", 0), ("the first one", 0), ("the second one", 1), ("Second.", 1), ("third", 2), ("the last one", 2),
    ("last", 2), ("the middle one", 1), ("two", 1), ("number two", 1), ("2", 1), ("2.", 1), ("option 3", 2),
    ("one", 0), ("number one", 0), ("won", 0), ("to", 1), ("too", 1), ("for", None), ("three", 2), ("tree", 2),
    ("the 2nd", 1), ("uh the second one please", 1),
])
def test_ordinals_and_numbers_in_a_choice(text, index):
    if index is None:  # "for" means four: out of range with three options
        assert kind(text)[0] != "choice"
    else:
        assert kind(text) == ("choice", index)


def test_four_homophone_with_four_options():
    assert kind("for", n=4) == ("choice", 3)
    assert kind("for", n=4, spoken=False)[0] != "choice"  # typed "for" is no number
    assert kind("tree", spoken=False)[0] == "describe"      # typed "the tree" may be a tree
    assert kind("number four", n=4) == ("choice", 3)


def test_homophones_only_count_in_a_choice_context():
    assert kind("to", "validation", 1)[0] != "choice"


@pytest.mark.parametrize("text", ["none of them", "neither", "None.", "none of those", "no", "neither of them"])
def test_none_of_them(text):
    assert kind(text)[0] == "none"


@pytest.mark.parametrize("text", ["repeat", "say that again", "Pardon?", "what", "can you repeat that"])
def test_repeat(text):
    assert kind(text)[0] == "repeat"


@pytest.mark.parametrize("text", ["cancel", "stop", "never mind", "forget it", "Stop."])
def test_cancel(text):
    assert kind(text)[0] == "cancel"


@pytest.mark.parametrize("text, name", [("the one on the sofa", "one"), ("the red one", "one"),
                                        ("on the sofa", "one"), ("the left one", "one"), ("the mug", "mug"),
                                        ("the cup next to the laptop", "cup")])
def test_descriptions(text, name):
    r = reply_form(text, "choice", 3, parse)
    assert r.kind == "describe" and r.graph is not None and r.graph.target_node().name == name


@pytest.mark.parametrize("text", ["grab the laptop", "bring me the remote", "can you give me the book", "where is the lamp"])
def test_new_command_instead_of_an_answer(text):
    assert kind(text)[0] == "new_command"


def test_yes_or_no_with_a_description():
    r = reply_form("no, the red one", "validation", 1, parse)
    assert r.kind == "no" and r.graph is not None and r.graph.target_node().attributes == ("red",)
    assert kind("yes the second one") == ("choice", 1)


@pytest.mark.parametrize("text", ["", "   ", "the", "?!?", "um", "the one"])
def test_not_understood(text):
    assert kind(text)[0] in ("unknown", "empty")


def test_normalise_utterance():
    assert normalise_utterance("Two.") == "two"
    assert normalise_utterance("  The SECOND one!! ") == "the second one"


@pytest.mark.parametrize("text, n, index", [
    ("two two", 3, 1), ("Three, three.", 3, 2), ("one one", 3, 0), ("second, second", 3, 1),
    ("the third one, the third one", 3, 2), ("four four", 4, 3), ("last last", 3, 2), ("two two two", 4, 1)])
def test_one_pick_said_again_is_that_pick(text, n, index):
    assert kind(text, n=n, spoken=True) == ("choice", index)


@pytest.mark.parametrize("text, n", [("four four", 3), ("the first one the third one", 3), ("two three", 3),
                                     ("first, no, third", 3), ("two two two two", 3)])
def test_two_picks_or_one_out_of_range_are_no_choice(text, n):
    assert kind(text, n=n, spoken=True)[0] != "choice"


def test_a_self_contradicting_answer_is_asked_again():
    assert kind("yes not that", "validation", 1)[0] == "unknown"
    assert kind("no nope", "validation", 1)[0] == "no"
    assert kind("yes yes", "validation", 1)[0] == "yes"


@pytest.mark.parametrize("text, index", [("the first cup", 0), ("the second cup", 1), ("the third mug", 2)])
def test_an_ordinal_with_the_options_noun_is_option_order(text, index):
    r = reply_form(text, "choice", 3, parse, option_nouns=frozenset({"cup", "mug"}))
    assert (r.kind, r.index) == ("choice", index)


@pytest.mark.parametrize("text, expected", [("I want the second one", ("choice", 1)), ("take the red one", ("describe", None)),
                                            ("bring me the first one", ("choice", 0)), ("grab the laptop", ("new_command", None))])
def test_a_command_verb_before_an_answer(text, expected):
    r = reply_form(text, "choice", 3, parse)
    assert (r.kind, r.index if r.kind == "choice" else None) == expected


def test_negation_and_alternatives():
    r = reply_form("not the green one", "choice", 3, parse)
    assert r.kind == "exclude" and r.graph is not None
    assert reply_form("not the first one", "choice", 3, parse).kind == "exclude"
    assert reply_form("not the red one", "validation", 1, parse).kind == "no"
    assert kind("the first or the second")[0] == "unknown"


def test_unicode_is_folded():
    from perception.language.vocabulary import normalise_utterance

    assert normalise_utterance("the cüp ☕") == "the cup"
    assert normalise_utterance("ｔｈｅ ｓｅｃｏｎｄ") == "the second"


# --- the one understanding step: typed readings against the open question and the scene -------
CUPS = ("the green cup on the table", "the white cup next to the laptop", "the red cup on the sofa")


def _understand(text, question, demo, sim, parse_fn=parse):
    """Read as the engine reads: understood, then a description placed among the options by the policy."""
    from dialogue.options import DialogueOptions, make_policy
    from dialogue.understanding import placed, understand

    reading = understand(text, question, demo, parse=parse_fn, sim=sim)
    if reading.kind == "description":
        fits = make_policy(DialogueOptions()).describe_among(reading.graph, list(reading.among), demo, sim)
        reading = placed(reading, question, fits)
    return reading


def test_reading_an_answer_is_pure_the_policy_places_a_description(demo, sim):
    """ "the red one" is read as a description to place among the offered cups; where the policy
    places it decides the reading (one cup: that choice; none: not understood)."""
    from dialogue.understanding import placed, understand

    question = _choice()
    reading = understand("the red one", question, demo, parse=parse, sim=sim)
    assert reading.kind == "description" and reading.among == (4, 5, 6) and reading.picked == ()
    assert (placed(reading, question, [6]).kind, placed(reading, question, [6]).picked) == ("choice", (6,))
    assert placed(reading, question, []).kind == "not_understood"
    excluded = understand("not the green one", question, demo, parse=parse, sim=sim)
    assert excluded.kind == "description"
    assert (placed(excluded, question, [4]).kind, placed(excluded, question, [4]).picked) == ("exclude", (5, 6))


def _choice():
    from dialogue.asking import Option
    from dialogue.policy import Move

    return Move("choice", "Do you mean ...?", options=tuple(Option(i, t) for i, t in zip((4, 5, 6), CUPS)))


@pytest.mark.parametrize("text, kind, picked", [
    ("the second one", "choice", (5,)), ("the red one", "choice", (6,)), ("the one next to the laptop", "choice", (5,)),
    ("none of them", "none", ()), ("not the green one", "exclude", (5, 6)), ("grab the laptop", "command", ()),
    ("repeat", "repeat", ()), ("cancel", "cancel", ()), ("quit", "quit", ()), ("the cup", "not_understood", ()),
    ("", "empty", ())])
def test_understand_reads_an_answer_to_a_choice(demo, sim, text, kind, picked):
    r = _understand(text, _choice(), demo, sim)
    assert (r.kind, r.picked) == (kind, picked)


def test_understand_reads_a_validation_and_a_correction(demo, sim):
    from dialogue.asking import Option
    from dialogue.policy import Move

    question = Move("validate", "Do you mean the green cup on the table?", 4, (Option(4, CUPS[0]),))
    assert (_understand("yes", question, demo, sim).kind, _understand("yes", question, demo, sim).picked) == ("yes", (4,))
    assert _understand("no", question, demo, sim).kind == "no"
    r = _understand("no, the red one", question, demo, sim)
    assert r.kind == "correction" and r.graph.target_node().attributes == ("red",)


def test_understand_with_no_question_open_parses_a_command_once(demo, sim):
    calls = []

    def counting(text):
        calls.append(text)
        return parse(text)

    r = _understand("grab the laptop", None, demo, sim, counting)
    assert r.kind == "command" and r.graph.target_node().name == "laptop" and calls.count("grab the laptop") == 1
    assert _understand("yes", None, demo, sim).kind == "stray_answer"
    assert _understand("the one on the left", None, demo, sim).kind == "stray_answer"
    r = _understand("grab the laptop", _choice(), demo, sim, counting)
    assert r.kind == "command" and calls.count("grab the laptop") == 2  # once more: one per utterance


@pytest.mark.parametrize("noun, said", [
    ("unicorn", "a unicorn"), ("apple", "an apple"), ("umbrella", "an umbrella"), ("hour glass", "an hour glass"),
    ("European plug", "a European plug"), ("cup", "a cup"), ("one-way sign", "a one-way sign"),
    ("someone", "anyone"), ("something", "anything"),
])
def test_the_article_follows_the_sound(noun, said):
    from perception.language.vocabulary import with_article
    assert with_article(noun) == said


def test_a_missing_unicorn_is_a_unicorn():
    from assistant.paths import demo_scene_path
    from dialogue.asking import not_found_message
    from perception.loaders import load_scene
    scene = load_scene(demo_scene_path())
    assert not_found_message("unicorn", scene).startswith("I can't see a unicorn.")


# --- replies that say nothing (a spoken answer's misheard reading is then no evidence) ------------
@pytest.mark.parametrize("text", ["today", "thank you", "mm", "please", "so", "uh", "see me", "the thing",
                                  "hmm", "goodness me"])
def test_a_lone_filler_or_misheard_word_says_nothing(text):
    assert says_nothing(reply_form(text, "choice", 3, parse, spoken=True)), text


@pytest.mark.parametrize("text", [
    "four", "for", "fourth", "the fourth one", "number five", "seven",     # a number the question does not offer
    "both", "all of them", "the last one",                                 # a count or a place
    "no", "yes", "okay", "what", "sorry", "cancel",                        # a reply kind
    "the blue one", "the big one", "the cup", "the laptop", "the one on the left", "a mug",  # a description
    "first or second", "yes not that",
])
def test_an_answer_of_any_kind_says_something(text):
    assert not says_nothing(reply_form(text, "choice", 3, parse, spoken=True)), text
