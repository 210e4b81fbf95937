"""Pictures for the user: numbered options of a question, the grounded object, a whole scene graph.

All functions return a new BGR image (the input is not changed); :func:`write_png` saves one.
Scene graphs are written as JSON in the project format of :mod:`perception.loaders`
(``"format": "igsg-scene/1"``), so a dumped graph loads back with ``load_scene``.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np

from perception.vision.detector import as_bgr
from perception.loaders import scene_to_dict
from perception.scene import ObjectId, SceneGraph

__all__ = ["draw_options", "draw_result", "draw_scene_graph", "write_png", "scene_to_json", "write_scene_json",
           "mask_outlines", "outlines_by_object", "source_tag", "AnnotateError", "OPTION_COLOURS_BGR", "HIGHLIGHT_BGR"]

# distinct, colour-blind-friendlier colours (Okabe-Ito), BGR
OPTION_COLOURS_BGR = ((0, 159, 230), (233, 180, 86), (115, 158, 0), (66, 228, 240), (178, 114, 0),
                      (0, 94, 213), (167, 121, 204), (60, 60, 60))
HIGHLIGHT_BGR = (0, 255, 0)
_FONT = cv2.FONT_HERSHEY_SIMPLEX


class AnnotateError(ValueError):
    """An object id not in the scene, or a file that cannot be written (one line)."""


def draw_options(image_bgr: np.ndarray, scene: SceneGraph, option_ids: Sequence[ObjectId],
                 labels: Sequence[str] | None = None, numbers: Sequence[int] | None = None,
                 outlines: dict | None = None) -> np.ndarray:
    """Each option's box in its own colour with its number 1..n, in the order the question names them.

    ``labels`` (optional, one per option) are written after the number, e.g. "cup next to bowl".
    ``numbers`` (optional, one per box) overrides the numbering, so that every box of a group
    option ("the gray one") carries that option's number and colour. ``outlines`` ({object id: mask
    contours}, :func:`outlines_by_object`): an option with a mask is outlined in its colour too.
    """
    if numbers is not None and len(numbers) != len(option_ids):
        raise AnnotateError(f"numbers: expected {len(option_ids)} (one per box), got {len(numbers)}")
    if labels is not None and len(labels) != len(option_ids):
        raise AnnotateError(f"labels: expected {len(option_ids)} (one per option), got {len(labels)}")
    out = as_bgr(image_bgr).copy()
    scale, thick = _text_scale(out)
    for k, oid in enumerate(option_ids):
        box = _box(scene, oid)
        n = numbers[k] if numbers is not None else k + 1
        colour = OPTION_COLOURS_BGR[(n - 1) % len(OPTION_COLOURS_BGR)]
        _rect(out, box, colour, max(2, thick + 1))
        _outline(out, outlines, oid, colour, max(2, thick + 1))
        text = f"{n}" + (f" {labels[k]}" if labels is not None and labels[k] else "")
        _badge(out, text, box, colour, scale, thick)
    return out


def draw_result(image_bgr: np.ndarray, scene: SceneGraph, object_id: ObjectId, label: str | None = None,
                highlight_bgr: tuple[int, int, int] = HIGHLIGHT_BGR, dim: float = 0.45,
                outlines: dict | None = None) -> np.ndarray:
    """The grounded object's box highlighted (thick ``highlight_bgr`` frame), everything else dimmed;
    its mask outlined in the same colour when ``outlines`` has one."""
    out = as_bgr(image_bgr).copy()
    x, y, w, h = _int_box(_box(scene, object_id), out)
    if 0.0 <= dim < 1.0:
        keep = out[y:y + h, x:x + w].copy()
        out = (out.astype(np.float32) * dim).astype(np.uint8)
        out[y:y + h, x:x + w] = keep
    scale, thick = _text_scale(out)
    _rect(out, (x, y, w, h), highlight_bgr, max(3, thick + 2))
    _outline(out, outlines, object_id, highlight_bgr, max(2, thick + 1))
    name = label if label is not None else scene.object(object_id).name
    _badge(out, name, (x, y, w, h), highlight_bgr, scale, thick, text_bgr=(0, 0, 0))
    return out


def mask_outlines(mask) -> list[np.ndarray]:
    """An instance mask's outline as OpenCV contours (N x 1 x 2 int32, image pixels)."""
    bits = np.ascontiguousarray(mask.box_pixels().astype(np.uint8))
    contours, _ = cv2.findContours(bits, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE,
                                   offset=tuple(int(v) for v in mask.origin_xy))
    return [c for c in contours if len(c) >= 3]


def outlines_by_object(detections: Sequence) -> dict[ObjectId, list[np.ndarray]]:
    """{object id: mask outline} for the detections behind a scene (ids 1..n in detection order)."""
    return {k + 1: mask_outlines(d.mask) for k, d in enumerate(detections) if getattr(d, "mask", None) is not None}


def source_tag(source: str) -> str:
    """``centernet+yolo11n`` -> ``C+Y``: which detector found an object, short enough for a badge."""
    return "+".join(sorted({"Y" if part.startswith("yolo") else part[:1].upper() for part in source.split("+") if part}))


