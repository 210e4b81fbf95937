"""A second, harder look at a frame for what the person names.

The scene graph of a frame is built once as usual (detector at its threshold). When a command
names something the graph lacks, or holds fewer times than the command implies ("the leftmost
cup" implies two), :class:`SecondLook` looks again for that thing only:

* a **detector class** (the noun or its everyday names: "mug" -> cup, "sofa" -> couch): the
  frame's raw peaks of that class down to ``LookOptions.score_min``, voted over the frames when
  there are several, plus that class on a grid of overlapping tiles at ``tile_score_min``. Only
  the named class gets the lower threshold, so the graph does not fill with junk.
* **anything else** ("lamp", "pillow", "curtain"): class-agnostic proposals (the detector's raw
  boxes on the frame and the tiles, duplicates removed, best first, at most ``max_crops``) are
  classified once per frame by the ImageNet classifier (:mod:`perception.vision.classifier`); boxes whose
  classes that are WordNet kin of the noun hold at least ``kin_prob_min`` of the probability are
  added, named as the person named them.
* a noun neither can recognise is reported as **unknown**, so the dialogue can say so honestly.

Added objects get colours, sizes and geometric relations like any detection (the graph is rebuilt
with the old objects keeping their ids). :class:`LookResult` says what was added and why; the
engine logs it. Everything expensive (peaks, tiles, crops) is computed at most once per frame.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Protocol, Sequence, runtime_checkable

import numpy as np

from perception.vision.classifier import RegionClassifier, imagenet_kin
from perception.vision.detector import Detection, DetectorOptions, as_bgr, coco_class_names, merge_detections
from perception.vision.image_graph import ImageGraphOptions, build_scene_graph
from perception.language_graph import LanguageGraph
from perception.language.lexicon import (GENERIC_NOUNS, REGION_NOUNS, canonical_colour, everyday_names, hypernym_covers,
                      normalise_name, synonyms_of)
from perception.language.words import Words, default_words
from perception.vision.proposals import class_agnostic, fuse_views, peaks, select, tile_peaks, vote
from perception.scene import SceneGraph, SceneObject, iou, merge_overlapping

__all__ = ["LookOptions", "LookResult", "SceneLooker", "FrameEvidence", "SecondLook", "Request",
           "requests_from", "detector_classes_for"]


@dataclass(frozen=True)
class LookOptions:
    """How hard the second look tries (echoed in every log entry)."""

    enabled: bool = True
    score_min: float = 0.1           # a named class the graph holds: full-frame peaks down to this score
    tiles: int = 2                   # tile grid (n x n) for named classes and proposals; 0: none
    tile_overlap: float = 0.25
    tile_score_min: float = 0.15     # ... and tile peaks down to this
    fuse_iou: float = 0.5            # a full-frame and a tile box of the class this close are one object
                                     # (score-weighted mean box, noisy-or score); 1.0: best box only
    absent_score_min: float = 0.3    # a named class the graph lacks: full frame and tiles need this,
    agree_score_min: float = 0.15    # ... or this, in the full frame and a tile alike (two views agree), or
                                     # found by each of two fused detectors (on the 20 COCO photos, peaks
                                     # >= 0.15 of classes a frame lacks: right 0.30 (10 of 33) when both
                                     # detectors found them, 0.11 when a frame and a tile did, 0.08 all)
    verify: bool = True              # ... or down to score_min when the ImageNet classifier confirms it:
    verify_max: int = 3              # ... at most this many crops per class
    verify_prob_min: float = 0.2     # ... the share of its probability on the class's ImageNet kin. Calibrated on
                                     # 291 weak peaks (0.1-0.3) of the COCO photos: confirmed ones are right
                                     # 0.50 / 0.58 / 0.72 of the time at 0.1 / 0.2 / 0.3 (all weak peaks: 0.24);
                                     # 0.2 is the lowest share as precise as the detector at its own threshold
    max_added_per_class: int = 4
    classifier: bool = False         # ImageNet classifier on proposals for nouns beyond the detector's classes
                                     # (measured: it did not raise success on suites/photos.jsonl, so it is opt-in)
    max_crops: int = 8               # proposals classified per frame for nouns beyond the classes
    kin_prob_min: float = 0.2        # share of the classifier's probability on the noun's kin
    vote_share: float = 0.5          # several frames: seen in at least this share
    when: str = "always"             # "always": the target's detector class is always looked for again,
                                     # landmarks ("on the table") when the graph holds fewer than the
                                     # command implies; "fewer": that rule for every noun

    def __post_init__(self) -> None:
        for name in ("score_min", "tile_score_min", "absent_score_min", "agree_score_min", "kin_prob_min",
                     "verify_prob_min", "fuse_iou"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"second look {name}: expected a value in 0..1, got {v}")
        if self.when not in ("always", "fewer"):
            raise ValueError(f"when: expected 'always' or 'fewer', got {self.when!r}")
        if self.tiles < 0 or self.max_crops < 0 or self.max_added_per_class < 1:
            raise ValueError("tiles / max_crops: expected >= 0, max_added_per_class >= 1")

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Request:
    """One noun of a command: how many of it the command implies, and the colours it gives."""

    noun: str
    need: int = 1
    colours: tuple[str, ...] = ()
    target: bool = False             # the thing the person wants (not a landmark such as "the table")


@dataclass(frozen=True)
class LookResult:
    scene: SceneGraph
    added: tuple[SceneObject, ...] = ()
    unknown: tuple[str, ...] = ()
    log: dict = field(default_factory=dict)


@runtime_checkable
class SceneLooker(Protocol):
    def look_again(self, graph: LanguageGraph, scene: SceneGraph) -> LookResult:
        """Look again for what ``graph`` names; return the (possibly) richer scene and what it added."""
        ...


def requests_from(graph: LanguageGraph) -> list[Request]:
    """The nouns worth looking for: every node's head noun, generic and region words left out."""
    out: dict[str, Request] = {}
    positional = {p.node for p in graph.positionals}
    for i, node in enumerate(graph.nodes):
        noun = normalise_name(node.name)
        if not noun or noun in GENERIC_NOUNS or (noun in REGION_NOUNS and i != graph.target):
            continue
        need = 2 if i in positional else 1
        colours = tuple(c for c in (canonical_colour(a) for a in node.attributes) if c)
        prev = out.get(noun)
        if prev is None or need > prev.need or i == graph.target:
            out[noun] = Request(noun, max(need, prev.need if prev else 1), colours, i == graph.target)
    return list(out.values())


