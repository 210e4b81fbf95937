"""Whole-command scoring: every object scored by everything the command says, best tier kept.

:func:`match_default` scores every object by name, attributes and each edge (in either direction),
keeps the best tier, merges duplicate annotations and resolves positional words from boxes. It is
the default policy's matcher, and every built-in policy reads descriptions and corrections with
it (:func:`describe_among`). Algorithm 1 of the paper lives with its policy in
:mod:`dialogue.policies.paper`.
"""
from __future__ import annotations

import functools
from dataclasses import replace

from perception.language_graph import Edge, LanguageGraph, Node
from perception.language.lexicon import REGION_NOUNS, canonical_colour, kinds_alike, size_group
from perception.language.predicates import inverse_groups, predicate_group
from perception.language.word_lists import MATERIALS
from perception.scene import ObjectId, Relation, SceneGraph, SceneObject

from dialogue.grounding.candidates import (Candidate, MatchResult, merge_duplicates, positional_ties, resolve_positionals,
                                           target_positionals)
from dialogue.grounding.closest import modifier_fit, name_closeness
from dialogue.grounding.similarity import Similarity, WordMatch

__all__ = ["match_default", "matching_objects", "attributes_exact", "fold_regions", "describe_among", "wholes_of",
           "reads_as_part", "STRONG_NAMES"]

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


def attributes_exact(node: Node, obj: SceneObject, sim: Similarity) -> bool:
    return all(sim.attribute(a, obj.attributes).ok for a in node.attributes)


# --- the project's default -------------------------------------------------------------------
def _edge_quality(edge: Edge, graph: LanguageGraph, obj: SceneObject, scene: SceneGraph,
                  sim: Similarity) -> tuple[str, Relation | None]:
    """exact / partial (the other object is related, another predicate) / contradiction / missing."""
    target_is_subject = edge.subject == graph.target
    other = graph.nodes[edge.object if target_is_subject else edge.subject]
    best, best_rel = "missing", None
    rank = {"missing": 0, "contradiction": 1, "partial": 2, "exact": 3}
    symmetric = bool(predicate_group(edge.predicate) & _SYMMETRIC)
    inverse = inverse_groups(edge.predicate)
    for r in scene.relations_of(obj.id):
        forward = (r.subject_id == obj.id) == target_is_subject
        inverted = not forward and bool(inverse & predicate_group(r.predicate))
        if not forward and not inverted and not (symmetric and predicate_group(r.predicate) & _SYMMETRIC):
            continue
        other_obj = scene.object(r.object_id if r.subject_id == obj.id else r.subject_id)
        if other_obj.id == obj.id or not sim.name(other.name, other_obj.names).ok:
            continue
        if any(sim.attribute(a, other_obj.attributes).how == "contradiction" for a in other.attributes):
            continue
        # "the rug under the table" is the scene's "table on rug", read from the other side
        p = WordMatch(1.0, "inverse") if inverted else sim.predicate(edge.predicate, r.predicate)
        q = "exact" if p.ok or inverted else ("contradiction" if p.how == "contradiction" else "partial")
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
    unjudged = 0
    for a in node.attributes:
        how = sim.attribute(a, obj.attributes).how
        if how == "contradiction":
            contra += 1
            notes.append(f"not {a}")
        elif how not in ("exact", "embedding"):
            if _judged(a, scene):
                unknown += 1
            else:
                unjudged += 1       # "many buttoned", "comfy": words this scene graph never uses rank only
    first_rel = None
    for e in graph.edges:
        if graph.target not in (e.subject, e.object):
            continue
        q, rel = _edge_quality(e, graph, obj, scene, sim)
        first_rel = first_rel or rel
        if q == "missing" and _feature(e, graph, obj, scene, sim):
            continue                # "pillow with grey stripes": no stripes object, a striped pillow
        if q == "missing":
            contra += 1
        elif q != "exact":
            partial += 1
            notes.append(f"{rel.predicate if rel else '?'} instead of {e.predicate}")
    matched, unmatched = modifier_fit(node, obj, sim)   # words before the head rank, never veto
    return Candidate(obj.id, name.how, tier=(contra, partial, unknown),
                     score=name.score + _MODIFIER_WEIGHT * (matched - unmatched - unjudged), relation=first_rel,
                     notes=tuple(notes))


