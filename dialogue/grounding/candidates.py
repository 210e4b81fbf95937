"""Candidates: the objects a command may mean, how well each matched, and the shared helpers
(duplicate merging, positional resolution) used by every matching policy."""
from __future__ import annotations

from dataclasses import dataclass, replace

from perception.language_graph import LanguageGraph, Positional
from perception.language.lexicon import canonical_colour, hypernym_covers, synonyms_of
from perception.language.wordnet_tables import WordNet
from perception.scene import ObjectId, Relation, SceneGraph, SceneObject, merge_overlapping

__all__ = ["Candidate", "MatchResult", "merge_duplicates", "resolve_positional", "resolve_positionals", "positional_ties",
           "POSITION_TIE", "drop", "narrow_to"]

# Two boxes whose positions differ by less than this share of the smaller one's extent along the
# word's axis (its width for left/right, its height for top/bottom and for closest/farthest to the
# camera, its size for closest/farthest to a thing) are a tie for a positional word: about the
# jitter of a detector's box edges, so which one "the top plant" is would be decided by noise (two
# boxes of one plant). Sizes (biggest/smallest) are compared as they are.
POSITION_TIE = 0.1


@dataclass(frozen=True)
class Candidate:
    """One object the command may mean.

    ``tier`` orders candidates (lower is better): (things said that contradict it or are absent,
    edges matched under another predicate, attributes the scene says nothing about). ``exact`` means everything the command said was found.
    ``relation`` is the image edge that matched the command's first edge (for phrasing).
    """

    object_id: ObjectId
    name_how: str = "exact"
    tier: tuple[int, int, int] = (0, 0, 0)
    score: float = 1.0
    relation: Relation | None = None
    duplicates: tuple[ObjectId, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def exact(self) -> bool:
        return self.tier == (0, 0, 0) and self.name_how != "none"


@dataclass(frozen=True)
class MatchResult:
    """What a matcher found: candidates best first, and a trace of the stages it went through."""

    candidates: tuple[Candidate, ...]
    missing_name: str | None = None          # the command's noun when no object has that name
    trace: tuple[str, ...] = ()
    positional_resolved: bool = False
    stage: str = ""
    fallback: tuple[Candidate, ...] = ()     # the next tier, offered when every candidate is turned down

    @property
    def ids(self) -> list[ObjectId]:
        return [c.object_id for c in self.candidates]


def _colours(o: SceneObject) -> set[str]:
    return {c for c in (canonical_colour(w) for a in o.attributes for w in (a, *a.split())) if c}


def _same_kind(a: SceneObject, b: SceneObject, wn: WordNet | None) -> bool:
    ca, cb = _colours(a), _colours(b)
    if ca and cb and not ca & cb:
        return False  # a red cup and a green cup in one box are two objects (or one seen two ways)
    an, bn = set(a.names), set(b.names)
    if an & bn:
        return True
    return any(n in synonyms_of(m) or hypernym_covers(n, m, wn) or hypernym_covers(m, n, wn) for n in an for m in bn)


def merge_duplicates(cands: list[Candidate], scene: SceneGraph, iou_min: float = 0.7, *,
                     wordnet: WordNet | None) -> list[Candidate]:
    """Two annotations of one physical object (box IoU >= ``iou_min`` and the same or a synonym
    name, ``wordnet`` telling kinds of compounds) count as one candidate: the better-ranked one
    stays and lists the other."""
    groups = merge_overlapping(cands, lambda c: scene.object(c.object_id).box_xywh,
                               lambda c, k: _same_kind(scene.object(c.object_id), scene.object(k.object_id), wordnet), iou_min)
    return [replace(k, duplicates=(*k.duplicates, *(c.object_id for c in rest))) if rest else k for k, rest in groups]


def resolve_positional(pos: Positional, cands: list[Candidate], scene: SceneGraph,
                       reference_ids: list[ObjectId] | None = None) -> Candidate | None:
    """Pick the candidate a positional phrase means, from boxes alone; None when it cannot tell.

    leftmost/rightmost/top/bottom: by box centre; middle: the candidate nearest the middle of
    the others (odd counts) ; biggest/smallest: box area; closest/farthest: centre distance to
    the reference object, or with no reference, to the camera (the lowest box bottom in the image
    is taken as nearest, an image-plane cue).
    """
    if not cands:
        return None
    objs = [(c, scene.object(c.object_id)) for c in cands]
    k = pos.rank - 1
    if pos.kind in ("leftmost", "rightmost", "top", "bottom", "biggest", "smallest"):
        keyf = {
            "leftmost": lambda o: o.center_xy[0], "rightmost": lambda o: -o.center_xy[0],
            "top": lambda o: o.center_xy[1], "bottom": lambda o: -o.center_xy[1],
            "biggest": lambda o: -o.area_px, "smallest": lambda o: o.area_px,
        }[pos.kind]
        ranked = sorted(objs, key=lambda co: keyf(co[1]))
        return ranked[k][0] if 0 <= k < len(ranked) else None
    if pos.kind == "middle":
        if len(objs) < 3 and len(objs) != 1:
            return None
        ranked = sorted(objs, key=lambda co: co[1].center_xy[0])
        return ranked[len(ranked) // 2][0]
    if pos.kind in ("closest", "farthest"):
        if reference_ids:
            refs = [scene.object(r) for r in reference_ids]

            def dist(o: SceneObject) -> float:
                return min(((o.center_xy[0] - r.center_xy[0]) ** 2 + (o.center_xy[1] - r.center_xy[1]) ** 2) ** 0.5
                           for r in refs)
            ranked = sorted(objs, key=lambda co: dist(co[1]))
        else:
            ranked = sorted(objs, key=lambda co: -(co[1].box_xywh[1] + co[1].box_xywh[3]))
        if pos.kind == "farthest":
            ranked.reverse()
        return ranked[k][0] if 0 <= k < len(ranked) else None
    return None


def resolve_positionals(positionals: list[Positional], cands: list[Candidate], scene: SceneGraph,
                        references: dict[int, list[ObjectId]] | None = None) -> Candidate | None:
    """Several positional words together ("the top right window"): each ranks the candidates, the
    one with the smallest summed rank wins; a tie is left to a question."""
    if not cands or not positionals:
        return None
    if len(positionals) == 1:
        return resolve_positional(positionals[0], cands, scene, (references or {}).get(0))
    total = {c.object_id: 0 for c in cands}
    for i, pos in enumerate(positionals):
        order = []
        remaining = list(cands)
        while remaining:  # the full ranking under this word: pick the first, repeat
            first = resolve_positional(Positional(pos.node, pos.kind, 1, pos.reference), remaining, scene,
                                       (references or {}).get(i))
            if first is None:
                return None
            order.append(first.object_id)
            remaining = [c for c in remaining if c.object_id != first.object_id]
        for rank, oid in enumerate(order):
            total[oid] += abs(rank - (pos.rank - 1))
    best = min(total.values())
    winners = [c for c in cands if total[c.object_id] == best]
    return winners[0] if len(winners) == 1 else None


def positional_ties(positionals: list[Positional], cands: list[Candidate], scene: SceneGraph,
                    references: dict[int, list[ObjectId]] | None = None, tie: float = POSITION_TIE) -> list[Candidate]:
    """The candidates a positional phrase means: the one :func:`resolve_positionals` picks, followed
    by those whose boxes are too close to it in position to tell apart (within ``tie`` of the
    smaller box's extent; see :data:`POSITION_TIE`), so the dialogue asks among those few
    instead of picking by noise. Empty when the words cannot pick at all. Several positional words
    together ("the top right window") already leave a tie to a question; only one word is checked."""
    pick = resolve_positionals(positionals, cands, scene, references)
    if pick is None or len(positionals) != 1 or tie <= 0:
        return [pick] if pick is not None else []
    pos, refs = positionals[0], [scene.object(r) for r in (references or {}).get(0) or []]
    won = scene.object(pick.object_id)
    return [pick] + [c for c in cands if c.object_id != pick.object_id
                     and _too_close(pos.kind, won, scene.object(c.object_id), refs, tie)]


def _too_close(kind: str, a: SceneObject, b: SceneObject, refs: list[SceneObject], tie: float) -> bool:
    """Whether a positional word of ``kind`` cannot tell boxes ``a`` and ``b`` apart."""
    (_, ay, aw, ah), (_, by, bw, bh) = a.box_xywh, b.box_xywh
    if kind in ("leftmost", "rightmost"):
        return abs(a.center_xy[0] - b.center_xy[0]) < tie * min(aw, bw)
    if kind in ("top", "bottom"):
        return abs(a.center_xy[1] - b.center_xy[1]) < tie * min(ah, bh)
    if kind not in ("closest", "farthest"):
        return False
    if not refs:   # to the camera: the lower box bottom is nearer
        return abs((ay + ah) - (by + bh)) < tie * min(ah, bh)

    def dist(o: SceneObject) -> float:
        return min(((o.center_xy[0] - r.center_xy[0]) ** 2 + (o.center_xy[1] - r.center_xy[1]) ** 2) ** 0.5 for r in refs)
    return abs(dist(a) - dist(b)) < tie * min((aw * ah) ** 0.5, (bw * bh) ** 0.5)


def target_positionals(graph: LanguageGraph) -> list[Positional]:
    return [p for p in graph.positionals if p.node == graph.target]


def drop(cands: list[Candidate], ids: set[ObjectId] | frozenset[ObjectId]) -> list[Candidate]:
    """The candidates that are none of ``ids`` (nor have one of them as a duplicate)."""
    return [c for c in cands if c.object_id not in ids and not (set(c.duplicates) & ids)]


def narrow_to(cands: list[Candidate], ids: list[ObjectId]) -> list[Candidate]:
    """The candidates with these ids, in the order of ``ids``."""
    by_id = {c.object_id: c for c in cands}
    return [by_id[i] for i in ids if i in by_id]