def detector_classes_for(noun: str, class_names: Sequence[str], wordnet=None) -> tuple[str, ...]:
    """Detector classes a person saying ``noun`` means: the class itself or one of its everyday names;
    when none is, and ``wordnet`` (WordNet's tables) is given, the classes the noun's most frequent
    sense is a kind of, as the matcher takes an armchair for a chair ("armchair" -> chair, "sedan" ->
    car, "duck" -> bird), never a person for a word that also names a made thing ("speaker", "pitcher")."""
    noun = normalise_name(noun)
    found = []
    for c in class_names:
        names = {normalise_name(c), *everyday_names(c)}
        if noun in names or (synonyms_of(noun) & names and noun not in ("dish",)):
            found.append(c)
    if found or wordnet is None:
        return tuple(found)
    return _classes_of_kind(noun, class_names, wordnet)


def _classes_of_kind(noun: str, class_names: Sequence[str], wordnet) -> tuple[str, ...]:
    """The classes whose name (in its senses as an object's name) the noun's first sense is a kind of."""
    first = wordnet.senses(noun, things_only=False, limit=1)
    if not first:
        return ()
    kinds = [c for c in class_names if wordnet.is_kind_of(noun, c, noun_senses=first, other_senses=wordnet.name_senses(c))]
    if "person" in kinds and any(wordnet.lexname(i) == "noun.artifact" for i in wordnet.senses(noun, things_only=False, limit=3)):
        kinds.remove("person")
    return tuple(kinds)


