"""The prior of a typed command over every object of the scene, not only those a threshold lets
through.

Each object gets a fit score from what was said, and its weight is ``exp((fit - 1) / T)`` (a
perfect fit weighs 1; each ``T`` of fit less divides by e):

* the name's kinship, the best of: the embedding cosine of the said name (and of the whole said
  compound) with the object's names, WordNet's Wu-Palmer closeness backed by the cosine (their
  mean), a word of the said compound or a modifier that is a word of the object's name ("paint"
  in "the tin of paint" for a paint can), and the cosine of the whole command with the object's
  caption (its attributes, name and first relation);
* the attributes said: each one the object has adds, each one it contradicts ("red" for a blue
  one) takes away;
* the relations said: each edge whose other end is like a neighbour of the object adds;
* the matcher's own candidates fit fully (the policy offers them first anyway).

"Asking for something absent" keeps its own weight, that of an object of fit ``absent_fit``: an
object must fit better than that to be worth a question once the likelier ones were turned down.
(Name kinship alone cannot tell a thing called by another word from a thing that is not there:
a "pail" is as near a bucket as a "wrench" is to a hammer. So the engine lets the belief ask one
question of its own per command: the asking it costs on absent things stays bounded.)
The position words are left to the matcher (it resolves them from boxes).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from perception.language_graph import LanguageGraph
from perception.scene import ObjectId, SceneGraph, SceneObject

from dialogue.grounding.belief import Belief, ReadingFit
from dialogue.grounding.candidates import MatchResult
from dialogue.grounding.closest import serves_modifier
from dialogue.grounding.similarity import Similarity

__all__ = ["PriorOptions", "scene_prior", "object_fit"]


@dataclass(frozen=True)
class PriorOptions:
    """``temperature``: fit per factor e of weight; ``absent_fit``: the fit "something absent"
    weighs as; ``attribute_bonus`` / ``contradiction_cost`` / ``relation_bonus``: fit each said
    attribute found / contradicted / each said relation found adds or takes away."""

    temperature: float = 0.08
    absent_fit: float = 0.55
    attribute_bonus: float = 0.08
    contradiction_cost: float = 0.15
    relation_bonus: float = 0.1


def _caption(obj: SceneObject, scene: SceneGraph) -> str:
    rel = next((r for r in scene.relations_of(obj.id) if r.subject_id == obj.id), None)
    text = " ".join((*obj.attributes[:2], obj.name))
    return f"{text} {rel.predicate} {scene.object(rel.object_id).name}" if rel is not None else text


def _name_kin(said: str, phrase: str, words: set[str], obj: SceneObject, sim: Similarity,
              serving: bool = False) -> float:
    """How near the said name is to the object's names, in [0, 1] (``serving``: the head is made
    for the thing the object is, so a shared word is no kinship and the whole compound is not
    compared)."""
    wn = sim.wordnet()
    best = 0.0
    said_head = said.rsplit(" ", 1)[-1]
    own = {w for n in obj.names for w in n.split()}
    if words & own and not serving:
        best = 0.9
    for n in obj.names:
        cos = (sim.cosine(said, n) if serving else max(sim.cosine(said, n), sim.cosine(phrase, n))) \
            if sim.use_embeddings else 0.0
        best = max(best, cos)
        head = n.rsplit(" ", 1)[-1]
        for a, b in {(said, n), (said_head, head)}:
            if wn is not None and wn.is_noun(a) and wn.is_noun(b):
                best = max(best, (wn.closeness(a, b) + cos) / 2)
    return best


def object_fit(graph: LanguageGraph, obj: SceneObject, scene: SceneGraph, sim: Similarity,
               options: PriorOptions = PriorOptions()) -> float:
    """How well one object fits the command (1: as well as its own name; may exceed 1 with
    attributes and relations found)."""
    node = graph.target_node()
    phrase = " ".join((*node.modifiers, node.name))
    said_words = set(node.name.split()) | set(node.modifiers)
    said_words |= {graph.nodes[e.object].name for e in graph.edges if e.subject == graph.target and e.predicate == "of"}
    serving = serves_modifier(node, obj, sim)
    fit = _name_kin(node.name, phrase, said_words, obj, sim, serving)
    if sim.use_embeddings and not serving:
        fit = max(fit, sim.cosine(graph.text.lower(), _caption(obj, scene)))
    for a in node.attributes:
        how = sim.attribute(a, obj.attributes).how
        if how in ("exact", "embedding"):
            fit += options.attribute_bonus
        elif how == "contradiction":
            fit -= options.contradiction_cost
    neighbours = [scene.object(r.object_id if r.subject_id == obj.id else r.subject_id) for r in scene.relations_of(obj.id)]
    for e in graph.edges:
        if e.subject != graph.target or e.predicate == "of":
            continue
        other = graph.nodes[e.object].name
        if any(sim.name(other, n.names).ok or (sim.use_embeddings and sim.cosine(other, n.name) >= 0.6)
               for n in neighbours):
            fit += options.relation_bonus
    return fit


def scene_prior(graph: LanguageGraph, scene: SceneGraph, sim: Similarity, result: MatchResult | None = None,
                options: PriorOptions = PriorOptions()) -> Belief:
    """The belief over every object of the scene for one typed command (best first), with the
    mass of "asking for something absent"."""
    if graph.is_empty or not scene.objects:
        return Belief((), 1.0)
    matched = set(result.ids) if result is not None else set()
    if sim.use_embeddings:
        sim.warm([graph.text.lower(), *(_caption(o, scene) for o in scene.objects)])
    acc: dict[ObjectId, float] = {}
    for obj in scene.objects:
        fit = 1.0 if obj.id in matched else object_fit(graph, obj, scene, sim, options)
        acc[obj.id] = math.exp((min(fit, 1.2) - 1.0) / options.temperature)
    absent = math.exp((options.absent_fit - 1.0) / options.temperature)
    reading = ReadingFit(graph.text, 1.0, 1.0, tuple(sorted(matched, key=str)), "typed")
    return Belief.from_weights(acc, absent, (reading,))
