"""The scene graph model shared by loaders, detectors, the matcher and the asker.

Boxes are in image pixels as ``(x, y, w, h)`` with ``x, y`` the top-left corner.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence, TypeVar, Union

ObjectId = Union[int, str]
BoxXYWH = tuple[float, float, float, float]


@dataclass(frozen=True)
class SceneObject:
    """One object (node) of an image scene graph."""

    id: ObjectId
    name: str
    box_xywh: BoxXYWH
    attributes: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()
    score: float | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """The name first, then every alias."""
        return (self.name, *[a for a in self.aliases if a != self.name])

    @property
    def center_xy(self) -> tuple[float, float]:
        x, y, w, h = self.box_xywh
        return (x + w / 2.0, y + h / 2.0)

    @property
    def area_px(self) -> float:
        return max(0.0, self.box_xywh[2]) * max(0.0, self.box_xywh[3])


@dataclass(frozen=True)
class Relation:
    """A directed edge ``subject --predicate--> object`` between two scene objects."""

    subject_id: ObjectId
    predicate: str
    object_id: ObjectId
    score: float | None = None


@dataclass(frozen=True)
class SceneGraph:
    """Objects, relations between them, and the size of the image they were seen in."""

    objects: tuple[SceneObject, ...]
    relations: tuple[Relation, ...] = ()
    image_size_wh: tuple[int, int] | None = None
    image_id: ObjectId | None = None
    source: str = ""
    _index: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)
    _edges: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        self._index.update({o.id: o for o in self.objects})
        for r in self.relations:
            self._edges.setdefault(r.subject_id, []).append(r)
            if r.object_id != r.subject_id:
                self._edges.setdefault(r.object_id, []).append(r)

    def object(self, object_id: ObjectId) -> SceneObject:
        try:
            return self._index[object_id]
        except KeyError:
            raise KeyError(f"no object with id {object_id!r} in the scene") from None

    def has(self, object_id: ObjectId) -> bool:
        return object_id in self._index

    def relations_of(self, object_id: ObjectId) -> tuple[Relation, ...]:
        """Every relation in which the object is the subject or the object (indexed, in scene order)."""
        return tuple(self._edges.get(object_id, ()))

    def names(self) -> list[str]:
        """Distinct object names in scene order."""
        seen: dict[str, None] = {}
        for o in self.objects:
            seen.setdefault(o.name, None)
        return list(seen)

    def vocabulary(self) -> set[str]:
        """Every word of every name, alias, attribute and predicate (for speech biasing)."""
        words: set[str] = set()
        for o in self.objects:
            for text in (*o.names, *o.attributes):
                words.update(text.split())
        for r in self.relations:
            words.update(r.predicate.split())
        return words


def iou(a: BoxXYWH, b: BoxXYWH) -> float:
    """Intersection over union of two ``(x, y, w, h)`` boxes."""
    ax2, ay2 = a[0] + a[2], a[1] + a[3]
    bx2, by2 = b[0] + b[2], b[1] + b[3]
    iw = min(ax2, bx2) - max(a[0], b[0])
    ih = min(ay2, by2) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    union = a[2] * a[3] + b[2] * b[3] - inter
    return inter / union if union > 0 else 0.0


_T = TypeVar("_T")


def merge_overlapping(items: Sequence[_T], box_of: Callable[[_T], BoxXYWH], same: Callable[[_T, _T], bool],
                      iou_min: float) -> list[tuple[_T, list[_T]]]:
    """Greedy merge in the given order (best first): an item whose box overlaps a kept item's by
    IoU >= ``iou_min`` and that is ``same(item, kept)`` joins the first such kept item.
    Returns each kept item with the items merged into it. Duplicate annotations of one object
    (``dialogue``) and duplicate detections of one class (``perception.vision.detector``) both use it."""
    if len(items) > _VECTOR_FROM:
        return _merge_overlapping_np(items, box_of, same, iou_min)
    kept: list[tuple[_T, list[_T]]] = []
    for item in items:
        box = box_of(item)
        for k, merged in kept:
            if iou(box, box_of(k)) >= iou_min and same(item, k):
                merged.append(item)
                break
        else:
            kept.append((item, []))
    return kept


_VECTOR_FROM = 24     # more items than this: the overlaps with every kept item at once (numpy)
_ROWS = 512           # IoU matrix rows computed at once (512 x n float64)


def _merge_overlapping_np(items, box_of, same, iou_min):
    """:func:`merge_overlapping` with every pair's IoU computed at once (numpy), by the same formula
    as :func:`iou` (so the same merges): 300 raw detections take a few milliseconds, not the 50-80
    ms of pairwise calls."""
    import numpy as np  # on first use: the greeting does not wait for numpy

    b = np.asarray([tuple(box_of(i)) for i in items], dtype=np.float64).reshape(-1, 4)
    x1, y1 = b[:, 0], b[:, 1]
    x2, y2 = x1 + b[:, 2], y1 + b[:, 3]
    area = b[:, 2] * b[:, 3]
    kept_at = np.empty(len(items), dtype=np.intp)
    kept: list = []
    for start in range(0, len(items), _ROWS):     # rows of the IoU matrix, a block at a time
        rows = slice(start, min(start + _ROWS, len(items)))
        iw = np.minimum(x2[rows, None], x2[None, :]) - np.maximum(x1[rows, None], x1[None, :])
        ih = np.minimum(y2[rows, None], y2[None, :]) - np.maximum(y1[rows, None], y1[None, :])
        inter = iw * ih
        union = area[rows, None] + area[None, :] - inter
        with np.errstate(divide="ignore", invalid="ignore"):
            close = np.where((iw > 0) & (ih > 0) & (union > 0), inter / union, 0.0) >= iou_min
        for j in range(rows.start, rows.stop):
            item = items[j]
            n = len(kept)
            for pos in (np.flatnonzero(close[j - start, kept_at[:n]]) if n else ()):
                if same(item, kept[pos][0]):
                    kept[pos][1].append(item)
                    break
            else:
                kept_at[n] = j
                kept.append((item, []))
    return kept


def describe_scene(scene: SceneGraph, limit: int = 12) -> list[str]:
    """Short human labels for what is in the scene ("a cup", "three plates")."""
    counts: dict[str, int] = {}
    for o in scene.objects:
        counts[o.name] = counts.get(o.name, 0) + 1
    out = []
    for name, n in list(counts.items())[:limit]:
        out.append(f"{_article(name)} {name}" if n == 1 else f"{_number_word(n)} {plural(name)}")
    return out


_PLURALS = {"man": "men", "woman": "women", "person": "people", "child": "children", "foot": "feet", "mouse": "mice",
            "knife": "knives", "shelf": "shelves", "leaf": "leaves", "tooth": "teeth", "sheep": "sheep", "fish": "fish"}


def plural(name: str) -> str:
    """English plural of a (normalised) name's last word: "wine glass" -> "wine glasses"."""
    head, _, last = name.rpartition(" ")
    if last in _PLURALS:
        p = _PLURALS[last]
    elif last.endswith(("s", "x", "z", "ch", "sh")):
        p = last if last in ("glasses", "pants", "jeans", "clothes", "shorts", "scissors") else last + "es"
    elif last.endswith("y") and last[-2:-1] not in "aeiou":
        p = last[:-1] + "ies"
    else:
        p = last + "s"
    return f"{head} {p}" if head else p


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def _number_word(n: int) -> str:
    words = ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"]
    return words[n] if n < len(words) else str(n)

