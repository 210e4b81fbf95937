"""Image scene graphs from detections: geometric relations and pixel attributes.

Relations come from 2-D box geometry alone (no depth, no learned predicates), each with a score in
0..1 that says how clearly the geometry shows it:

* ``on`` / ``under``: support. The subject's bottom edge lies near the top band of a wider object
  that is under most of its width. For surfaces people put things on (``support_names``: table,
  bed, couch, ...) the subject's bottom may lie anywhere in the surface's box, since photos look
  down on tables.
* ``in`` / ``contains``: containment. Most of the subject's box inside a much larger box of a
  container (or of an object of unknown kind). Inside a person or an animal this is read as
  ``in front of`` instead (occlusion).
* ``next to`` (side by side, small gap) and ``near`` (gap up to about one object size); the gap
  is measured relative to the geometric mean of the two objects' sizes.
* ``left of`` / ``right of`` and ``above`` / ``below``: by the dominant direction between centres,
  only for pairs no further apart than ``direction_gap`` object sizes.
* ``in front of`` / ``behind``: image-plane cues only: of two overlapping boxes, the one whose
  bottom edge is lower in the picture is taken to be nearer the camera (objects on a common
  floor or table). This is a guess, and scored low.

Sparsity, so the asker has a few telling relations to choose from: per pair of objects the
strongest ``max_relations_per_pair`` (default 2); a support or containment relation suppresses the
left/right/above/below ones of that pair, ``next to`` suppresses ``near``; each object keeps at
most ``max_relations_per_object`` relations as subject. Every kept relation is also stated from the
other side (``on`` -> ``under``, ``left of`` -> ``right of``, ``next to`` both ways) when
``inverse_relations`` is set, so the matcher finds it whichever object a command names first.

Attributes: basic colour names from the central part of the box in HSV (see :func:`colour_names`),
and ``big`` / ``small`` relative to the other objects of the same class (only when there are
several).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np

from perception.vision.camera import read_image
from perception.vision.detector import Detection, Detector, as_bgr
from perception.vision.fusion import make_detector
from perception.language.lexicon import everyday_names, normalise_name
from perception.scene import Relation, SceneGraph, SceneObject

__all__ = ["ImageGraphOptions", "build_scene_graph", "scene_from_image", "geometric_relations",
           "colour_names", "size_attributes", "default_detector", "INVERSE_PREDICATES", "BASIC_COLOURS"]

BASIC_COLOURS = ("white", "black", "gray", "red", "orange", "yellow", "green", "blue", "purple", "pink", "brown")
INVERSE_PREDICATES = {
    "on": "under", "under": "on", "in": "contains", "contains": "in", "left of": "right of",
    "right of": "left of", "above": "below", "below": "above", "in front of": "behind",
    "behind": "in front of", "next to": "next to", "near": "near",
}
_SUPPORT_NAMES = frozenset({
    "dining table", "table", "desk", "counter", "bed", "couch", "sofa", "bench", "chair", "shelf",
    "cabinet", "tray", "plate", "cutting board", "floor", "ground", "oven", "refrigerator", "microwave",
    "toilet", "sink", "suitcase", "laptop", "keyboard", "book", "towel", "table top",
})
_CONTAINER_NAMES = frozenset({
    "cup", "bowl", "vase", "sink", "box", "basket", "bag", "handbag", "backpack", "suitcase", "jar",
    "pot", "bucket", "refrigerator", "oven", "microwave", "drawer", "bottle", "wine glass", "glass",
    "mug", "bin", "trash can", "toilet", "bathtub", "car", "bus", "truck", "train", "boat", "room",
    "cabinet", "shelf", "pizza", "sandwich", "cake",
})
_OCCLUDER_NAMES = frozenset({
    "person", "man", "woman", "child", "boy", "girl", "cat", "dog", "horse", "sheep", "cow", "bird",
    "elephant", "bear", "zebra", "giraffe", "teddy bear", "tv", "laptop", "monitor", "book", "chair",
})
_DIRECTIONAL = {"left of", "right of", "above", "below"}


@dataclass(frozen=True)
class ImageGraphOptions:
    """Thresholds of :func:`build_scene_graph`; fractions are of box sizes unless named ``_px``."""

    support_overlap_min: float = 0.6     # share of the subject's width over the supporter
    support_width_ratio: float = 1.15    # supporter at least this much wider than the subject
    support_band_frac: float = 0.35      # subject's bottom within the top 35% of the supporter's height
    support_gap_frac: float = 0.2        # ... or up to 20% of the subject's height above its top
    support_height_ratio_max: float = 1.5  # on a support surface: subject at most 1.5x its height
    contain_frac: float = 0.85           # share of the subject's area inside the container
    contain_area_ratio: float = 0.6      # subject at most 60% of the container's area
    next_to_gap: float = 0.35            # gap / size for "next to" (with vertical overlap)
    near_gap: float = 1.0                # gap / size for "near"
    direction_gap: float = 1.5           # left/right/above/below only up to this gap / size
    front_overlap_min: float = 0.15      # overlap / smaller area for in front of / behind
    max_relations_per_pair: int = 2
    max_relations_per_object: int = 6
    inverse_relations: bool = True
    colour_center_frac: float = 0.5      # central 50% of width and height
    colour_min_frac: float = 0.3         # a colour must cover 30% of the central pixels
    max_colours: int = 2
    mask_colours: bool = True            # an instance mask (YOLO11n-seg) given: colours from its pixels, not the box's centre
    size_ratio: float = 1.6              # area vs the median of the others of its class
    support_names: frozenset = _SUPPORT_NAMES
    container_names: frozenset = _CONTAINER_NAMES
    occluder_names: frozenset = _OCCLUDER_NAMES

    def __post_init__(self) -> None:
        for name in ("support_overlap_min", "support_band_frac", "contain_frac", "contain_area_ratio",
                     "colour_center_frac", "colour_min_frac", "front_overlap_min"):
            v = getattr(self, name)
            if not 0.0 < v <= 1.0:
                raise ValueError(f"{name}: expected a value in (0, 1], got {v}")
        if self.max_relations_per_pair < 1 or self.max_relations_per_object < 1:
            raise ValueError("max_relations_per_pair / max_relations_per_object: expected at least 1")


def build_scene_graph(image_bgr: np.ndarray | None, detections: Sequence[Detection],
                      options: ImageGraphOptions | None = None, source: str = "",
                      image_id=None) -> SceneGraph:
    """Objects (ids 1..n in detection order) with colour/size attributes and geometric relations.

    ``image_bgr`` may be None (no colours then, and no image size unless detections imply one).
    """
    opts = options or ImageGraphOptions()
    image = as_bgr(image_bgr) if image_bgr is not None else None
    names = [normalise_name(d.class_name) or d.class_name for d in detections]
    boxes = [tuple(float(v) for v in d.box_xywh) for d in detections]
    sizes = size_attributes(names, boxes, opts.size_ratio)
    objects = []
    for i, (d, name, box) in enumerate(zip(detections, names, boxes)):
        mask = getattr(d, "mask", None) if opts.mask_colours else None
        attrs = (colour_names(image, box, opts, mask) if image is not None else ()) + sizes[i]
        objects.append(SceneObject(id=i + 1, name=name, box_xywh=box, attributes=attrs, aliases=everyday_names(name),
                                   score=round(float(d.score), 4)))
    relations = geometric_relations(objects, opts)
    size_wh = (int(image.shape[1]), int(image.shape[0])) if image is not None else None
    return SceneGraph(objects=tuple(objects), relations=tuple(relations), image_size_wh=size_wh,
                      image_id=image_id, source=source)


def scene_from_image(path_or_array: str | Path | np.ndarray, detector: Detector | None = None,
                     options: ImageGraphOptions | None = None) -> SceneGraph:
    """Read (when a path), detect (the packaged CenterNet unless given) and build the scene graph."""
    if isinstance(path_or_array, np.ndarray):
        image, source, image_id = path_or_array, "<array>", None
    else:
        image, source, image_id = read_image(path_or_array), str(path_or_array), Path(path_or_array).stem
    image = as_bgr(image)
    det = detector if detector is not None else default_detector()
    return build_scene_graph(image, det.detect(image), options, source=source, image_id=image_id)


_DEFAULT: list = []


def default_detector() -> Detector:
    """The default detector, loaded once per process: CenterNet and YOLO11n fused when set-up installed
    YOLO11n, else the packaged CenterNet alone (:func:`perception.vision.fusion.make_detector`)."""
    if not _DEFAULT:
        _DEFAULT.append(make_detector(None))
    return _DEFAULT[0]


# --- relations ---------------------------------------------------------------------------------
def geometric_relations(objects: Sequence[SceneObject], options: ImageGraphOptions | None = None) -> list[Relation]:
    """Scored geometric relations between every pair of objects, thinned as the module describes."""
    opts = options or ImageGraphOptions()
    chosen: list[tuple[float, object, str, object]] = []
    for i, a in enumerate(objects):
        for b in objects[i + 1:]:
            cands = _pair_candidates(a, b, opts)
            preds = {p for _, _, p, _ in cands}
            if preds & {"on", "under", "in", "contains"}:
                cands = [c for c in cands if c[2] not in _DIRECTIONAL]
            if "next to" in preds:
                cands = [c for c in cands if c[2] != "near"]
            cands.sort(key=lambda c: -c[0])
            for score, subj, pred, obj in cands[: opts.max_relations_per_pair]:
                chosen.append((score, subj, pred, obj))
                if opts.inverse_relations:
                    chosen.append((score, obj, INVERSE_PREDICATES[pred], subj))
    per_subject: dict[object, list] = {}
    for c in sorted(chosen, key=lambda c: -c[0]):
        per_subject.setdefault(c[1], []).append(c)
    order = {o.id: k for k, o in enumerate(objects)}
    out = []
    for subj in sorted(per_subject, key=lambda s: order[s]):
        for score, s, pred, o in per_subject[subj][: opts.max_relations_per_object]:
            out.append(Relation(subject_id=s, predicate=pred, object_id=o, score=round(score, 3)))
    return out


def _pair_candidates(a: SceneObject, b: SceneObject, opts: ImageGraphOptions) -> list[tuple[float, object, str, object]]:
    """(score, subject id, predicate, object id) for one unordered pair; one direction per fact."""
    out = []
    for s, o in ((a, b), (b, a)):
        sup = _support_score(s, o, opts)
        inside = _contain_score(s, o, opts)
        if inside > 0 and o.name in opts.occluder_names and o.name not in opts.container_names:
            out.append((0.3 + 0.3 * inside, s.id, "in front of", o.id))
        elif inside > 0 and o.name not in opts.support_names:
            out.append((0.6 + 0.4 * inside, s.id, "in", o.id))
        elif sup > 0:
            out.append((0.55 + 0.45 * sup, s.id, "on", o.id))
        elif (o.name in opts.support_names and s.name not in opts.support_names
              and _intersection(s.box_xywh, o.box_xywh) >= 0.8 * max(s.area_px, o.area_px)):
            out.append((0.5, s.id, "on", o.id))  # one box for both: a close-up of something on a table
    if any(p in ("on", "in") for _, _, p, _ in out):
        return out
    ax, ay, aw, ah = a.box_xywh
    bx, by, bw, bh = b.box_xywh
    size = max(1e-6, (max(aw * ah, 1e-6) * max(bw * bh, 1e-6)) ** 0.25)
    dx = max(0.0, max(ax, bx) - min(ax + aw, bx + bw))
    dy = max(0.0, max(ay, by) - min(ay + ah, by + bh))
    gap = math.hypot(dx, dy) / size
    v_overlap = _overlap_1d(ay, ah, by, bh) / max(1e-6, min(ah, bh))
    h_overlap = _overlap_1d(ax, aw, bx, bw) / max(1e-6, min(aw, bw))
    overlap = _intersection(a.box_xywh, b.box_xywh) / max(1e-6, min(a.area_px, b.area_px))
    if overlap >= 0.5:
        pass  # mostly one behind the other: neither "next to" nor "near"
    elif gap <= opts.next_to_gap and v_overlap >= 0.3:
        out.append((0.5 + 0.4 * (1 - gap / opts.next_to_gap), a.id, "next to", b.id))
    elif gap <= opts.near_gap:
        out.append((0.3 + 0.3 * (1 - gap / opts.near_gap), a.id, "near", b.id))
    if overlap >= opts.front_overlap_min and not any(p == "in front of" for _, _, p, _ in out):
        front, back = (a, b) if ay + ah >= by + bh else (b, a)
        diff = abs((ay + ah) - (by + bh)) / max(1e-6, min(ah, bh))
        if diff > 0.05:
            out.append((0.25 + 0.25 * min(1.0, diff) * min(1.0, overlap), front.id, "in front of", back.id))
    if gap <= opts.direction_gap:
        (acx, acy), (bcx, bcy) = a.center_xy, b.center_xy
        ddx, ddy = bcx - acx, bcy - acy
        closeness = 1 - gap / (opts.direction_gap + 1e-6)
        if abs(ddx) >= abs(ddy) and h_overlap <= 0.5:
            clarity = abs(ddx) / (abs(ddx) + abs(ddy) + 1e-6)
            out.append((0.2 + 0.25 * clarity + 0.15 * closeness, a.id, "left of" if ddx > 0 else "right of", b.id))
        elif abs(ddy) > abs(ddx) and v_overlap <= 0.25:
            clarity = abs(ddy) / (abs(ddx) + abs(ddy) + 1e-6)
            out.append((0.2 + 0.25 * clarity + 0.15 * closeness, a.id, "above" if ddy > 0 else "below", b.id))
    return out


def _support_score(s: SceneObject, o: SceneObject, opts: ImageGraphOptions) -> float:
    """0 when ``s`` is not on ``o``; else up to 1 for a bottom edge right at ``o``'s top."""
    sx, sy, sw, sh = s.box_xywh
    ox, oy, ow, oh = o.box_xywh
    if ow < opts.support_width_ratio * sw or _overlap_1d(sx, sw, ox, ow) < opts.support_overlap_min * sw:
        return 0.0
    bottom = sy + sh
    low = oy - opts.support_gap_frac * sh
    if o.name in opts.support_names and sh <= opts.support_height_ratio_max * oh:
        high = oy + oh + opts.support_gap_frac * sh * 0.5  # anywhere on a table seen from above
    else:
        high = oy + opts.support_band_frac * oh
    if not low <= bottom <= high or sy >= oy + oh:
        return 0.0
    if sy + 0.5 * sh > oy + oh:
        return 0.0
    reach = max(1e-6, max(oy - low, opts.support_band_frac * oh))
    return max(0.1, 1.0 - abs(bottom - oy) / (reach * 2.0))


