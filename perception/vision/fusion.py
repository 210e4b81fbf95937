"""Two detectors as one: CenterNet and YOLO11n boxes fused per class, on one score scale.

The detectors' scores mean different things: a YOLO11n box scored 0.1 is right as often (about one
in five, on the 20 shared COCO photos) as a CenterNet box scored 0.2. So each backend's scores are
first put on CenterNet's scale (:class:`ScoreCalibration`: a monotone piecewise-linear map through
knots where the two have equal precision), and every threshold of the project (0.3 for the frame, 0.1
for the second look, per-class overrides) keeps its meaning. Then, per class, boxes of the two
detectors that overlap (IoU >= ``fuse_iou``) are one object: the score-weighted mean box and the
noisy-or score ``1 - (1 - a)(1 - b)`` (weighted box fusion: two detectors that agree are better
evidence than either); a box one detector alone sees keeps its box and calibrated score. The fused
detection keeps the YOLO-seg mask when there is one and says who found it (``source``).

:func:`make_detector` builds what ``--detector centernet|yolo|both`` names; :func:`default_choice`
is ``both`` when the YOLO file is installed, else ``centernet`` (with one line saying so).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from perception.vision.detector import (CenterNetDetector, Detection, DetectorError, DetectorOptions, as_bgr,
                                        merge_detections, parse_class_thresholds)
from perception.vision.yolo import UltralyticsNmsDetector, permissive_setup, yolo_installed
from perception.vision.choice import DETECTOR_CHOICES
from perception.vision.proposals import cluster_by_class

__all__ = ["ScoreCalibration", "IDENTITY", "YOLO11N_ON_CENTERNET", "FusedDetector", "fuse_detections",
           "make_detector", "default_choice", "detector_summary", "detector_from_args"]



@dataclass(frozen=True)
class ScoreCalibration:
    """A backend's score -> CenterNet's scale: linear between knots ``(raw, calibrated)``, both increasing."""

    raw: tuple[float, ...] = (0.0, 1.0)
    calibrated: tuple[float, ...] = (0.0, 1.0)

    def __post_init__(self) -> None:
        if len(self.raw) != len(self.calibrated) or len(self.raw) < 2:
            raise ValueError(f"calibration: expected two equally long knot lists, got {len(self.raw)} and {len(self.calibrated)}")
        if any(b < a for a, b in zip(self.raw, self.raw[1:])) or any(b < a for a, b in zip(self.calibrated, self.calibrated[1:])):
            raise ValueError("calibration: expected increasing knots")

    def __call__(self, score: float) -> float:
        return float(np.interp(score, self.raw, self.calibrated))


IDENTITY = ScoreCalibration()
# Measured on the 20 shared COCO photos (scripts/bench_detector.py --calibration prints the table):
# precision of boxes in score bins, CenterNet 0.15-0.2: 0.08, 0.2-0.25: 0.17, 0.25-0.3: 0.32,
# 0.3-0.35: 0.50, 0.4-0.5: 0.70, 0.5-0.6: 0.85, >= 0.6: 1.0; YOLO11n (cut at 0.05) 0.05-0.1: 0.15,
# 0.1-0.2: 0.24, 0.2-0.3: 0.42, 0.3-0.6 (pooled, as isotonic regression does): 0.57, >= 0.6: 0.95.
# Each YOLO knot goes to the CenterNet score of the same precision.
YOLO11N_ON_CENTERNET = ScoreCalibration(raw=(0.0, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0),
                                        calibrated=(0.0, 0.17, 0.21, 0.27, 0.33, 0.38, 0.5, 0.65, 0.9))


def _calibrated(dets: Sequence[Detection], cal: ScoreCalibration) -> list[Detection]:
    if cal is IDENTITY:
        return list(dets)
    return [Detection(d.class_name, round(cal(d.score), 4), d.box_xywh, source=d.source, mask=d.mask) for d in dets]


def fuse_detections(groups: Sequence[Sequence[Detection]], fuse_iou: float = 0.55,
                    agree_min: float = 0.2) -> list[Detection]:
    """Per class, at most one box from each group (detector) per object: score-weighted mean box,
    sources joined, the first mask kept; best first. The score is the noisy-or of the members scoring
    at least ``agree_min`` (two weak peaks that agree by chance do not make a confident box), else
    the best member's."""
    clusters = cluster_by_class(groups, fuse_iou, lambda c: c["boxes"][0])  # against the best member's box
    out = []
    for c in clusters:
        m = c["members"]
        if len(m) == 1:
            out.append(m[0])
            continue
        w = np.array([d.score for d in m], np.float64) + 1e-9
        box = (np.array([d.box_xywh for d in m], np.float64) * w[:, None]).sum(axis=0) / w.sum()
        strong = [d.score for d in m if d.score >= agree_min]
        score = 1.0 - float(np.prod([1.0 - v for v in strong])) if len(strong) >= 2 else max(d.score for d in m)
        mask = next((d.mask for d in m if d.mask is not None), None)
        source = "+".join(sorted({d.source for d in m if d.source}))
        out.append(Detection(c["name"], round(score, 4), tuple(round(float(v), 2) for v in box), source=source, mask=mask))
    return sorted(out, key=lambda d: -d.score)


