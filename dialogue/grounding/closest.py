"""The objects closest to a name the scene does not have, and how the words before a head noun
and the parts of a long description weigh on a match.

* :func:`name_closeness`: how near an object's names are to the noun said ("goat" and a sheep,
  "planter" and a potted plant, "tv cabinet" and a tv stand): WordNet's Wu-Palmer similarity
  backed by the embedding cosine, a strong cosine alone, or a modifier or a word of the said name
  that names it.
* :func:`closest_candidates`: when no object has the name, the objects to offer: those whose name
  is close, ranked by closeness and by how much of the rest of the command they fit.
* :func:`modifier_fit`: the modifiers of a node ("tv" in "the tv remote", "alarm" in "alarm
  clock") against one object: each matches an attribute or a word of a name, or nothing; they
  only ever rank, never exclude.
"""
from __future__ import annotations

from perception.language_graph import Node
from perception.scene import SceneObject

from dialogue.grounding.similarity import Similarity

__all__ = ["name_closeness", "is_close", "serves_modifier", "modifier_fit", "CLOSE_WORDNET", "CLOSE_EMBEDDING", "AGREE_EMBEDDING"]

CLOSE_WORDNET = 0.85     # Wu-Palmer: goat/sheep 0.94, dog/cat 0.86; keyboard/mirror 0.82, cup/sofa 0.67
CLOSE_EMBEDDING = 0.6    # cosine alone: planter/potted plant 0.61, lamb/sheep 0.74; purse/backpack 0.59
AGREE_EMBEDDING = 0.4    # cosine that must back a WordNet closeness: dog/cat 0.66, spoon/fork 0.45; purse/cup 0.38
_NAMED_BY_WORD = 0.9     # "clock radio" for a clock, "tv cabinet" for a tv stand
_NAMED_WHOLE = 1.0       # "the arm of the man", "the hood of the car": the whole named


def _name_words(obj: SceneObject) -> set[str]:
    return {w for n in obj.names for w in n.split()}


# WordNet kinds of a head noun that is made for the thing its modifier names (a holder, a stand,
# a rack, a cover, a case): "the bag holder", "the umbrella stand", "the phone case" are not bags,
# umbrellas or phones, though the modifier is the scene's name for one
_SERVING_KINDS = frozenset({"holding device", "support", "supporting structure", "covering", "container"})


def serves_modifier(node: Node, obj: SceneObject, sim: Similarity) -> bool:
    """Kind "a compound whose first word is a detector class and whose last word is what it is
    for": the node's head is a holder, support, cover or container, and the object is named by the
    node's modifier alone (a bag for "the bag holder"), so sharing that word does not make it the
    thing meant."""
    wn = sim.wordnet()
    head = node.name.rsplit(" ", 1)[-1]
    if wn is None or not node.modifiers and " " not in node.name:
        return False
    said_mods = set(node.modifiers) | set(node.name.split()[:-1])
    if not any(n.rsplit(" ", 1)[-1] in said_mods for n in obj.names):
        return False
    return bool(_SERVING_KINDS & set(wn.hypernyms(head)))


def name_closeness(node: Node, obj: SceneObject, sim: Similarity, wholes: tuple[str, ...] = ()) -> tuple[float, str]:
    """(closeness in [0, 1], how): ``wordnet``, ``embedding``, ``word`` (a modifier or a word
    of the said compound is a word of the object's name: "clock radio", "chair leg") or ``whole``
    (the node is a part of a whole the object is: ``wholes`` from "the arm of the man")."""
    best, how = 0.0, "none"
    said_words = set(node.name.split()[:-1]) | set(node.modifiers)
    if said_words & _name_words(obj) and not serves_modifier(node, obj, sim):
        best, how = _NAMED_BY_WORD, "word"
    if any(sim.name(w, obj.names).ok for w in wholes):
        # the command names the whole ("the hood of the car"): nothing is closer than it, however
        # near another sense of the part's word comes to another object (a hood is also a hoodlum)
        return _NAMED_WHOLE, "whole"
    wn = sim.wordnet()
    for n in obj.names:
        cos = sim.cosine(node.name, n) if sim.use_embeddings else 0.0
        if cos >= CLOSE_EMBEDDING and cos > best:
            best, how = cos, "embedding"
        if wn is not None and wn.is_noun(node.name) and (wn.is_noun(n) or wn.is_noun(n.rsplit(" ", 1)[-1])):
            c = wn.closeness(node.name, n if wn.is_noun(n) else n.rsplit(" ", 1)[-1])
            # two signals must agree: Wu-Palmer alone calls a purse and a cup near (both containers)
            if c >= CLOSE_WORDNET and (cos >= AGREE_EMBEDDING or not sim.use_embeddings) and c > best:
                best, how = c, "wordnet"
    return best, how


def is_close(node: Node, obj: SceneObject, sim: Similarity) -> bool:
    return name_closeness(node, obj, sim)[0] > 0.0


def modifier_fit(node: Node, obj: SceneObject, sim: Similarity) -> tuple[int, int]:
    """(matched, unmatched) modifiers of a node against an object: a modifier matches a word of
    the object's names or one of its attributes ("silver", "wooden"); a colour that contradicts
    counts as unmatched, never as a veto."""
    words = _name_words(obj)
    matched = unmatched = 0
    for m in node.modifiers:
        if m in words or sim.attribute(m, obj.attributes).how in ("exact", "embedding"):
            matched += 1
        else:
            unmatched += 1
    return matched, unmatched