def _contain_score(s: SceneObject, o: SceneObject, opts: ImageGraphOptions) -> float:
    if s.area_px <= 0 or s.area_px > opts.contain_area_ratio * o.area_px:
        return 0.0
    inside = _intersection(s.box_xywh, o.box_xywh) / s.area_px
    if inside < opts.contain_frac:
        return 0.0
    return (inside - opts.contain_frac) / (1.0 - opts.contain_frac + 1e-6) * 0.5 + 0.5


def _overlap_1d(a0: float, alen: float, b0: float, blen: float) -> float:
    return max(0.0, min(a0 + alen, b0 + blen) - max(a0, b0))


def _intersection(a, b) -> float:
    return _overlap_1d(a[0], a[2], b[0], b[2]) * _overlap_1d(a[1], a[3], b[1], b[3])


# --- attributes --------------------------------------------------------------------------------
def colour_names(image_bgr: np.ndarray, box_xywh: Sequence[float],
                 options: ImageGraphOptions | None = None, mask=None) -> tuple[str, ...]:
    """Basic colour names covering at least ``colour_min_frac`` of the box's central region.

    Pixels are named in HSV (hue in degrees, saturation and value 0-1): value < 0.22 black;
    saturation < 0.22 (or < 0.3 when dark) white (value > 0.78) or gray; otherwise by hue: red
    < 12 or >= 340, orange < 40, yellow < 70, green < 165, blue < 255, purple < 315, pink < 340;
    light low-saturation red is pink, and dark orange/red-orange/dark yellow (hue 12-60, value < 0.6)
    brown. The most common names come first, at most ``max_colours``. With an instance ``mask``
    (:class:`perception.vision.yolo.InstanceMask`) of enough pixels, its pixels are named instead
    (a red cup on a white table: the table's pixels in the cup's box no longer count).
    """
    opts = options or ImageGraphOptions()
    region = _mask_pixels(image_bgr, mask) if mask is not None else None
    if region is None:
        region = _central_region(image_bgr, box_xywh, opts.colour_center_frac)
    if region is None:
        return ()
    hsv = cv2.cvtColor(region, cv2.COLOR_BGR2HSV_FULL).reshape(-1, 3).astype(np.float32)
    hue, sat, val = hsv[:, 0] * (360.0 / 256.0), hsv[:, 1] / 255.0, hsv[:, 2] / 255.0
    labels = np.full(hue.shape, -1, np.int16)
    idx = {n: k for k, n in enumerate(BASIC_COLOURS)}
    chroma = (sat >= 0.22) & ~((val < 0.45) & (sat < 0.3))
    bins = [(0, 12, "red"), (12, 40, "orange"), (40, 70, "yellow"), (70, 165, "green"), (165, 255, "blue"),
            (255, 315, "purple"), (315, 340, "pink"), (340, 361, "red")]
    for lo, hi, name in bins:
        labels[chroma & (hue >= lo) & (hue < hi)] = idx[name]
    reddish = (hue < 12) | (hue >= 330)
    labels[chroma & reddish & (sat < 0.5) & (val > 0.75)] = idx["pink"]
    labels[chroma & (hue >= 12) & (hue < 60) & (val < 0.6)] = idx["brown"]
    labels[chroma & reddish & (val < 0.45) & (sat < 0.75)] = idx["brown"]
    labels[~chroma & (val > 0.78)] = idx["white"]
    labels[~chroma & (val <= 0.78)] = idx["gray"]
    labels[val < 0.22] = idx["black"]
    counts = np.bincount(labels[labels >= 0], minlength=len(BASIC_COLOURS)) / float(len(labels))
    order = [k for k in np.argsort(-counts) if counts[k] >= opts.colour_min_frac]
    return tuple(BASIC_COLOURS[k] for k in order[: opts.max_colours])


