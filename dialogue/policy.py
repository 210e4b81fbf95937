"""Policies: from the candidates of a command to the next move (ground, ask, validate, give up).

* ``paper``: Algorithm 1's matcher; ground at once only when one candidate edge matches the
  command exactly, validate a single approximate one, otherwise ask a choice over the candidate
  edges as the scene graph states them, told apart by Algorithm 3 where they read alike.
* ``default``: the project's matcher (whole-command scoring, positional words from boxes); asks
  with Algorithm 3 phrases, up to ``max_options`` at a time.
* ``ingress``: an INGRESS/INVIGORATE-like baseline: candidates by name ranked by similarity of
  their caption to the command, grounded at once when alone, else offered one at a time.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

from perception.language import LanguageGraph
from perception.scene import ObjectId, SceneGraph

from .asking import (Option, choice_question, describe, group_options, group_question, not_found_message,
                     phrase_options, validation_question)
from .candidates import Candidate, MatchResult, merge_duplicates
from .matching import match_default, match_paper
from .options import DialogueOptions
from .similarity import Similarity

__all__ = ["Move", "match", "next_move"]


@dataclass(frozen=True)
class Move:
    """``kind``: ground, choice, validate, not_found. ``options`` for questions; ``text`` to say."""

    kind: Literal["ground", "choice", "validate", "not_found"]
    text: str = ""
    object_id: ObjectId | None = None
    options: tuple[Option, ...] = ()


def match(graph: LanguageGraph, scene: SceneGraph, sim: Similarity, options: DialogueOptions) -> MatchResult:
    if options.policy == "paper":
        return match_paper(graph, scene, sim, options.duplicate_iou)
    if options.policy == "ingress":
        return _match_ingress(graph, scene, sim, options)
    return match_default(graph, scene, sim, options.duplicate_iou, options.resolve_positions)


def _caption(oid: ObjectId, scene: SceneGraph) -> str:
    obj = scene.object(oid)
    rels = scene.relations_of(oid)
    rel = next((r for r in rels if r.subject_id == oid), None)
    text = " ".join((*obj.attributes[:2], obj.name))
    if rel is not None:
        text += f" {rel.predicate} {scene.object(rel.object_id).name}"
    return text


def _match_ingress(graph: LanguageGraph, scene: SceneGraph, sim: Similarity, options: DialogueOptions) -> MatchResult:
    if graph.is_empty:
        return MatchResult(())
    node = graph.target_node()
    named = [o for o in scene.objects if sim.name(node.name, o.names).ok]
    pool = named or list(scene.objects)
    command = " ".join(w for w in graph.text.lower().split())
    captions = {o.id: _caption(o.id, scene) for o in pool}
    sim.warm([command, *captions.values()])  # one batch, not one encode per object
    scored = []
    for o in pool:
        cos = sim.cosine(command, captions[o.id]) if sim.use_embeddings else 0.0
        scored.append(Candidate(o.id, "exact" if named else "none", tier=(0, 0, 0) if named else (0, 1, 0), score=cos))
    scored.sort(key=lambda c: -c.score)
    merged = merge_duplicates(scored, scene, options.duplicate_iou)
    return MatchResult(tuple(merged), missing_name=None if named else node.name, stage="ingress")


def _lead(result: MatchResult, graph: LanguageGraph) -> str | None:
    """ "I can't see a yellow cup." when every candidate contradicts what was said."""
    if result.missing_name or not result.candidates:
        return None
    if all(c.tier[0] > 0 for c in result.candidates):
        node = graph.target_node()
        phrase = " ".join((*node.attributes, node.name))
        missing_edges = [e for e in graph.edges if e.subject == graph.target]
        if missing_edges and all("not " not in n for c in result.candidates for n in c.notes):
            e = missing_edges[0]  # the attributes fit: it is the relation that is not there
            other = graph.nodes[e.object]
            phrase += f" {e.predicate} the {' '.join((*other.attributes, other.name))}"
        return f"I can't see {'an' if phrase[:1] in 'aeiou' else 'a'} {phrase}."
    return None


def next_move(cands: list[Candidate], result: MatchResult, graph: LanguageGraph, scene: SceneGraph,
              options: DialogueOptions, validated: set[ObjectId], offset: int = 0, rejected: bool = False,
              rejected_some: bool = False) -> Move:
    """Decide what to do with the remaining candidates (best first). ``rejected``: the person
    turned down every candidate; ``rejected_some``: some, so a last one left is confirmed first."""
    if not cands:
        said = result.missing_name or (" ".join((*graph.target_node().attributes, graph.target_node().name))
                                       if not graph.is_empty else None)
        return Move("not_found", not_found_message(said, scene, rejected and not result.missing_name))
    if options.policy == "ingress":
        if len(cands) == 1:
            return Move("ground", object_id=cands[0].object_id)
        top = cands[0]
        opt = Option(top.object_id, describe(scene.object(top.object_id), None))
        return Move("validate", validation_question(opt), top.object_id, (opt,))
    if len(cands) == 1:
        c = cands[0]
        if (c.exact and result.missing_name is None and not rejected_some) or c.object_id in validated:
            return Move("ground", object_id=c.object_id)
        opt = phrase_options([c.object_id], scene, {c.object_id: c.relation})[0]
        if options.policy == "paper" and c.relation is not None:
            opt = Option(c.object_id, _edge_text(c, scene))
        return Move("validate", validation_question(opt, result.missing_name, _lead(result, graph)), c.object_id, (opt,))
    if options.policy == "default" and len(cands) > 2 * options.max_options:
        grouped = group_options([c.object_id for c in cands], scene, options.max_options)
        if grouped:
            by, groups = grouped
            names = {scene.object(c.object_id).name for c in cands}
            name = names.pop() if len(names) == 1 else ""
            text = group_question(by, groups, len(cands), name, result.missing_name, _lead(result, graph))
            return Move("choice", text, options=tuple(groups))
    batch = cands[offset:offset + options.max_options] or cands[:options.max_options]
    ids = [c.object_id for c in batch]
    if options.policy == "paper":
        texts = {c.object_id: _edge_text(c, scene) if c.relation is not None else None for c in batch}
        alike = [oid for oid in ids if texts[oid] is None or list(texts.values()).count(texts[oid]) > 1]
        phrased = {o.object_id: o.text for o in phrase_options(alike, scene)} if alike else {}
        opts = [Option(oid, phrased.get(oid) or texts[oid] or "") for oid in ids]
    else:
        opts = phrase_options(ids, scene, {c.object_id: c.relation for c in batch})
    text = choice_question(opts, len(cands), result.missing_name, _lead(result, graph))
    return Move("choice", text, options=tuple(opts))


def _edge_text(c: Candidate, scene: SceneGraph) -> str:
    """The candidate edge as the scene graph states it ("the white plate on the table")."""
    r = c.relation
    if r is None:
        return describe(scene.object(c.object_id), None)
    s, o = scene.object(r.subject_id), scene.object(r.object_id)
    if r.subject_id == c.object_id:
        return f"{describe(s, None)} {r.predicate} the {o.name}"
    return f"{describe(o, None)} with the {s.name} {r.predicate} it"


def drop(cands: list[Candidate], ids: set[ObjectId]) -> list[Candidate]:
    return [c for c in cands if c.object_id not in ids and not (set(c.duplicates) & ids)]


def narrow_to(cands: list[Candidate], ids: list[ObjectId]) -> list[Candidate]:
    by_id = {c.object_id: c for c in cands}
    return [replace(by_id[i]) for i in ids if i in by_id]
