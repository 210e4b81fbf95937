"""The tagger's second pass: each word's tag from the words around it, as a table of named rules
(:data:`RULES`, each declared with :func:`rule` over its function). The first pass
(:mod:`perception.language.tagger`) tags each word alone and leaves open what only the context
decides (kinds THAT, ONE, SIDE, ING, ED, VERBS, VERBC) or may overturn (a NOUN or ADJ).
:func:`in_context` reads the tokens left to right; for each it tries the rules for its kind in
the order they are declared, and the first that applies gives the tag
(the first pass's tag stays when none does). A rule sees the tags already given before the word
and the first pass's tags after it.

Every rule names the kind of English it reads; tests/test_tagger.py has a sentence for each.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from perception.language.lexicon import canonical_colour
from perception.language.tokens import Tok
from perception.language.word_lists import ADJECTIVES, COMPOUND_PARTICIPLES, NOUNY_ADJECTIVES, PLAIN_HARD_VERBS
from perception.language.wordnet_tables import WordNet

__all__ = ["Rule", "RULES", "rule", "in_context", "is_plural"]

NP_INSIDE = frozenset({"DET", "ADJ", "NUM", "ORD", "POSW", "POSS"})
_NOUNISH = frozenset({"NOUN", "ADJ", "ONE", "POSW", "ING", "ED", "VERBC", "SIDE", "ORD"})
_PARTICIPLES = frozenset({"ING", "ED", "VERBS"})
DROP = ""       # a rule's answer: the word goes (it is part of the word before it)


def is_plural(w: str) -> bool:
    """A plural noun or pronoun ("people", "they", "cups"; not "glass")."""
    return w in ("people", "men", "women", "children", "they") or (w.endswith("s") and not w.endswith("ss"))


@dataclass(frozen=True)
class At:
    """One first-pass token ``raw[i]`` in context: ``out`` holds the tags given before it."""

    raw: list[Tok]
    out: list[Tok]
    i: int
    wn: WordNet | None

    @property
    def t(self) -> Tok:
        return self.raw[self.i]

    @property
    def prev(self) -> str:
        return self.out[-1].kind if self.out else ""

    @property
    def nxt(self) -> str:
        return self.raw[self.i + 1].kind if self.i + 1 < len(self.raw) else ""

    def after_next(self, kinds) -> bool:
        """The tag two words on is one of ``kinds``."""
        return self.i + 2 < len(self.raw) and self.raw[self.i + 2].kind in kinds

    def second_prev(self, kinds, missing: bool) -> bool:
        """The tag two words back is one of ``kinds`` (``missing`` when there is none)."""
        return self.out[-2].kind in kinds if len(self.out) > 1 else missing

    @property
    def inside(self) -> bool:
        """Inside a noun phrase: at the start, after a determiner, adjective, number, ordinal,
        positional or possessive; also after "ADJ and" and after an adverb there."""
        prev = self.prev
        return prev in NP_INSIDE or prev == "" or (prev == "CONJ" and self.second_prev(("ADJ",), False)) \
            or (prev == "ADV" and self.second_prev(NP_INSIDE, True))


@dataclass(frozen=True)
class Rule:
    """A named context rule for first-pass tags ``kinds``: ``tag`` gives the word's tag, or None
    when the rule does not apply; ``prev_becomes`` re-tags the word before when it does."""

    name: str
    kinds: frozenset[str]
    tag: Callable[[At], str | None]
    prev_becomes: str = ""


_REGISTERED: list[Rule] = []


def rule(kinds: str, name: str, prev_becomes: str = ""):
    """Declares the function below as the context rule ``name`` for the first-pass tags ``kinds``
    (space separated); rules are tried in the order they are declared."""
    def declare(tag: Callable[[At], str | None]) -> Callable[[At], str | None]:
        _REGISTERED.append(Rule(name, frozenset(kinds.split()), tag, prev_becomes))
        return tag
    return declare


# --- "that", "one" and side words ------------------------------------------------------------------
@rule("THAT", "relative or demonstrative")
def _relative_or_demonstrative(a: At) -> str:
    """After a noun or pronoun "that"/"which" opens a relative clause ("the box which holds the
    pens"); elsewhere "that" points ("that lamp"), and "which" before a noun-like word too."""
    if a.prev in ("NOUN", "ONE", "PRON"):
        return "REL"
    return "DET" if a.t.text == "that" or a.nxt in _NOUNISH else "REL"


@rule("ONE", "one as number or noun")
def _one_as_number_or_noun(a: At) -> str:
    """"one" counts before a noun, adjective or participle ("one wooden spoon"), except after an
    adjective or positional ("the small one"): there it stands for the noun."""
    return "NUM" if a.nxt in ("NOUN", "ADJ", "ING", "ED") and a.prev not in ("ADJ", "POSW") else "NOUN"


@rule("SIDE", "side word")
def _side_word(a: At) -> str:
    """A side word (left, right, top, middle, ...) before a noun-like word is a positional ("the
    top bunk"); after a noun "left" is the verb ("the guest left early"), "right" an adverb
    ("the pen right under the lamp"), another side word a noun, as is one that ends its phrase
    ("the top of the fridge")."""
    text = a.t.text
    if a.prev in ("NOUN", "PRON") or (text not in ("left", "right") and a.nxt not in _NOUNISH):
        if text == "left" and a.prev in ("NOUN", "PRON"):
            return "VERB"
        return "ADV" if text == "right" else "NOUN"
    return "POSW"


# --- participles (-ing, -ed, -s forms and the verb lists) -------------------------------------------
@rule("ING ED VERBS", "participle before its noun")
def _participle_before_noun(a: At) -> str | None:
    """A participle inside a noun phrase before its noun describes it ("a sleeping puppy", "the
    carved wooden box", "a neatly folded, rather worn towel")."""
    if a.inside and (a.nxt in ("NOUN", "ADJ", "ONE", "ING", "VERBC") or (a.nxt == "ADV" and a.after_next(("ADJ",)))):
        return "ADJ"
    return None


@rule("ING ED VERBS", "participle after a preposition")
def _participle_after_preposition(a: At) -> str | None:
    """A participle (not an -s form) right after a preposition, before a noun, describes that
    noun ("a jar of pickled onions", "soup with melting cheese")."""
    if a.prev == "PREP" and len(a.out) > 1 and a.nxt in ("NOUN", "ADJ") and a.t.kind != "VERBS":
        return "ADJ"
    return None


@rule("ING ED VERBS", "compound adjective")
def _compound_adjective(a: At) -> str | None:
    """A noun or adjective and a listed participle before a noun make one adjective ("a bone
    shaped biscuit", "a kite shaped sign")."""
    if a.prev in ("NOUN", "ADJ") and a.nxt == "NOUN" and a.t.text in COMPOUND_PARTICIPLES and a.t.kind != "VERBS" \
            and a.second_prev(("DET", "ADJ", "NUM"), True):
        return "ADJ"
    return None


@rule("ING ED VERBS", "compound noun ending in a verb form")
def _compound_noun_ending_in_a_verb(a: At) -> str | None:
    """A plain verb form after one singular noun, ending the phrase, ends a compound noun ("the
    music stand by the piano", "a coat hang")."""
    if a.prev == "NOUN" and a.t.text in PLAIN_HARD_VERBS and a.nxt in ("PREP", "POS", "") \
            and not is_plural(a.out[-1].text) and a.second_prev(("DET", "ADJ", "NUM"), True):
        return "NOUN"
    return None


@rule("ING ED VERBS", "noun-like adjective heads a participle clause", prev_becomes="NOUN")
def _noun_like_adjective_heads_a_clause(a: At) -> str | None:
    """A word that is an adjective or a noun ("female", "adult"; not a colour) before a
    participle that goes on to a determiner, preposition, pronoun or the end is the noun the
    participle tells about ("an adult holding the leash"): it becomes the noun, this the verb."""
    prev = a.out[-1].text if a.out else ""
    if a.prev == "ADJ" and prev in NOUNY_ADJECTIVES and not canonical_colour(prev) \
            and a.nxt in ("DET", "PREP", "ADV", "PRON", "NUM", "ME", ""):
        return "VERB"
    return None


@rule("ING ED VERBS", "colour food heads a participle clause", prev_becomes="NOUN")
def _colour_food_heads_a_clause(a: At) -> str | None:
    """A colour word whose usual thing is a food, after a determiner, before a participle that
    goes on to a preposition or determiner is that food ("the lime resting on the glass"): it
    becomes the noun, this the verb."""
    if a.prev == "ADJ" and a.nxt in ("PREP", "DET", "POS") and a.second_prev(("DET",), True) \
            and a.t.kind != "VERBS" and _colour_food(a.out[-1].text, a.wn):
        return "VERB"
    return None


@rule("ING ED VERBS", "participle as a noun")
def _participle_as_noun(a: At) -> str | None:
    """A participle after a determiner, adjective or possessive, or after a positional before
    "of", names a thing ("the old shelving", "the middle setting of the dial")."""
    before_of = a.prev == "POSW" and a.i + 1 < len(a.raw) and a.raw[a.i + 1].text == "of"
    if (a.prev in ("DET", "ADJ", "POSS") or before_of) and a.t.kind != "VERBS":
        return "NOUN"
    return None


@rule("ING ED VERBS", "participle as a verb")
def _participle_as_verb(a: At) -> str:
    """Any other participle or -s form is a verb ("the dog sleeping on the rug", "a cat sits there")."""
    return "VERB"


@rule("VERBC", "plain verb form")
def _plain_verb(a: At) -> str:
    """A plain verb form ("look", "stand") is a verb after a plural subject or a relative word,
    before what a verb takes ("the kids play in the yard", "boys who fly kites"); else a noun
    ("a long look", "the cake stand")."""
    p = a.out[-1].text if a.out else ""
    if a.prev in ("NOUN", "PRON", "REL", "AUX", "CONJ") and (is_plural(p) or a.prev == "REL") \
            and a.nxt in ("DET", "PREP", "NOUN", "ADJ", "NUM", "PRON", "ME", ""):
        return "VERB"
    return "NOUN"


# --- superlatives of distance, nouns and adjectives -----------------------------------------------
@rule("POSW", "superlative of distance takes a reference")
def _superlative_of_distance_takes_a_reference(a: At) -> str | None:
    """"nearest"/"farthest" after a noun takes the next phrase as its reference ("the chair
    nearest the window")."""
    return "REF" if a.t.extra in ("closest", "farthest") and a.prev in ("NOUN", "PRON") else None


@rule("NOUN", "left-hand side word")
def _left_hand_side_word(a: At) -> str | None:
    """"hand"/"handed" after "left"/"right" before a noun makes the side word one adjective ("the
    left hand drawer", "a right handed glove"): the word goes."""
    if a.t.text in ("hand", "handed") and a.prev == "POSW" and a.out[-1].text in ("left", "right") \
            and a.nxt in ("NOUN", "ADJ", "ED", "ING"):
        return DROP
    return None


@rule("NOUN", "noun-like adjective before an adjective")
def _noun_like_adjective_before_adjective(a: At) -> str | None:
    """A noun-like adjective (a material, "back", "light") opening a phrase, before an adjective
    and then a preposition or noun, describes ("the glass small bowl", "the metal round table by
    the door", "the back half of the loaf")."""
    if a.t.text in NOUNY_ADJECTIVES and a.prev in ("DET", "") and a.nxt == "ADJ" and a.after_next(("PREP", "NOUN")):
        return "ADJ"
    return None


@rule("NOUN", "coordinated attribute")
def _coordinated_attribute(a: At) -> str | None:
    """After "ADJ and", a noun WordNet also knows as an adjective, before a noun-like word, is
    the second attribute ("a pink and coral striped dress")."""
    if a.prev == "CONJ" and a.second_prev(("ADJ",), False) and a.nxt in ("NOUN", "ADJ", "ED", "ING") \
            and _also_adjective(a.t.text, a.wn):
        return "ADJ"
    return None


@rule("NOUN", "verb between two phrases")
def _verb_between_phrases(a: At) -> str | None:
    """An -s word no list knows between a singular noun and a determiner is the verb ("a girl
    chases the kitten")."""
    text = a.t.text
    if a.prev == "NOUN" and a.nxt == "DET" and text.endswith("s") and not text.endswith("ss") \
            and not is_plural(a.out[-1].text):
        return "VERB"
    return None


@rule("ADJ", "suffix adjective as the head noun")
def _suffix_adjective_as_head_noun(a: At) -> str | None:
    """A word read as an adjective by its suffix alone (-y, -ish, ...) that WordNet knows as a
    noun, ending its phrase, is the noun ("the dinghy on the shore", "a radish on the plate")."""
    t = a.t.text
    if a.prev in ("", "DET") and a.nxt in ("PREP", "POS", "") and t not in ADJECTIVES \
            and not canonical_colour(t) and a.wn is not None and a.wn.is_noun(t):
        return "NOUN"
    return None


@rule("ADJ", "noun-like adjective as the head")
def _noun_like_adjective_as_head(a: At) -> str | None:
    """A noun-like adjective ("orange", "glass", "adult") not followed by what it could describe
    is the head noun ("the orange in the bowl", "a glass on the left"), except as the second of
    two attributes ("red and orange")."""
    if a.t.text in NOUNY_ADJECTIVES and not (a.prev == "CONJ" and a.second_prev(("ADJ",), False)) \
            and a.nxt not in ("NOUN", "ADJ", "ONE", "ING", "ED", "VERBC", "CONJ", "SIDE") \
            and not (a.nxt == "NUM" and a.after_next(("NOUN", "ADJ"))):
        return "NOUN"
    return None


def _also_adjective(w: str, wn: WordNet | None) -> bool:
    """A noun WordNet also lists as an adjective ("taupe")."""
    return wn is not None and "a" in wn.parts_of_speech(w)


def _colour_food(w: str, wn: WordNet | None) -> bool:
    """A colour word whose usual thing is a food ("orange", "lemon", "lime", "olive")."""
    return wn is not None and bool(canonical_colour(w)) and any(
        wn.lexname(i) == "noun.food" for i in wn.senses(w, dominant=True))


RULES: tuple[Rule, ...] = tuple(_REGISTERED)   # in the order of this module


def in_context(raw: list[Tok], wn: WordNet | None, rules: tuple[Rule, ...] = RULES) -> list[Tok]:
    """The first pass's tokens ``raw`` with their tags in context (see the module docstring)."""
    out: list[Tok] = []
    for i, t in enumerate(raw):
        at = At(raw, out, i, wn)
        k = t.kind
        for rule in rules:
            if t.kind in rule.kinds:
                given = rule.tag(at)
                if given is not None:
                    k = given
                    if rule.prev_becomes:
                        out[-1] = Tok(rule.prev_becomes, out[-1].text)
                    break
        if k == DROP:
            continue
        out.append(Tok(k, t.text, t.extra, t.rank))
    return out
