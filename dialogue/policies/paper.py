"""The paper's policy: Algorithm 1 of IGSG as written, its candidate edges asked as the scene
graph states them.

Every language edge is matched incrementally against every image edge, object -> subject ->
predicate -> attribute, with the paper's three cases and its exception (no object match ->
subject -> predicate -> attribute); the cases the pseudo-code leaves out are filled in (no edge:
match nodes; several edges: intersect the subject candidates; duplicate annotations: one
candidate). It grounds at once only when one candidate edge matches the command exactly,
validates a single approximate one, and otherwise asks a choice over the candidate edges, told
apart by Algorithm 3 where they read alike.
"""
from __future__ import annotations

from dataclasses import replace

from perception.language_graph import Edge, LanguageGraph
from perception.scene import ObjectId, Relation, SceneGraph

from dialogue.asking import Option, choice_question, describe, phrase_options
from dialogue.grounding.candidates import Candidate, MatchResult, merge_duplicates
from dialogue.grounding.matching import attributes_exact
from dialogue.policy import Move, Progress
from dialogue.grounding.similarity import Similarity
from dialogue.policies.base import BasePolicy, cannot_see_lead

__all__ = ["PaperPolicy", "POLICY", "match_paper", "match_object"]


class PaperPolicy(BasePolicy):
    name = "paper"

    def match(self, graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> MatchResult:
        return match_paper(graph, scene, sim, self.options.duplicate_iou)

    def next_move(self, progress: Progress, scene: SceneGraph) -> Move:
        cands, result = progress.candidates, progress.match
        if not cands:
            return self.not_found(progress, scene)
        if len(cands) == 1:
            c = cands[0]
            return self.one_left(progress, scene, Option(c.object_id, _edge_text(c, scene)) if c.relation else None)
        batch = cands[:self.options.max_options]
        ids = [c.object_id for c in batch]
        texts = {c.object_id: _edge_text(c, scene) if c.relation is not None else None for c in batch}
        alike = [oid for oid in ids if texts[oid] is None or list(texts.values()).count(texts[oid]) > 1]
        phrased = {o.object_id: o.text for o in phrase_options(alike, scene)} if alike else {}
        opts = [Option(oid, phrased.get(oid) or texts[oid] or "") for oid in ids]
        text = choice_question(opts, len(cands), result.missing_name, cannot_see_lead(result, progress.graph),
                               then=progress.widened)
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


# --- Algorithm 1 ------------------------------------------------------------------------------
def match_object(edge: Edge, graph: LanguageGraph, relations: list[Relation], scene: SceneGraph,
                 sim: Similarity) -> list[Relation]:
    """Algorithm 2 (matchObj): image edges whose object matches the language edge's object."""
    said = graph.nodes[edge.object].name
    return [r for r in relations if sim.name(said, scene.object(r.object_id).names).ok]


def _match_subject(edge: Edge, graph: LanguageGraph, rels: list[Relation], scene: SceneGraph, sim: Similarity) -> list[Relation]:
    said = graph.nodes[edge.subject].name
    return [r for r in rels if sim.name(said, scene.object(r.subject_id).names).ok]


def _match_predicate(edge: Edge, rels: list[Relation], sim: Similarity) -> list[Relation]:
    return [r for r in rels if sim.predicate(edge.predicate, r.predicate).ok]


def _match_attribute(edge: Edge, graph: LanguageGraph, rels: list[Relation], scene: SceneGraph, sim: Similarity) -> list[Relation]:
    node = graph.nodes[edge.subject]
    if not node.attributes:
        return rels
    return [r for r in rels if attributes_exact(node, scene.object(r.subject_id), sim)]


def _incremental(edge: Edge, graph: LanguageGraph, scene: SceneGraph, sim: Similarity,
                 trace: list[str]) -> tuple[list[Relation], bool]:
    """Algorithm 1 for one language edge: the candidate image edges and whether the object stage matched."""
    every = list(scene.relations)
    obj = match_object(edge, graph, every, scene, sim)
    trace.append(f"matchObject({graph.nodes[edge.object].name}): {len(obj)} edges")
    if not obj:
        sub = _match_subject(edge, graph, every, scene, sim)
        trace.append(f"matchSubject({graph.nodes[edge.subject].name}) over all edges: {len(sub)}")
        if not sub:
            return [], False
        attr = _match_attribute(edge, graph, sub, scene, sim) or sub
        pred = _match_predicate(edge, attr, sim) or attr
        return pred, False
    sub = _match_subject(edge, graph, obj, scene, sim)
    trace.append(f"matchSubject({graph.nodes[edge.subject].name}): {len(sub)} edges")
    if not sub:
        return obj, True
    pred = _match_predicate(edge, sub, sim)
    trace.append(f"matchPredicate({edge.predicate}): {len(pred)} edges")
    if len(pred) > 1:
        attr = _match_attribute(edge, graph, pred, scene, sim)
        trace.append(f"matchAttribute: {len(attr)} edges")
        return (attr or pred), True
    if pred:
        return pred, True
    # no predicate matches: keep the subject matches, still narrowed by the subject's attributes
    # (how the paper's "green cup under the table" reaches "the green cup on the table")
    return _match_attribute(edge, graph, sub, scene, sim) or sub, True


def _edge_exact(edge: Edge, graph: LanguageGraph, r: Relation, scene: SceneGraph, sim: Similarity) -> bool:
    s, o = scene.object(r.subject_id), scene.object(r.object_id)
    sn, on = graph.nodes[edge.subject], graph.nodes[edge.object]
    return (sim.name(sn.name, s.names).ok and sim.name(on.name, o.names).ok
            and sim.predicate(edge.predicate, r.predicate).ok and attributes_exact(sn, s, sim) and attributes_exact(on, o, sim))


def match_paper(graph: LanguageGraph, scene: SceneGraph, sim: Similarity, duplicate_iou: float = 0.7) -> MatchResult:
    """Algorithm 1 over all image edges for each language edge of the target."""
    trace: list[str] = []
    if graph.is_empty:
        return MatchResult((), trace=("empty command",))
    target = graph.target
    edges = [e for e in graph.edges if target in (e.subject, e.object)]
    node = graph.target_node()
    if not edges:
        named = [o for o in scene.objects if sim.name(node.name, o.names).ok]
        trace.append(f"match nodes({node.name}): {len(named)} objects")
        narrowed = [o for o in named if attributes_exact(node, o, sim)] or named
        cands = [Candidate(o.id, sim.name(node.name, o.names).how,
                           tier=(0, 0, 0 if attributes_exact(node, o, sim) else 1)) for o in narrowed]
        missing = None if named else node.name
        return MatchResult(tuple(merge_duplicates(cands, scene, duplicate_iou, wordnet=sim.words.wordnet)), missing_name=missing,
                           trace=tuple(trace), stage="nodes")
    per_edge: list[dict[ObjectId, Candidate]] = []
    for e in edges:
        rels, _ = _incremental(e, graph, scene, sim, trace)
        found: dict[ObjectId, Candidate] = {}
        for r in rels:
            oid = r.subject_id if e.subject == target else r.object_id
            exact = _edge_exact(e, graph, r, scene, sim)
            prev = found.get(oid)
            if prev is None or (exact and not prev.exact):
                name_how = sim.name(node.name, scene.object(oid).names).how
                found[oid] = Candidate(oid, name_how, tier=(0, 0 if exact else 1, 0), relation=r)
        per_edge.append(found)
    ids = [oid for oid in per_edge[0] if all(oid in f for f in per_edge[1:])]
    if not ids and per_edge[0]:
        trace.append("edges share no subject: keeping the first edge's candidates")
        ids = list(per_edge[0])
    cands = []
    for oid in ids:
        first = per_edge[0][oid]
        not_exact = sum(1 for f in per_edge if oid not in f or not f[oid].exact)
        cands.append(replace(first, tier=(0, not_exact, 0)))
    missing = None if any(sim.name(node.name, o.names).ok for o in scene.objects) else node.name
    return MatchResult(tuple(merge_duplicates(cands, scene, duplicate_iou, wordnet=sim.words.wordnet)), missing_name=missing,
                       trace=tuple(trace), stage="edges")


POLICY = PaperPolicy
