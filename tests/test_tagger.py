"""The tagger's context rules (perception.language.tag_context), each on a sentence of our own:
the rule gives the word its tag, and without the rule the word would be tagged otherwise."""
from __future__ import annotations

import pytest

from perception.language.tag_context import RULES
from perception.language.tagger import split_words, strip_command, tag
from perception.language.words import default_words

# (rule, sentence, word, its tag); "-" for a word the rule folds into the word before it
CASES = [
    ("relative or demonstrative", "the box which holds the pens", "which", "REL"),
    ("relative or demonstrative", "that lamp by the door", "that", "DET"),
    ("one as number or noun", "one wooden spoon", "one", "NUM"),
    ("one as number or noun", "the small one", "one", "NOUN"),
    ("side word", "the top cupboard", "top", "POSW"),
    ("side word", "the guest left early", "left", "VERB"),
    ("side word", "the pen right under the lamp", "right", "ADV"),
    ("side word", "the top of the fridge", "top", "NOUN"),
    ("participle before its noun", "a sleeping puppy", "sleeping", "ADJ"),
    ("participle after a preposition", "a jar of pickled onions", "pickled", "ADJ"),
    ("compound adjective", "a bone shaped biscuit", "shaped", "ADJ"),
    ("compound noun ending in a verb form", "the music stand by the piano", "stand", "NOUN"),
    ("noun-like adjective heads a participle clause", "an adult holding the leash", "adult", "NOUN"),
    ("colour food heads a participle clause", "the lime resting on the glass", "lime", "NOUN"),
    ("participle as a noun", "the old shelving", "shelving", "NOUN"),
    ("participle as a verb", "the dog sleeping on the rug", "sleeping", "VERB"),
    ("plain verb form", "the kids play in the yard", "play", "VERB"),
    ("plain verb form", "a long look", "look", "NOUN"),
    ("superlative of distance takes a reference", "the chair nearest the window", "nearest", "REF"),
    ("left-hand side word", "the left hand drawer", "hand", "-"),
    ("noun-like adjective before an adjective", "the glass small bowl", "glass", "ADJ"),
    ("coordinated attribute", "a pink and coral striped dress", "coral", "ADJ"),
    ("verb between two phrases", "a girl chases the kitten", "chases", "VERB"),
    ("suffix adjective as the head noun", "the dinghy on the shore", "dinghy", "NOUN"),
    ("noun-like adjective as the head", "the orange in the bowl", "orange", "NOUN"),
]


@pytest.fixture(scope="module")
def words():
    w = default_words()
    if w.wordnet is None:
        pytest.skip("needs WordNet 3.0 (apt-get install wordnet-base wordnet-sense-index)")
    return w


def tag_of(text, word, words, rules=RULES):
    toks = tag(strip_command(split_words(text, words)), words, rules)
    found = [t.kind for t in toks if t.text == word]
    return found[0] if found else "-"


def test_every_rule_has_a_case():
    assert {r.name for r in RULES} == {c[0] for c in CASES}
    assert len({r.name for r in RULES}) == len(RULES)


@pytest.mark.parametrize("rule, text, word, expected", CASES)
def test_the_rule_gives_the_tag(rule, text, word, expected, words):
    assert tag_of(text, word, words) == expected
    without = tuple(r for r in RULES if r.name != rule)
    assert tag_of(text, word, words, without) != expected, f"{rule!r} does not decide {word!r} in {text!r}"


def test_a_rule_that_re_tags_the_word_before_makes_it_the_noun(words):
    toks = tag(split_words("an adult holding the leash", words), words)
    assert [(t.kind, t.text) for t in toks[1:3]] == [("NOUN", "adult"), ("VERB", "holding")]
