"""The ask module: phrase candidates so a person can tell them apart (Algorithm 3), and build the
questions: a choice among up to four options, a yes/no validation, or a clear "not found"."""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, replace

from perception.language.lexicon import canonical_colour
from perception.scene import ObjectId, Relation, SceneGraph, SceneObject, describe_scene, plural
from perception.language.vocabulary import with_article

__all__ = ["Option", "find_relation", "describe", "phrase_options", "choice_question", "validation_question",
           "not_found_message", "join_or", "group_options", "group_question"]

# how an edge reads from its object's side ("plate on table" -> the table "under the plate")
_INVERSE = {"on": "under", "on top of": "under", "under": "on", "above": "below", "below": "above",
            "next to": "next to", "near": "near", "beside": "beside", "by": "by", "in": "holding",
            "inside": "holding", "left of": "right of", "right of": "left of", "in front of": "behind",
            "behind": "in front of", "against": "against", "wearing": "worn by", "wears": "worn by",
            "holding": "held by", "has": "belonging to", "with": "with", "sitting on": "under",
            "parked on": "under", "along": "along", "at": "at"}


# how a predicate reads inside a noun phrase ("the building has the window" -> "with the window")
_SAY = {"has": "with", "have": "with", "wears": "wearing", "wear": "wearing", "holds": "holding", "carries": "carrying",
        "is on": "on", "are on": "on", "is in": "in", "sits on": "sitting on", "contains": "containing",
        "belonging to": "of", "are fully": "with", "have been": "with", "says": "saying"}


@dataclass(frozen=True)
class Option:
    """One option of a question: the candidate object and how it was named. A group option
    ("the gray one" among 17 bottles) lists every object it stands for in ``members``."""

    object_id: ObjectId
    text: str
    members: tuple[ObjectId, ...] = ()

    @property
    def ids(self) -> tuple[ObjectId, ...]:
        return self.members or (self.object_id,)


def _signature(rel: Relation, oid: ObjectId, scene: SceneGraph) -> tuple[str, str] | None:
    """An edge as seen from one of its ends: (predicate, the other object's name)."""
    if rel.subject_id == oid:
        return (rel.predicate, scene.object(rel.object_id).name)
    inverse = _INVERSE.get(rel.predicate)
    if inverse is None:
        return None
    return (inverse, scene.object(rel.subject_id).name)


def find_relation(candidates: list[ObjectId], scene: SceneGraph) -> dict[ObjectId, tuple[str, str] | None]:
    """Algorithm 3: for each candidate, the edge it shares least with the other candidates."""
    return _find_relation(candidates, scene)[0]


def _find_relation(candidates: list[ObjectId], scene: SceneGraph) -> tuple[dict, Counter]:
    edges: dict[ObjectId, list[tuple[str, str]]] = {}
    for oid in candidates:
        sigs = []
        for r in scene.relations_of(oid):
            s = _signature(r, oid, scene)
            if s is not None and s[1] != scene.object(oid).name and s not in sigs:
                sigs.append(s)
        edges[oid] = sigs
    counts = Counter(s for sigs in edges.values() for s in sigs)
    out: dict[ObjectId, tuple[str, str] | None] = {}
    for oid, sigs in edges.items():
        # least shared first; then subject-side edges (they read naturally); then scene order
        out[oid] = min(sigs, key=lambda s: (counts[s], s[0] in ("has", "with", "belonging to"))) if sigs else None
    return out, counts


def _colour(obj: SceneObject) -> str | None:
    for a in obj.attributes:
        if canonical_colour(a):
            return a
    return None


def _position_word(obj: SceneObject, others: list[SceneObject]) -> str:
    xs = sorted(o.center_xy[0] for o in others)
    x = obj.center_xy[0]
    if len(xs) >= 2 and x == xs[0]:
        return "on the left"
    if len(xs) >= 2 and x == xs[-1]:
        return "on the right"
    return "in the middle"


def describe(obj: SceneObject, relation: tuple[str, str] | None, with_attribute: bool = True) -> str:
    attr = _colour(obj) or (obj.attributes[0] if obj.attributes else None)
    words = ["the"]
    if with_attribute and attr and attr not in obj.name:
        words.append(attr)
    words.append(obj.name)
    if relation is not None:
        words.extend([_SAY.get(relation[0], relation[0]), "the", relation[1]])
    return " ".join(words)


