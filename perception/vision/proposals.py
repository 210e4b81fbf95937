"""What the detector says below its threshold: raw peaks, tiles, votes over frames, fused views.

* :func:`peaks`: every peak of the detector (CenterNet's 100, YOLO11n's 300, all of both when fused),
  whatever its class and score (the second look
  re-reads these at a lower threshold for the classes a command names, at no extra cost).
* :func:`tile_peaks`: the same on an ``n x n`` grid of overlapping tiles, boxes mapped back to the
  frame (small things become bigger in a tile: bottles 0.50 -> 0.75 recall at 0.3; about n*n times
  the detector's time).
* :func:`class_agnostic`: the boxes alone, duplicates removed, best first: proposals for the
  ImageNet classifier.
* :func:`vote`: detections of several consecutive frames merged: an object counts when it is seen
  in at least ``min_share`` of the frames; its box is the mean box, its score the mean score.
* :func:`fuse_views`: detections of one frame through several views (full frame, tiles) fused: a
  score-weighted mean box and a noisy-or score where views agree.
"""
from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from perception.vision.detector import Detection, DetectorOptions, as_bgr, merge_detections
from perception.scene import iou, merge_overlapping

__all__ = ["peaks", "select", "tile_peaks", "tile_boxes", "class_agnostic", "vote", "fuse_views", "cluster_by_class",
           "ALL_PEAKS"]

# every peak: no threshold, no merging, every row of every backend (CenterNet gives 100, YOLO11n 300,
# the two fused up to 400; a cut at 100 dropped the fused detector's weak peaks of busy frames, 0.12 to
# 0.19 in 6 of the 24 shared photos, before the second look read them down to 0.1)
ALL_PEAKS = DetectorOptions(score_min=0.0, merge_iou=1.0, max_detections=1000, min_box_px=2.0)


def peaks(detector, image_bgr: np.ndarray) -> list[Detection]:
    """All raw peaks of a detector that can give them (``detect_with(image, options)``), best first."""
    detect_with = getattr(detector, "detect_with", None)
    if detect_with is None:
        return list(detector.detect(image_bgr))
    return sorted(detect_with(image_bgr, ALL_PEAKS), key=lambda d: -d.score)


def select(all_peaks: Sequence[Detection], options: DetectorOptions) -> list[Detection]:
    """What the detector returns under ``options`` from its peaks (same as running it again)."""
    found = [d for d in all_peaks if d.score >= options.threshold(d.class_name)
             and d.box_xywh[2] >= options.min_box_px and d.box_xywh[3] >= options.min_box_px]
    return merge_detections(sorted(found, key=lambda d: -d.score), options.merge_iou)[: options.max_detections]


def tile_boxes(size_wh: tuple[int, int], grid: int = 2, overlap: float = 0.25) -> list[tuple[int, int, int, int]]:
    """``grid x grid`` tiles (x, y, w, h) covering the frame, neighbours overlapping by ``overlap``."""
    if grid < 1:
        raise ValueError(f"grid: expected at least 1, got {grid}")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap: expected a value in [0, 1), got {overlap}")
    w, h = size_wh
    tw = w / (grid - (grid - 1) * overlap)
    th = h / (grid - (grid - 1) * overlap)
    out = []
    for j in range(grid):
        for i in range(grid):
            x0, y0 = int(round(i * tw * (1 - overlap))), int(round(j * th * (1 - overlap)))
            out.append((x0, y0, min(w, int(round(x0 + tw))) - x0, min(h, int(round(y0 + th))) - y0))
    return out


def tile_peaks(detector, image_bgr: np.ndarray, grid: int = 2, overlap: float = 0.25) -> list[Detection]:
    """Raw peaks of every tile, in frame pixels; boxes cut by a tile's inner edge are dropped
    (the full frame or the neighbouring tile sees them whole)."""
    image = as_bgr(image_bgr)
    h, w = image.shape[:2]
    out: list[Detection] = []
    for x0, y0, tw, th in tile_boxes((w, h), grid, overlap):
        for d in peaks(detector, image[y0:y0 + th, x0:x0 + tw]):
            bx, by, bw, bh = d.box_xywh
            cut = ((bx <= 1 and x0 > 0) or (by <= 1 and y0 > 0) or (bx + bw >= tw - 1 and x0 + tw < w)
                   or (by + bh >= th - 1 and y0 + th < h))
            if not cut:
                out.append(Detection(d.class_name, d.score, (round(bx + x0, 2), round(by + y0, 2), bw, bh)))
    return sorted(out, key=lambda d: -d.score)


