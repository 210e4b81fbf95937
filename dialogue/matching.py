"""The reasoning module: which scene objects a language scene graph may mean.

Two matchers share one result type (:class:`~dialogue.candidates.MatchResult`):

* :func:`match_paper` is Algorithm 1 of the IGSG paper as written: every language edge is
  matched incrementally against every image edge, object -> subject -> predicate -> attribute,
  with the paper's three cases and its exception (no object match -> subject -> predicate ->
  attribute); the cases the pseudo-code leaves out are filled in (no edge: match nodes; several
  edges: intersect the subject candidates; duplicate annotations: one candidate).
* :func:`match_default` scores every object by everything the command says (name, attributes,
  each edge, in either direction), keeps the best tier, and resolves positional words from boxes.
"""
from __future__ import annotations

from dataclasses import replace

from perception.language import Edge, LanguageGraph, Node
from perception.lexicon import REGION_NOUNS, kinds_alike, predicate_group
from perception.scene import ObjectId, Relation, SceneGraph, SceneObject

from .candidates import Candidate, MatchResult, merge_duplicates, resolve_positionals, target_positionals
from .similarity import Similarity, WordMatch

__all__ = ["match_paper", "match_default", "match_object", "matching_objects"]

_SYMMETRIC = {"next to", "against"}


def matching_objects(node: Node, scene: SceneGraph, sim: Similarity, attributes: bool = True) -> list[SceneObject]:
    """Objects whose name matches the node and whose attributes do not contradict it."""
    out = []
    for o in scene.objects:
        if not sim.name(node.name, o.names).ok:
            continue
        if attributes and any(sim.attribute(a, o.attributes).how == "contradiction" for a in node.attributes):
            continue
        out.append(o)
    return out


def _attrs_exact(node: Node, obj: SceneObject, sim: Similarity) -> bool:
    return all(sim.attribute(a, obj.attributes).ok for a in node.attributes)