def _judged(attribute: str, scene: SceneGraph) -> bool:
    """Whether the scene graph can say yes or no to an attribute: colours, sizes, materials, and
    any word it uses as an attribute somewhere."""
    return bool(canonical_colour(attribute) or size_group(attribute) or attribute in MATERIALS
                or attribute in _scene_attributes(scene))


@functools.lru_cache(maxsize=16)
def _scene_attributes(scene: SceneGraph) -> frozenset[str]:
    return frozenset(w for o in scene.objects for a in o.attributes for w in (a, *a.split()))


def _feature(edge: Edge, graph: LanguageGraph, obj: SceneObject, scene: SceneGraph, sim: Similarity) -> bool:
    """An edge to something no object is named after that the target has as an attribute:
    "with grey stripes" of a striped pillow, "with flowers" of a floral cushion."""
    if edge.subject != graph.target:
        return False
    other = graph.nodes[edge.object]
    if any(sim.name(other.name, o.names).ok for o in scene.objects):
        return False
    stem = other.name.rstrip("es") if len(other.name) > 4 else other.name
    return sim.attribute(other.name, obj.attributes).ok or any(a.startswith(stem) for a in obj.attributes)


_MODIFIER_WEIGHT = 0.02
STRONG_NAMES = frozenset({"exact", "alias", "synonym", "hypernym", "generic"})