def phrase_options(candidates: list[ObjectId], scene: SceneGraph,
                   relations: dict[ObjectId, Relation | None] | None = None) -> list[Option]:
    """Distinct phrases for the candidates: attribute + name + least-shared relation (Algorithm 3),
    then, where two still read alike, the image position ("on the left")."""
    chosen, counts = _find_relation(candidates, scene)
    if relations:  # the edge that matched the command, when no other candidate shares it
        for oid, rel in relations.items():
            if rel is not None and oid in chosen:
                sig = _signature(rel, oid, scene)
                if sig is not None and counts[sig] <= 1:
                    chosen[oid] = sig
    objs = {oid: scene.object(oid) for oid in candidates}
    texts = {oid: describe(objs[oid], chosen[oid]) for oid in candidates}
    dup = Counter(texts.values())
    groups = {t: [objs[o] for o in candidates if texts[o] == t] for t, n in dup.items() if n > 1}
    for oid in candidates:
        if texts[oid] in groups:
            texts[oid] = f"{texts[oid]} {_position_word(objs[oid], groups[texts[oid]])}"
    dup = Counter(texts.values())
    for i, oid in enumerate(candidates):
        if dup[texts[oid]] > 1:
            texts[oid] = f"{texts[oid]} (number {i + 1})"
    return [Option(oid, texts[oid]) for oid in candidates]


def join_or(items: list[str]) -> str:
    if len(items) <= 1:
        return "".join(items)
    if len(items) == 2:
        return f"{items[0]} or {items[1]}"
    return ", ".join(items[:-1]) + f", or {items[-1]}"


def _head(missing: str | None, lead: str | None) -> str:
    """ "I can't see a banana. " and the lead ("I can't see a yellow cup."), before the question."""
    head = f"I can't see {_a(missing)}. " if missing else ""
    return head + lead + " " if lead else head


def choice_question(options: list[Option], total: int, missing: str | None = None, lead: str | None = None,
                    then: bool = False) -> str:
    """ "Do you mean A, B, or C?"; ``then``: the options are the next tier after a "none of them"."""
    head = _head(missing, lead)
    more = f"I can see {total} that could fit. " if total > len(options) else ""
    tail = " Or none of them?" if total > len(options) else ""
    ask = "Then do you mean" if then and not head and not more else "Do you mean"
    return f"{head}{more}{ask} {join_or([o.text for o in options])}?{tail}"


def validation_question(option: Option, missing: str | None = None, lead: str | None = None,
                        then: bool = False) -> str:
    head = _head(missing, lead)
    return f"{head}{'Then do you mean' if then and not head else 'Do you mean'} {option.text}?"


LIKELY_LISTED = 6   # the last-resort list after a belief: the likely objects first, this many names


def not_found_message(name: str | None, scene: SceneGraph, rejected: bool = False,
                      likely: tuple[ObjectId, ...] = ()) -> str:
    """ "I can't see a wrench. I can see: ..."; ``likely``: the objects a belief makes likely, best
    first: they lead the list, and it stops at :data:`LIKELY_LISTED` names."""
    if not scene.objects:
        return f"I can't see {_a(name)}: I can't see any objects here." if name else "I can't see any objects here."
    if likely:
        first = [scene.object(o) for o in likely if scene.has(o)]
        rest = [o for o in scene.objects if o.id not in set(likely)]
        seen = ", ".join(describe_scene(replace(scene, objects=tuple(first + rest)), limit=LIKELY_LISTED))
    else:
        seen = ", ".join(describe_scene(scene, limit=10))
    if rejected:
        what = f"Then I can't find the {name}." if name else "Then I can't find it."
    else:
        what = f"I can't see {_a(name)}." if name else "I couldn't find what you mean."
    return f"{what} I can see: {seen}."


def _a(name: str | None) -> str:
    return with_article(name) if name else "that"


def group_options(candidates: list[ObjectId], scene: SceneGraph,
                  max_groups: int) -> tuple[str, list[Option]] | None:
    """Split many candidates into a few groups a person can pick from: by colour when every
    candidate has one and there are 2..max_groups colours, else into left / middle / right.
    Returns what the groups go by ("colour" or "position") and the group options."""
    objs = [scene.object(i) for i in candidates]
    colours = [canonical_colour(_colour(o) or "") for o in objs]
    if all(colours) and 2 <= len(set(colours)) <= max_groups:
        order = list(dict.fromkeys(colours))
        return "colour", [Option(candidates[colours.index(c)], f"the {c} one",
                                 tuple(i for i, k in zip(candidates, colours) if k == c)) for c in order]
    if len(objs) < 3:
        return None
    ranked = sorted(zip(candidates, objs), key=lambda io: io[1].center_xy[0])
    n = len(ranked)
    cuts = [ranked[: n // 3], ranked[n // 3: n - n // 3], ranked[n - n // 3:]]
    names = ["the one on the left", "the one in the middle", "the one on the right"]
    return "position", [Option(part[0][0], name, tuple(i for i, _ in part)) for part, name in zip(cuts, names) if part]


def group_question(by: str, options: list[Option], total: int, name: str, missing: str | None = None,
                   lead: str | None = None) -> str:
    head = _head(missing, lead)
    what = plural(name) if name else "things that could fit"
    ask = "Which colour is it" if by == "colour" else "Which one is it"
    return f"{head}I can see {total} {what}. {ask}: {join_or([o.text for o in options])}?"