# --- Algorithm 1, as in the paper -------------------------------------------------------------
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
    return [r for r in rels if _attrs_exact(node, scene.object(r.subject_id), sim)]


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
            and sim.predicate(edge.predicate, r.predicate).ok and _attrs_exact(sn, s, sim) and _attrs_exact(on, o, sim))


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
        narrowed = [o for o in named if _attrs_exact(node, o, sim)] or named
        cands = [Candidate(o.id, sim.name(node.name, o.names).how,
                           tier=(0, 0, 0 if _attrs_exact(node, o, sim) else 1)) for o in narrowed]
        missing = None if named else node.name
        return MatchResult(tuple(merge_duplicates(cands, scene, duplicate_iou)), missing_name=missing,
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
    return MatchResult(tuple(merge_duplicates(cands, scene, duplicate_iou)), missing_name=missing,
                       trace=tuple(trace), stage="edges")


# --- the project's default -------------------------------------------------------------------
def _edge_quality(edge: Edge, graph: LanguageGraph, obj: SceneObject, scene: SceneGraph,
                  sim: Similarity) -> tuple[str, Relation | None]:
    """exact / partial (the other object is related, another predicate) / contradiction / missing."""
    target_is_subject = edge.subject == graph.target
    other = graph.nodes[edge.object if target_is_subject else edge.subject]
    best, best_rel = "missing", None
    rank = {"missing": 0, "contradiction": 1, "partial": 2, "exact": 3}
    symmetric = bool(predicate_group(edge.predicate) & _SYMMETRIC)
    for r in scene.relations_of(obj.id):
        forward = (r.subject_id == obj.id) == target_is_subject
        if not forward and not (symmetric and predicate_group(r.predicate) & _SYMMETRIC):
            continue
        other_obj = scene.object(r.object_id if r.subject_id == obj.id else r.subject_id)
        if other_obj.id == obj.id or not sim.name(other.name, other_obj.names).ok:
            continue
        if any(sim.attribute(a, other_obj.attributes).how == "contradiction" for a in other.attributes):
            continue
        p = sim.predicate(edge.predicate, r.predicate)
        q = "exact" if p.ok else ("contradiction" if p.how == "contradiction" else "partial")
        if rank[q] > rank[best]:
            best, best_rel = q, r
    return best, best_rel


def _evaluate(obj: SceneObject, name: WordMatch, graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> Candidate:
    """Tier = (contradicted, partial, unknown): attributes that contradict and edges with no
    relation to the named object; edges to the right object under another predicate ("under"
    where the scene says "on"); attributes the scene says nothing about."""
    node = graph.target_node()
    contra = partial = unknown = 0
    notes: list[str] = []
    for a in node.attributes:
        how = sim.attribute(a, obj.attributes).how
        if how == "contradiction":
            contra += 1
            notes.append(f"not {a}")
        elif how not in ("exact", "embedding"):
            unknown += 1
    first_rel = None
    for e in graph.edges:
        if graph.target not in (e.subject, e.object):
            continue
        q, rel = _edge_quality(e, graph, obj, scene, sim)
        first_rel = first_rel or rel
        if q == "missing":
            contra += 1
        elif q != "exact":
            partial += 1
            notes.append(f"{rel.predicate if rel else '?'} instead of {e.predicate}")
    return Candidate(obj.id, name.how, tier=(contra, partial, unknown), score=name.score,
                     relation=first_rel, notes=tuple(notes))


def fold_regions(graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> LanguageGraph:
    """ "the bowl in the top right corner": an edge to a region of the picture that no object is
    named after becomes positional words on the target ("top", "rightmost")."""
    drop, moved = set(), []
    for i, e in enumerate(graph.edges):
        if e.subject != graph.target:
            continue
        node = graph.nodes[e.object]
        if node.name in REGION_NOUNS and not any(sim.name(node.name, o.names).how == "exact" for o in scene.objects):
            drop.add(i)
            moved.extend(replace(p, node=graph.target) for p in graph.positionals if p.node == e.object)
    if not drop:
        return graph
    edges = tuple(e for i, e in enumerate(graph.edges) if i not in drop)
    keep = tuple(p for p in graph.positionals if not any(p.node == graph.edges[i].object for i in drop))
    return replace(graph, edges=edges, positionals=keep + tuple(moved))


def match_default(graph: LanguageGraph, scene: SceneGraph, sim: Similarity, duplicate_iou: float = 0.7,
                  resolve_positions: bool = True) -> MatchResult:
    """Score every object against the whole command and keep the best tier."""
    if graph.is_empty:
        return MatchResult((), trace=("empty command",))
    graph = fold_regions(graph, scene, sim)
    node = graph.target_node()
    trace: list[str] = []
    pool = [(o, sim.name(node.name, o.names)) for o in scene.objects]
    named = [(o, m) for o, m in pool if m.ok]
    trace.append(f"name '{node.name}': {len(named)} objects")
    missing = None
    if named:
        cands = [_evaluate(o, m, graph, scene, sim) for o, m in named]
    else:
        # the paper's exception: no object has that name, so match the rest of the command
        missing = node.name
        cands = [_evaluate(o, WordMatch(0.0, "none"), graph, scene, sim) for o, _ in pool]
        # evidence: every edge reaches the right object (maybe under another predicate) and at
        # least one edge or attribute was actually found
        said = len(node.attributes) + sum(1 for e in graph.edges if graph.target in (e.subject, e.object))
        cands = [c for c in cands if c.tier[0] == 0 and said - c.tier[2] > 0]
        trace.append(f"no '{node.name}': {len(cands)} objects fit the rest of the command")
        if not cands:  # nothing fits the rest either: offer things of the same kind ("a cat" for "the dog")
            alike = [(o, sim.cosine(node.name, o.name) if sim.use_embeddings else 0.0) for o, _ in pool
                     if any(kinds_alike(node.name, n) for n in o.names)]
            cands = [replace(_evaluate(o, WordMatch(0.0, "none"), graph, scene, sim), score=cos)
                     for o, cos in sorted(alike, key=lambda oc: -oc[1])]
            trace.append(f"objects of the same kind as '{node.name}': {len(cands)}")
    if not cands:
        return MatchResult((), missing_name=missing, trace=tuple(trace), stage="none")
    best = min(c.tier for c in cands)
    positionals = target_positionals(graph) if resolve_positions else []
    if positionals:
        # a positional word is stronger evidence than an unknown attribute or a missing edge
        # predicate: it chooses among every candidate that contradicts least
        least = min(c.tier[0] for c in cands)
        kept = sorted((c for c in cands if c.tier[0] == least), key=lambda c: (c.tier, -c.score))
    else:
        kept = sorted((c for c in cands if c.tier == best), key=lambda c: -c.score)
    trace.append(f"best tier {best}: {len(kept)} of {len(cands)}")
    kept = merge_duplicates(kept, scene, duplicate_iou)
    resolved = False
    if positionals:
        refs = {i: [o.id for o in matching_objects(graph.nodes[p.reference], scene, sim)]
                for i, p in enumerate(positionals) if p.reference is not None}
        pick = resolve_positionals(positionals, kept, scene, refs)
        trace.append(f"positional {'+'.join(f'{p.kind}#{p.rank}' for p in positionals)}: "
                     f"{'resolved' if pick else 'unresolved'}")
        if pick is not None:
            kept, resolved = [pick], True
        else:
            kept = [c for c in kept if c.tier == min(k.tier for k in kept)]
    taken = {c.object_id for c in kept} | {d for c in kept for d in c.duplicates}
    rest = sorted((c for c in cands if c.object_id not in taken and c.tier[0] <= best[0] + 1),
                  key=lambda c: (c.tier, -c.score))
    fallback = merge_duplicates(rest, scene, duplicate_iou) if not missing else []
    return MatchResult(tuple(kept), missing_name=missing, trace=tuple(trace), positional_resolved=resolved,
                       stage="objects", fallback=tuple(fallback))
