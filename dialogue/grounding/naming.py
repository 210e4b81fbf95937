"""How a said noun meets an object's name beyond the lexicon: WordNet's synonyms, hypernyms and
kinds, read in each word's usual sense, with the detector's classes excluding each other and no
person taken for a thing. Pure functions over the WordNet tables; :class:`WordMatch` is the
answer every name, attribute and predicate test gives (``dialogue.grounding.similarity``)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from perception.language import lexicon

if TYPE_CHECKING:
    from perception.language.wordnet_tables import WordNet

__all__ = ["WordMatch", "NONE", "wordnet_match", "other_class", "KIND_STEPS"]


@dataclass(frozen=True)
class WordMatch:
    """How well a command word matches a scene word: ``score`` in [0, 1] and ``how`` it matched.

    ``how`` is one of exact, alias, synonym, hypernym (the word said is more general than the
    name: "chair" for an armchair), kind (more specific: "armchair" for a chair), generic,
    embedding, contradiction, unknown, none.
    """

    score: float
    how: str

    @property
    def ok(self) -> bool:
        return self.how in ("exact", "alias", "synonym", "hypernym", "kind", "generic", "embedding")


NONE = WordMatch(0.0, "none")


# "armchair" names a chair (1 hypernym link), "tree" a plant (3), not "laptop" a computer (4); a
# "giraffe" is not an object named "animal" (8). People are named by their role at any depth
# ("catcher", "mother" -> person, 6), as a detector's "person" class covers them all; so does
# every detector class its kinds ("goose" and "duck" are birds at 4 links, "flower" a plant).
KIND_STEPS = 3
_ANY_DEPTH = frozenset({"person", "people", "human"})


def _any_depth(name: str) -> bool:
    return name in _ANY_DEPTH or name in lexicon.detector_classes()


def other_class(said: str, own: str) -> bool:
    """Whether the said word names detector classes (as their class name or an everyday name) and
    the object's own name is another class: "vase" names no bottle, nor "controller" (a remote's)
    a person, nor "scooter" (a motorcycle's) a boat, whatever WordNet's other senses say."""
    if own not in lexicon.detector_classes():
        return False
    named = lexicon.classes_named(said)
    return bool(named) and own not in named


def wordnet_match(wn: "WordNet", said: str, name: str, own: str | None = None,
                  others: tuple[str, ...] = ()) -> WordMatch | None:
    """WordNet's opinion of a said noun and an object's name: a synonym ("sofa"/"couch"), the word
    said more general ("chair" for an armchair: hypernym) or a close kind of the name ("armchair"
    for a chair, "alarm clock" for a clock: kind, at most ``KIND_STEPS`` hypernym links, so that a
    scene's general names such as "animal" do not take every specific word); a multiword name is
    also tried by its head ("potted plant").

    ``own`` is the object's own name when ``name`` is another of its names: that name is read in
    the sense of the object's own ("controller" of a remote is a device, so "person" does not name
    the remote), and a name more general than the object's own ("seat" of a chair, "toy" of a teddy
    bear) takes no kinds: a sofa is a kind of seat but not the chair. ``others`` are the object's
    other names, which tell the sense of its own ("cake" with "pastry": the baked cake)."""
    lemma = wn.noun_lemma(said)
    if lemma is not None and lemma == wn.noun_lemma(name):
        return WordMatch(0.95, "synonym")        # two forms of one noun ("skis", "ski")
    if other_class(said, own or name):
        return None     # "vase" for a bottle (a vase is a kind of jar): the detector's classes exclude each other
    heads = [name] + ([name.rsplit(" ", 1)[1]] if " " in name and not wn.is_noun(name) else [])
    if " " in said and lemma is None:          # "office chair" for a chair, "lawn chairs"
        head = said.rsplit(" ", 1)[1]
        if head in heads or wn.noun_lemma(head) in {wn.noun_lemma(n) for n in heads}:
            return WordMatch(0.86, "kind")
        said = head
    usual = wn.senses(said, dominant=True)
    for n in heads:
        # each word in its usual sense: "cat" said is the animal, not the "guy" of slang
        senses = wn.name_senses(n, own, others=others)
        if own and own != n:
            if set(usual) & set(wn.name_senses(n, own, usual=False, others=others)):   # a shared synset: not a chair's "seat" for "backside"
                return WordMatch(0.93, "synonym")
        elif n in wn.synonyms(said) or said in wn.synonyms(n):
            return WordMatch(0.93, "synonym")
        if wn.is_kind_of(n, said, noun_senses=senses, other_senses=usual):
            return WordMatch(0.88, "hypernym")
        if own and own != n and wn.is_kind_of(own, n):
            continue            # "seat" of a chair: kinds of seats are not chairs
        # another name read in a sense only filed with the own name's (a remote's "controller",
        # the mechanism) takes its near kinds only ("pie" of a cake's "pastry"; not "wheel", a
        # steering wheel, two links under the controls)
        steps = 1 if own and own != n and not wn.kin_senses(senses, own, others) else (
            None if _any_depth(n) or _any_depth(name) else KIND_STEPS)
        # WordNet's file of people holds some that its hypernyms do not make persons ("driver":
        # an operator, a causal agent): for a name that is a person itself, the file decides
        filed_person = n in _ANY_DEPTH and any(wn.lexname(i) == "noun.person" for i in usual)
        if filed_person or wn.is_kind_of(said, n, max_steps=steps, other_senses=senses):
            if (n in _ANY_DEPTH or _person(wn, senses)) and _made_thing_too(wn, said):
                return None     # "the fan", "the speaker", "the pitcher": no person is taken for a thing
            return WordMatch(0.86, "kind")
    return None


def _person(wn: "WordNet", senses: tuple[int, ...]) -> bool:
    """Whether every one of the senses is a person (a kind of WordNet's person, or it)."""
    person = wn.senses("person", limit=1)
    return bool(senses) and bool(person) and all(person[0] in wn.ancestors(i) for i in senses)


def _made_thing_too(wn: "WordNet", said: str) -> bool:
    """Whether the word also names a made thing among its three first senses ("fan", "speaker",
    "pitcher", "hood"; not "driver", whose golf club comes fourth): a robot asked for one must
    not reach for a person."""
    return any(wn.lexname(i) == "noun.artifact" for i in wn.senses(said, limit=3))
