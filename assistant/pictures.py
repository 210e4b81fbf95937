"""The service's frame picture: every detection thin, the open question's options numbered as the
question names them, or the grounded object highlighted. A scene file without a photo is drawn
on a plain canvas of its image size, so the web view always has something to show."""
from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

from perception.vision.annotate import draw_options, draw_result
from perception.scene import ObjectId, SceneGraph

__all__ = ["annotated_frame", "canvas_for"]

_DETECTION_BGR = (200, 200, 200)
_FONT = cv2.FONT_HERSHEY_SIMPLEX


def canvas_for(scene: SceneGraph) -> np.ndarray:
    """A light grey canvas the size of the scene's image (or of its boxes' extent)."""
    if scene.image_size_wh:
        w, h = scene.image_size_wh
    else:
        w = max([int(o.box_xywh[0] + o.box_xywh[2]) for o in scene.objects] or [640]) + 20
        h = max([int(o.box_xywh[1] + o.box_xywh[3]) for o in scene.objects] or [480]) + 20
    w, h = max(16, min(int(w), 4096)), max(16, min(int(h), 4096))
    return np.full((h, w, 3), 236, np.uint8)


def _detections(image: np.ndarray, scene: SceneGraph, names: bool) -> None:
    side = min(image.shape[:2])
    scale = max(0.4, min(1.0, side / 900.0))
    for o in scene.objects:
        x, y, w, h = (int(round(v)) for v in o.box_xywh)
        cv2.rectangle(image, (x, y), (x + max(1, w) - 1, y + max(1, h) - 1), _DETECTION_BGR if not names else (120, 120, 120),
                      1, cv2.LINE_AA)
        if names:
            cv2.putText(image, o.name, (x + 3, y + h - 5), _FONT, scale, (90, 90, 90), 1, cv2.LINE_AA)


def annotated_frame(scene: SceneGraph, image, option_ids: Sequence[ObjectId] = (), numbers: Sequence[int] = (),
                    grounded_id: ObjectId | None = None, outlines: dict | None = None) -> np.ndarray:
    """A new BGR picture (the input is not changed). ``outlines``: {object id: mask contours}
    (:func:`perception.vision.annotate.outlines_by_object`), drawn around the objects that have one."""
    plain = image is None
    out = canvas_for(scene) if plain else np.ascontiguousarray(image).copy()
    _detections(out, scene, names=plain)
    for oid, contours in (outlines or {}).items():
        if scene.has(oid) and contours:
            cv2.polylines(out, contours, True, (255, 255, 255), 2, cv2.LINE_AA)
    known = [oid for oid in option_ids if scene.has(oid)]
    if grounded_id is not None and scene.has(grounded_id):
        return draw_result(out, scene, grounded_id, dim=0.8 if plain else 0.45)
    if known:
        nums = [n for oid, n in zip(option_ids, numbers) if scene.has(oid)] if numbers else None
        return draw_options(out, scene, known, numbers=nums)
    return out