def draw_scene_graph(image_bgr: np.ndarray, scene: SceneGraph, max_relations: int = 40,
                     panel_width_px: int = 420, outlines: dict | None = None,
                     sources: dict | None = None) -> np.ndarray:
    """Every object's box with "id name attributes" (and ``[C+Y]``, which detectors found it, when
    ``sources`` maps ids to :attr:`Detection.source`), its mask outlined when ``outlines`` has one
    (:func:`outlines_by_object`), and a panel on the right listing relations."""
    img = as_bgr(image_bgr).copy()
    scale, thick = _text_scale(img)
    for k, o in enumerate(scene.objects):
        colour = OPTION_COLOURS_BGR[k % len(OPTION_COLOURS_BGR)]
        _rect(img, o.box_xywh, colour, max(1, thick))
        if outlines and outlines.get(o.id):
            cv2.polylines(img, outlines[o.id], True, colour, max(2, thick + 1), cv2.LINE_AA)
        tag = f" [{source_tag(sources[o.id])}]" if sources and sources.get(o.id) else ""
        text = f"{o.id} {' '.join(o.attributes)} {o.name}{tag}".replace("  ", " ")
        _badge(img, text, o.box_xywh, colour, scale * 0.8, max(1, thick - 1))
    h = img.shape[0]
    line_px = 18
    rels = list(scene.relations[:max_relations])
    panel_h = max(h, line_px * (len(rels) + 3))
    panel = np.full((panel_h, panel_width_px, 3), 255, np.uint8)
    cv2.putText(panel, f"{len(scene.objects)} objects, {len(scene.relations)} relations", (8, line_px),
                _FONT, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    for i, r in enumerate(rels):
        s = scene.object(r.subject_id).name if scene.has(r.subject_id) else "?"
        o = scene.object(r.object_id).name if scene.has(r.object_id) else "?"
        score = f" {r.score:.2f}" if r.score is not None else ""
        text = f"{r.subject_id} {s} -{r.predicate}-> {r.object_id} {o}{score}"
        cv2.putText(panel, text[:60], (8, line_px * (i + 2)), _FONT, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    if len(scene.relations) > len(rels):
        cv2.putText(panel, f"... {len(scene.relations) - len(rels)} more", (8, line_px * (len(rels) + 2)),
                    _FONT, 0.42, (80, 80, 80), 1, cv2.LINE_AA)
    if panel_h > h:
        img = np.vstack([img, np.full((panel_h - h, img.shape[1], 3), 255, np.uint8)])
    return np.hstack([img, panel])


def write_png(path: str | Path, image_bgr: np.ndarray) -> Path:
    """Write ``image_bgr`` as PNG (parent folders made); AnnotateError with one line on failure."""
    p = Path(path)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        ok, buf = cv2.imencode(".png", as_bgr(image_bgr))
        if not ok:
            raise AnnotateError(f"cannot write {p}: PNG encoding failed")
        p.write_bytes(buf.tobytes())
    except OSError as exc:
        raise AnnotateError(f"cannot write {p}: {exc.strerror or exc}") from None
    return p


def scene_to_json(scene: SceneGraph) -> dict:
    """The scene graph in the project format (``perception.loaders.scene_to_dict``), plus its source."""
    data = scene_to_dict(scene)
    if scene.source:
        data["source"] = scene.source
    return data


def write_scene_json(scene: SceneGraph, path: str | Path) -> Path:
    """Write :func:`scene_to_json` to ``path`` (UTF-8, indented); loads back with ``load_scene``."""
    p = Path(path)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(scene_to_json(scene), indent=1) + "\n", encoding="utf-8")
    except OSError as exc:
        raise AnnotateError(f"cannot write {p}: {exc.strerror or exc}") from None
    return p


def _outline(image: np.ndarray, outlines: dict | None, object_id: ObjectId, colour, thickness: int) -> None:
    contours = (outlines or {}).get(object_id)
    if contours:
        cv2.polylines(image, contours, True, colour, thickness, cv2.LINE_AA)


def _box(scene: SceneGraph, object_id: ObjectId) -> tuple[float, float, float, float]:
    if not scene.has(object_id):
        raise AnnotateError(f"no object with id {object_id!r} in the scene")
    return scene.object(object_id).box_xywh


def _int_box(box, image: np.ndarray) -> tuple[int, int, int, int]:
    H, W = image.shape[:2]
    x1, y1 = int(round(max(0, min(W - 1, box[0])))), int(round(max(0, min(H - 1, box[1]))))
    x2, y2 = int(round(max(x1 + 1, min(W, box[0] + box[2])))), int(round(max(y1 + 1, min(H, box[1] + box[3]))))
    return x1, y1, x2 - x1, y2 - y1


def _rect(image: np.ndarray, box, colour, thickness: int) -> None:
    x, y, w, h = _int_box(box, image)
    cv2.rectangle(image, (x, y), (x + w - 1, y + h - 1), colour, thickness, cv2.LINE_AA)


def _badge(image: np.ndarray, text: str, box, colour, scale: float, thick: int,
           text_bgr: tuple[int, int, int] = (255, 255, 255)) -> None:
    """Filled label at the box's top-left corner (inside the image, above the box when there is room)."""
    x, y, _, _ = _int_box(box, image)
    (tw, th), base = cv2.getTextSize(text, _FONT, scale, thick)
    pad = max(2, int(3 * scale))
    bw, bh = tw + 2 * pad, th + base + 2 * pad
    H, W = image.shape[:2]
    top = y - bh if y - bh >= 0 else y
    left = min(max(0, x), max(0, W - bw))
    cv2.rectangle(image, (left, top), (left + bw, min(H - 1, top + bh)), colour, -1)
    cv2.putText(image, text, (left + pad, top + pad + th), _FONT, scale, text_bgr, thick, cv2.LINE_AA)


def _text_scale(image: np.ndarray) -> tuple[float, int]:
    side = min(image.shape[:2])
    scale = max(0.45, min(1.6, side / 700.0))
    return scale, max(1, int(round(scale * 2)))