class FusedDetector:
    """Several detectors run on the same image, their boxes calibrated and fused (module docstring).

    ``tile_detector``: the backend the second look runs on tiles (CenterNet: tiles help it with small
    things, and a second detector on four tiles would cost four more passes per frame)."""

    def __init__(self, detectors: Sequence, calibrations: Sequence[ScoreCalibration] | None = None,
                 options: DetectorOptions = DetectorOptions(), fuse_iou: float = 0.55, agree_min: float = 0.2,
                 tile_detector=None) -> None:
        if len(detectors) < 2:
            raise DetectorError(f"FusedDetector: expected at least two detectors, got {len(detectors)}")
        self.detectors = tuple(detectors)
        self.calibrations = tuple(calibrations or [IDENTITY] * len(self.detectors))
        if len(self.calibrations) != len(self.detectors):
            raise DetectorError("FusedDetector: expected one calibration per detector")
        self.options = options
        self.fuse_iou = fuse_iou
        self.agree_min = agree_min
        self.class_names = tuple(getattr(self.detectors[0], "class_names", ()))
        self.tile_detector = tile_detector if tile_detector is not None else self.detectors[0]
        self.name = "+".join(getattr(d, "name", type(d).__name__) for d in self.detectors)
        self.has_masks = any(getattr(d, "masks", False) and "seg" in getattr(d, "name", "") for d in self.detectors)

    def detect(self, image_bgr: np.ndarray) -> list[Detection]:
        return self.detect_with(image_bgr, self.options)

    def detect_with(self, image_bgr: np.ndarray, options: DetectorOptions) -> list[Detection]:
        image = as_bgr(image_bgr)
        raw = DetectorOptions(score_min=0.0, merge_iou=options.merge_iou, max_detections=300, min_box_px=options.min_box_px)
        groups = [_calibrated(d.detect_with(image, raw), cal) for d, cal in zip(self.detectors, self.calibrations)]
        fused = fuse_detections(groups, self.fuse_iou, self.agree_min)
        kept = [d for d in fused if d.score >= options.threshold(d.class_name)]
        return merge_detections(kept, options.merge_iou)[: options.max_detections]


def default_choice() -> str:
    """``both`` when the YOLO11n file is installed (and the set-up was not ``--permissive``), else ``centernet``."""
    return "both" if yolo_installed() and not permissive_setup() else "centernet"


def make_detector(choice: str | None = None, options: DetectorOptions = DetectorOptions(), yolo_model: str = "yolo11n"):
    """The detector ``--detector`` names (``None``: :func:`default_choice`). ``yolo_model``: yolo11n,
    yolo11n-seg or a path to an Ultralytics ONNX export with NMS. DetectorError when a file is missing."""
    choice = choice or default_choice()
    if choice not in DETECTOR_CHOICES:
        raise DetectorError(f"--detector: expected one of {', '.join(DETECTOR_CHOICES)}, got {choice!r}")
    if choice == "centernet":
        return CenterNetDetector(options=options)
    yolo = UltralyticsNmsDetector(yolo_model, options=options)
    if choice == "yolo":
        return _OnScale(yolo, YOLO11N_ON_CENTERNET, options)
    return FusedDetector([CenterNetDetector(options=options), yolo], [IDENTITY, YOLO11N_ON_CENTERNET], options)


class _OnScale:
    """One backend with its scores on CenterNet's scale (``--detector yolo``), so thresholds mean the same."""

    def __init__(self, detector, calibration: ScoreCalibration, options: DetectorOptions) -> None:
        self.detector, self.calibration, self.options = detector, calibration, options
        self.class_names = tuple(getattr(detector, "class_names", ()))
        self.name = getattr(detector, "name", "yolo")

    def detect(self, image_bgr: np.ndarray) -> list[Detection]:
        return self.detect_with(image_bgr, self.options)

    def detect_with(self, image_bgr: np.ndarray, options: DetectorOptions) -> list[Detection]:
        raw = DetectorOptions(score_min=0.0, merge_iou=options.merge_iou, max_detections=300, min_box_px=options.min_box_px)
        dets = _calibrated(self.detector.detect_with(image_bgr, raw), self.calibration)
        kept = [d for d in dets if d.score >= options.threshold(d.class_name)]
        return merge_detections(kept, options.merge_iou)[: options.max_detections]


def detector_summary(detector, requested: str | None) -> str:
    """The one start-up line: which detector runs, and why when it is CenterNet alone by default."""
    name = getattr(detector, "name", type(detector).__name__)
    if requested is None and name == "centernet":
        if permissive_setup():
            return "detector: CenterNet alone (a --permissive set-up: no AGPL-3.0 models)"
        return ("detector: CenterNet alone (YOLO11n is not installed: scripts/setup.sh installs it; "
                "--detector centernet keeps every model permissive)")
    return f"detector: {name}" + (" (fused)" if "+" in name else "")


def detector_from_args(args, options: DetectorOptions | None = None):
    """The detector the arguments name (``--detector``, ``--yolo-model``, thresholds); DetectorError when missing."""
    if options is None:
        base = DetectorOptions()
        score_min = getattr(args, "score_min", None)
        options = DetectorOptions(score_min=base.score_min if score_min is None else score_min,
                                  class_score_min=parse_class_thresholds(getattr(args, "class_score_min", []) or []))
    return make_detector(getattr(args, "detector", None), options, getattr(args, "yolo_model", None) or "yolo11n")