class FrameEvidence:
    """One frame (or a few consecutive ones) and what the detector and classifier say about it.

    ``frames``: BGR images, the last one is the picture (colours, tiles, crops). The scene of the
    frame (:attr:`detections`) is the detector at ``detector_options``, voted over the frames.
    Peaks, tiles and classified proposals are computed on first use and kept.
    """

    def __init__(self, frames: Sequence[np.ndarray], detector, detector_options: DetectorOptions | None = None,
                 options: LookOptions = LookOptions(), classifier_factory: Callable[[], object] | None = None,
                 words: Words | None = None) -> None:
        if not frames:
            raise ValueError("FrameEvidence: expected at least one frame, got none")
        self.frames = [as_bgr(f) for f in frames]
        self.image = self.frames[-1]
        self.detector = detector
        self.detector_options = detector_options or getattr(detector, "options", DetectorOptions())
        self.options = options
        self.words = words if words is not None else default_words()   # WordNet for kin of a class
        self.class_names = tuple(getattr(detector, "class_names", None) or coco_class_names())
        self._classifier_factory = classifier_factory
        self._peaks = [peaks(detector, f) for f in self.frames]
        self.detections = vote([select(p, self.detector_options) for p in self._peaks], options.vote_share)
        self._tiles: list[Detection] | None = None
        self._proposals: list[tuple[float, float, float, float]] | None = None
        self._crop_probs: dict[tuple, np.ndarray] = {}
        self.crops_classified = 0
        self.confirmed: set[tuple] = set()   # boxes of weak peaks the classifier confirmed
        self.timings_s: dict[str, float] = {}

    @property
    def size_wh(self) -> tuple[int, int]:
        return int(self.image.shape[1]), int(self.image.shape[0])

    def tiles(self) -> list[Detection]:
        if self._tiles is None:
            t0 = time.perf_counter()
            tiler = getattr(self.detector, "tile_detector", self.detector)  # fused: CenterNet alone on tiles
            self._tiles = tile_peaks(tiler, self.image, self.options.tiles, self.options.tile_overlap) \
                if self.options.tiles >= 2 else []
            self.timings_s["tiles"] = round(time.perf_counter() - t0, 4)
        return self._tiles

    def class_candidates(self, class_name: str, present: bool = True) -> list[Detection]:
        """The named class below the usual threshold: voted full-frame peaks plus tiles. A class the
        frame's graph lacks (``present`` False) needs ``absent_score_min``: a class seen nowhere in the
        frame is more likely not there ("the banana" when there is none) than one seen once already."""
        o = self.options
        full_min, tile_min = (o.score_min, o.tile_score_min) if present else (o.absent_score_min, o.absent_score_min)
        low = vote([[d for d in p if d.class_name == class_name and d.score >= full_min] for p in self._peaks],
                   o.vote_share)
        tiled = [d for d in self.tiles() if d.class_name == class_name and d.score >= tile_min]
        found = merge_detections(fuse_views([low, tiled], o.fuse_iou), self.detector_options.merge_iou)
        if not present:
            found = merge_detections(found + self._agreed(class_name), self.detector_options.merge_iou)
        if not present and o.verify and o.verify_max > 0:
            confirmed = self._verified(class_name, found)
            self.confirmed |= {tuple(d.box_xywh) for d in confirmed}
            found += confirmed
        return found

    def _agreed(self, class_name: str) -> list[Detection]:
        """Weak peaks of the class seen by both the full frame and a tile (IoU >= 0.5), box averaged,
        or found by every detector of a fused one (:meth:`found_by_all`)."""
        m = self.options.agree_score_min
        full = [d for d in self._peaks[-1] if d.class_name == class_name and d.score >= m]
        tiled = [d for d in self.tiles() if d.class_name == class_name and d.score >= m]
        out = [d for d in full if self.found_by_all(d)]
        for d in full:
            best = max(tiled, key=lambda t: iou(d.box_xywh, t.box_xywh), default=None)
            if best is not None and iou(d.box_xywh, best.box_xywh) >= 0.5:
                box = tuple(round((a + b) / 2, 2) for a, b in zip(d.box_xywh, best.box_xywh))
                out.append(Detection(class_name, max(d.score, best.score), box))
        return out

    def found_by_all(self, detection: Detection) -> bool:
        """True when the frame's detector fuses several and every one of them found ``detection``."""
        names = {getattr(d, "name", "") for d in getattr(self.detector, "detectors", ())}
        return len(names) >= 2 and names <= set(detection.source.split("+"))

    def _verified(self, class_name: str, found: list[Detection]) -> list[Detection]:
        """Weak peaks of a class the frame lacks that the ImageNet classifier confirms (its classes
        that are kin of the class name hold at least ``verify_prob_min``): "the teddy bear" scored
        0.11 by the detector, "teddy" by the classifier."""
        o = self.options
        kin = sorted(imagenet_kin(class_name, self.words.wordnet))
        if not kin:
            return []
        weak = [d for d in self._peaks[-1] + self.tiles()
                if d.class_name == class_name and o.score_min <= d.score < o.absent_score_min]
        weak = [d for d in merge_detections(weak, self.detector_options.merge_iou)
                if all(iou(d.box_xywh, k.box_xywh) <= 0.5 for k in found)][: o.verify_max]
        if not weak:
            return []
        probs = self.crop_probabilities([d.box_xywh for d in weak])
        share = probs[:, kin].sum(axis=1)
        return [Detection(d.class_name, d.score, d.box_xywh) for d, p in zip(weak, share) if p >= o.verify_prob_min]

    def crop_probabilities(self, boxes: Sequence[Sequence[float]]) -> np.ndarray:
        """ImageNet probabilities of crops, each box classified once per frame."""
        todo = [tuple(b) for b in boxes if tuple(b) not in self._crop_probs]
        if todo:
            t0 = time.perf_counter()
            clf = self._classifier_factory() if self._classifier_factory else _default_classifier()
            for b, row in zip(todo, clf.probabilities(self.image, todo)):
                self._crop_probs[b] = row
            self.timings_s["classifier"] = round(self.timings_s.get("classifier", 0.0) + time.perf_counter() - t0, 4)
            self.crops_classified += len(todo)
        return np.stack([self._crop_probs[tuple(b)] for b in boxes])

    def proposals(self) -> list[tuple[float, float, float, float]]:
        if self._proposals is None:
            self._proposals = class_agnostic(self._peaks[-1] + self.tiles(), 0.6, 0.002, self.size_wh)[: self.options.max_crops]
        return self._proposals

    def probabilities(self) -> np.ndarray:
        """proposals x 1000 ImageNet probabilities, classified once."""
        boxes = self.proposals()
        return self.crop_probabilities(boxes) if boxes else np.zeros((0, 1000), np.float32)

    def scene(self, source: str = "", image_id=None, graph_options: ImageGraphOptions | None = None) -> SceneGraph:
        return build_scene_graph(self.image, self.detections, graph_options, source=source, image_id=image_id)