def _mask_pixels(image: np.ndarray, mask, min_px: int = 16) -> np.ndarray | None:
    """The image's pixels under the mask as an N x 1 x 3 array; None when the mask has too few."""
    bits = mask.box_pixels()
    x0, y0 = mask.origin_xy
    crop = image[y0:y0 + bits.shape[0], x0:x0 + bits.shape[1]]
    bits = bits[:crop.shape[0], :crop.shape[1]]
    if int(bits.sum()) < min_px:
        return None
    return crop[bits].reshape(-1, 1, 3)


def _central_region(image: np.ndarray, box: Sequence[float], frac: float) -> np.ndarray | None:
    x, y, w, h = (float(v) for v in box)
    cx, cy = x + w / 2.0, y + h / 2.0
    hw, hh = max(1.0, w * frac / 2.0), max(1.0, h * frac / 2.0)
    H, W = image.shape[:2]
    x1, x2 = int(max(0, math.floor(cx - hw))), int(min(W, math.ceil(cx + hw)))
    y1, y2 = int(max(0, math.floor(cy - hh))), int(min(H, math.ceil(cy + hh)))
    if x2 <= x1 or y2 <= y1:
        return None
    return image[y1:y2, x1:x2]


def size_attributes(names: Sequence[str], boxes: Sequence[Sequence[float]], ratio: float = 1.6) -> list[tuple[str, ...]]:
    """``("big",)`` / ``("small",)`` per object when its area is ``ratio`` times above / below the
    median area of the other objects of its class; nothing for a class seen once."""
    out: list[tuple[str, ...]] = [() for _ in names]
    areas = [max(0.0, b[2]) * max(0.0, b[3]) for b in boxes]
    for name in set(names):
        members = [i for i, n in enumerate(names) if n == name]
        if len(members) < 2:
            continue
        for i in members:
            others = float(np.median([areas[j] for j in members if j != i]))
            if others > 0 and areas[i] >= ratio * others:
                out[i] = ("big",)
            elif others > 0 and areas[i] * ratio <= others:
                out[i] = ("small",)
    return out