def class_agnostic(detections: Sequence[Detection], iou_max: float = 0.6, min_area_frac: float = 0.002,
                   size_wh: tuple[int, int] | None = None) -> list[tuple[float, float, float, float]]:
    """Distinct boxes, best score first: a box overlapping a better one by more than ``iou_max`` goes,
    and so do boxes under ``min_area_frac`` of the frame (when ``size_wh`` is known)."""
    area_min = size_wh[0] * size_wh[1] * min_area_frac if size_wh else 0.0
    ranked = [d for d in sorted(detections, key=lambda d: -d.score) if d.box_xywh[2] * d.box_xywh[3] >= area_min]
    return [tuple(k.box_xywh) for k, _ in merge_overlapping(ranked, lambda d: d.box_xywh, lambda a, b: True, iou_max)]


def vote(frames: Sequence[Sequence[Detection]], min_share: float = 0.5, iou_min: float = 0.5) -> list[Detection]:
    """Detections seen in at least ``min_share`` of the frames (at least one), boxes and scores averaged.

    Greedy per class: each frame's detections, best first, join the cluster whose mean box they
    overlap most (IoU >= ``iou_min``), at most once per frame; else they start a cluster.
    """
    if not 0.0 < min_share <= 1.0:
        raise ValueError(f"min_share: expected a value in (0, 1], got {min_share}")
    n = len(frames)
    if n == 0:
        return []
    if n == 1:
        return list(frames[0])
    clusters = cluster_by_class(frames, iou_min, _mean_box)
    need = max(1, math.ceil(min_share * n - 1e-9))
    out = [Detection(c["name"], round(float(np.mean(c["scores"])), 4), tuple(round(v, 2) for v in _mean_box(c)))
           for c in clusters if len(c["frames"]) >= need]
    return merge_detections(out, 0.6)


def fuse_views(views: Sequence[Sequence[Detection]], iou_min: float = 0.5) -> list[Detection]:
    """Detections of one frame seen through several views (the full frame, the tiles) fused per class,
    best fused score first: boxes of one class that overlap (IoU >= ``iou_min``), at most one per view,
    are one object whose box is their score-weighted mean and whose score is their noisy-or,
    ``1 - prod(1 - s)`` (weighted box fusion, as in test-time augmentation ensembles): two views that
    agree on a weak box are stronger evidence than either alone, and their mean box is the better box.
    A box seen by one view keeps its box and score."""
    clusters = cluster_by_class(views, iou_min, _weighted_box)
    out = [Detection(c["name"], round(1.0 - float(np.prod([1.0 - s for s in c["scores"]])), 4),
                     tuple(round(v, 2) for v in _weighted_box(c)), source=c["first"].source,
                     mask=c["first"].mask if len(c["boxes"]) == 1 else None) for c in clusters]
    return sorted(out, key=lambda d: -d.score)


def cluster_by_class(groups: Sequence[Sequence[Detection]], iou_min: float,
                     box_of: Callable[[dict], tuple]) -> list[dict]:
    """Greedy per class: each group's detections (a frame's, a view's, a detector's), best first,
    join the cluster whose box (``box_of``) they overlap most (IoU >= ``iou_min``), at most once
    per group; else they start a cluster. A cluster: ``name``, ``frames`` (the groups in it),
    ``boxes``, ``scores``, ``members`` (the detections, in the order they joined), ``first``."""
    clusters: list[dict] = []
    for g, dets in enumerate(groups):
        for d in sorted(dets, key=lambda d: -d.score):
            best, best_iou = None, iou_min
            for c in clusters:
                if c["name"] == d.class_name and g not in c["frames"]:
                    v = iou(box_of(c), d.box_xywh)
                    if v >= best_iou:
                        best, best_iou = c, v
            if best is None:
                clusters.append({"name": d.class_name, "frames": {g}, "boxes": [d.box_xywh], "scores": [d.score],
                                 "members": [d], "first": d})
            else:
                best["frames"].add(g)
                best["boxes"].append(d.box_xywh)
                best["scores"].append(d.score)
                best["members"].append(d)
    return clusters


def _weighted_box(cluster: dict) -> tuple[float, float, float, float]:
    arr = np.asarray(cluster["boxes"], dtype=np.float64)
    w = np.asarray(cluster["scores"], dtype=np.float64) + 1e-9
    return tuple(float(v) for v in (arr * w[:, None]).sum(axis=0) / w.sum())


def _mean_box(cluster: dict) -> tuple[float, float, float, float]:
    arr = np.asarray(cluster["boxes"], dtype=np.float64)
    return tuple(float(v) for v in arr.mean(axis=0))