_CLASSIFIER: list = []


def _default_classifier():
    if not _CLASSIFIER:
        _CLASSIFIER.append(RegionClassifier())
    return _CLASSIFIER[0]


class SecondLook:
    """The :class:`SceneLooker` of one frame: keeps the detections behind its scene, adds to them.

    ``on_scene`` is called with every new scene (an annotating channel draws on it)."""

    def __init__(self, evidence: FrameEvidence, scene: SceneGraph | None = None,
                 graph_options: ImageGraphOptions | None = None,
                 on_scene: Callable[[SceneGraph], None] | None = None) -> None:
        self.evidence = evidence
        self.graph_options = graph_options
        self.on_scene = on_scene
        self.detections: list[Detection] = list(evidence.detections)
        self.how: list[str] = ["detector"] * len(self.detections)
        self.scene = scene if scene is not None else evidence.scene(graph_options=graph_options)

    def look_again(self, graph: LanguageGraph, scene: SceneGraph | None = None) -> LookResult:
        o = self.evidence.options
        t0 = time.perf_counter()
        log: dict = {"requests": [], "added": [], "unknown": [], "options": o.as_dict()}
        if not o.enabled:
            return LookResult(self.scene, log=log)
        added: list[tuple[Detection, str]] = []
        unknown: list[str] = []
        for req in requests_from(graph):
            classes = detector_classes_for(req.noun, self.evidence.class_names, self.evidence.words.wordnet)
            have = self._count(req, classes)
            log["requests"].append({"noun": req.noun, "need": req.need, "have": have, "classes": list(classes)})
            if have >= req.need and (o.when != "always" or not classes or not req.target):
                continue
            if classes:
                for c in classes:
                    present = any(normalise_name(d.class_name) == normalise_name(c) for d in self.detections)
                    how = f"detector {c}, second look ({'more of a class seen' if present else 'a class not seen'})"
                    added += [(d, how + (", confirmed by the classifier" if tuple(d.box_xywh) in self.evidence.confirmed
                                         else "")) for d in self._new(self.evidence.class_candidates(c, present), c)]
                continue
            found = self._classify(req) if o.classifier else None
            if found is None:
                if not self._knowable(req.noun):
                    unknown.append(req.noun)
                continue
            added += found
        if added:
            self.detections += [d for d, _ in added]
            self.how += [h for _, h in added]
            old = self.scene
            self.scene = build_scene_graph(self.evidence.image, self.detections, self.graph_options,
                                           source=old.source, image_id=old.image_id)
            if self.on_scene is not None:
                self.on_scene(self.scene)
        new_objects = tuple(self.scene.objects[len(self.detections) - len(added):]) if added else ()
        log["added"] = [{"id": ob.id, "name": ob.name, "score": ob.score, "box_xywh": [round(v) for v in ob.box_xywh],
                         "how": h} for ob, (_, h) in zip(new_objects, added)]
        log["unknown"] = unknown
        log["time_s"] = round(time.perf_counter() - t0, 4)
        log["timings_s"] = dict(self.evidence.timings_s)
        return LookResult(self.scene, new_objects, tuple(unknown), log)

    # --- helpers ---------------------------------------------------------------------------------
    def _count(self, req: Request, classes: Sequence[str]) -> int:
        names = {req.noun, *synonyms_of(req.noun), *(normalise_name(c) for c in classes)}
        n = 0
        for ob in self.scene.objects:
            if not (set(ob.names) & names or any(hypernym_covers(req.noun, x, self.evidence.words.wordnet) for x in ob.names)):
                continue
            if req.colours and not {canonical_colour(a) for a in ob.attributes} & set(req.colours):
                continue
            n += 1
        return n

    def _new(self, candidates: Sequence[Detection], name: str) -> list[Detection]:
        """Candidates that are not already in the graph, best first, capped."""
        target = normalise_name(name)
        out = []
        for d in candidates:
            if any(iou(d.box_xywh, k.box_xywh) > 0.5 and normalise_name(k.class_name) == target
                   for k in self.detections + out):
                continue
            out.append(d)
            if len(out) >= self.evidence.options.max_added_per_class:
                break
        return out

    def _classify(self, req: Request) -> list[tuple[Detection, str]] | None:
        kin = sorted(imagenet_kin(req.noun, self.evidence.words.wordnet))
        if not kin:
            return None
        probs = self.evidence.probabilities()
        if probs.shape[0] == 0:
            return []
        share = probs[:, kin].sum(axis=1)
        found = [Detection(req.noun, round(float(share[i]), 4), tuple(round(float(v), 2) for v in box))
                 for i, box in enumerate(self.evidence.proposals()) if share[i] >= self.evidence.options.kin_prob_min]
        found = [k for k, _ in merge_overlapping(sorted(found, key=lambda d: -d.score), lambda d: d.box_xywh,
                                                 lambda a, b: True, 0.5)]
        return [(d, f"classifier {d.score:.2f} on {req.noun} kin") for d in self._new(found, req.noun)]

    def _knowable(self, noun: str) -> bool:
        """A word the assistant could recognise some other way: a name in the graph or the lexicon's
        kinds of the detector's classes ("furniture" covers chair)."""
        if any(noun in ob.names for ob in self.scene.objects):
            return True
        wn = self.evidence.words.wordnet
        return any(hypernym_covers(noun, n, wn) for c in self.evidence.class_names for n in (c, *everyday_names(c)))