def _prefer_named(kept: list[Candidate], graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> list[Candidate]:
    """Among equally good candidates, the ones named outright beat ones that are only a close kind
    ("the alarm clock": an alarm clock before a clock), and the ones a modifier names beat the rest
    ("the tv stand" before another stand)."""
    if len(kept) < 2:
        return kept
    strong = [c for c in kept if c.name_how in STRONG_NAMES]
    if strong and len(strong) < len(kept):
        kept = strong
    node = graph.target_node()
    if node.modifiers:
        fit = {c.object_id: modifier_fit(node, scene.object(c.object_id), sim)[0] for c in kept}
        most = max(fit.values())
        if most > 0:
            kept = [c for c in kept if fit[c.object_id] == most]
    return kept


def _closest(graph: LanguageGraph, scene: SceneGraph, sim: Similarity, fits: list[Candidate]) -> list[Candidate]:
    """When no object has the name: objects whose name is close to it (WordNet, embeddings, a
    modifier naming them, the whole a part belongs to: "the arm of the man" offers the man), with
    what of the rest of the command they fit. Scored by closeness."""
    node = graph.target_node()
    fit_ids = {c.object_id for c in fits}
    near = {o.id: name_closeness(node, o, sim, _named_wholes(graph))[0] for o in scene.objects}
    for whole in _whole_nodes(graph):
        # "the hood of the red car": a whole whose attributes the command contradicts is less near
        fitting = {o.id for o in matching_objects(whole, scene, sim)}
        for o in scene.objects:
            if near[o.id] > 0 and o.id not in fitting and sim.name(whole.name, o.names).ok:
                near[o.id] -= 2 * _CLOSE_MARGIN
    top = max(near.values(), default=0.0)
    out = []
    for o in scene.objects:
        # the closest few: a name within a small margin of the best one, or the rest of the command
        if o.id not in fit_ids and (near[o.id] <= 0.0 or near[o.id] < top - _CLOSE_MARGIN):
            continue
        c = _evaluate(o, WordMatch(0.0, "none"), graph, scene, sim)
        out.append(replace(c, score=near[o.id] + c.score))
    return out


_CLOSE_MARGIN = 0.05


def wholes_of(graph: LanguageGraph, sim: Similarity) -> tuple[str, ...]:
    """What the command's target is a part of: the holder the command names ("the arm of the man",
    "the man's arm", "the reflection of a cat"), else what WordNet says it is a part of ("the
    tabletop" -> table, "a hand holding a corn dog" -> a person, "the clock face" -> clock)."""
    named = _named_wholes(graph)
    if named:
        return named
    wn = sim.wordnet()
    return wn.wholes(graph.target_node().name) if wn is not None else ()


def reads_as_part(graph: LanguageGraph, sim: Similarity) -> bool:
    """Whether the command names the whole its target is a part of, and WordNet has the target's
    word as a part of it ("the hood of the car"): then the word is read as that part only."""
    wn = sim.wordnet()
    name = graph.target_node().name
    return wn is not None and any(wn.is_part_of(name, w) for w in _named_wholes(graph))


def _whole_nodes(graph: LanguageGraph) -> list[Node]:
    """The wholes the command names for its target ("the arm of the man", "the man's arm")."""
    return [graph.nodes[e.subject] for e in graph.edges if e.object == graph.target and e.predicate == "has"]


def _named_wholes(graph: LanguageGraph) -> tuple[str, ...]:
    return tuple(n.name for n in _whole_nodes(graph))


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
    if named and reads_as_part(graph, sim):
        # "the hood of the car": the word is read as the part, so another sense of it names no
        # object as a kind (a hood is also a hoodlum, a kind of person)
        named = [(o, m) for o, m in named if m.how in STRONG_NAMES]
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
        fits = [c for c in cands if c.tier[0] == 0 and said - c.tier[2] > 0]
        trace.append(f"no '{node.name}': {len(fits)} objects fit the rest of the command")
        cands = _closest(graph, scene, sim, fits)
        trace.append(f"closest to '{node.name}' or fitting the rest: {len(cands)}")
        if not cands:  # nothing fits the rest either: offer what WordNet says it is a part of ("a
            # hand holding a corn dog": a person; "the keyboard": the laptop), then things of the
            # same kind ("a cat" for "the dog")
            part_of = wholes_of(graph, sim)
            alike = [(o, 1.0 + (sim.cosine(node.name, o.name) if sim.use_embeddings else 0.0)) for o, _ in pool
                     if any(sim.name(w, o.names).ok for w in part_of)]
            alike += [(o, sim.cosine(node.name, o.name) if sim.use_embeddings else 0.0) for o, _ in pool
                      if all(o is not a for a, _ in alike) and any(kinds_alike(node.name, n) for n in o.names)]
            cands = [replace(_evaluate(o, WordMatch(0.0, "none"), graph, scene, sim), score=cos)
                     for o, cos in sorted(alike, key=lambda oc: -oc[1])]
            trace.append(f"objects '{node.name}' is a part of, or of the same kind: {len(cands)}")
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
        kept = _prefer_named(kept, graph, scene, sim)
    trace.append(f"best tier {best}: {len(kept)} of {len(cands)}")
    kept = merge_duplicates(kept, scene, duplicate_iou, wordnet=sim.words.wordnet)
    resolved = False
    if positionals:
        refs = {i: [o.id for o in matching_objects(graph.nodes[p.reference], scene, sim)]
                for i, p in enumerate(positionals) if p.reference is not None}
        picks = positional_ties(positionals, kept, scene, refs)
        trace.append(f"positional {'+'.join(f'{p.kind}#{p.rank}' for p in positionals)}: "
                     f"{'resolved' if len(picks) == 1 else f'a tie of {len(picks)}' if picks else 'unresolved'}")
        if len(picks) == 1:
            kept, resolved = picks, True
        elif picks:
            kept = picks
        else:
            kept = [c for c in kept if c.tier == min(k.tier for k in kept)]
    taken = {c.object_id for c in kept} | {d for c in kept for d in c.duplicates}
    rest = sorted((c for c in cands if c.object_id not in taken and c.tier[0] <= best[0] + 1),
                  key=lambda c: (c.tier, -c.score))
    fallback = merge_duplicates(rest, scene, duplicate_iou, wordnet=sim.words.wordnet) if not missing else []
    return MatchResult(tuple(kept), missing_name=missing, trace=tuple(trace), positional_resolved=resolved,
                       stage="objects", fallback=tuple(fallback))


def describe_among(graph: LanguageGraph, among: list[ObjectId], scene: SceneGraph, sim: Similarity,
                   duplicate_iou: float = 0.7) -> list[ObjectId]:
    """The objects among ``among`` a description fits ("the one on the sofa", "the red one", "the left one").

    Matched over the whole scene, since relations reach objects outside the options, then
    kept to the options; positional words pick among the options by their boxes, and a
    positional that picks none of them ("the fourth one" of three) fits nothing."""
    graph = fold_regions(graph, scene, sim)
    result = match_default(graph, scene, sim, duplicate_iou, resolve_positions=False)
    ids = [c.object_id for c in result.candidates if c.object_id in among]
    for c in result.candidates:
        ids.extend(d for d in c.duplicates if d in among and d not in ids)
    positionals = [p for p in graph.positionals if p.node == graph.target]
    if positionals and ids:
        refs = {i: [o.id for o in matching_objects(graph.nodes[p.reference], scene, sim)]
                for i, p in enumerate(positionals) if p.reference is not None}
        chosen = resolve_positionals(positionals, [Candidate(i) for i in ids], scene, refs)
        return [chosen.object_id] if chosen is not None else []
    return ids
