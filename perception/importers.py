"""Import scene graphs predicted by Scene-Graph-Benchmark.pytorch (Tang et al., the paper's generator).

Its custom-image mode (``TEST.CUSTUM_EVAL True``) writes two files:

* ``custom_prediction.json``: image index (a string) -> ``bbox`` (``[x1, y1, x2, y2]`` in the
  *resized* image: shorter side 600, longer side at most 1000, as maskrcnn-benchmark's
  ``Resize``), ``bbox_labels``, ``bbox_scores``, ``rel_pairs`` (``[subject, object]`` indices into
  that image's box list), ``rel_labels``, ``rel_scores``.
* ``custom_data_info.json``: ``idx_to_files`` (image paths by index), ``ind_to_classes``,
  ``ind_to_predicates`` (index 0 is the background class).

:func:`load_sgb` maps boxes back to original pixels: the original size is read from the image
file when it exists, else taken from ``image_size_wh``. Errors are one line naming file and key.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import cv2

from perception.language.lexicon import normalise_name, normalise_predicate
from perception.loaders import SceneError, load_json_file
from perception.scene import Relation, SceneGraph, SceneObject
from perception.vision.camera import MAX_IMAGE_PIXELS, image_size_from_header

__all__ = ["SGBImportError", "load_sgb", "sgb_resized_size_wh", "SGB_MIN_SIZE_PX", "SGB_MAX_SIZE_PX"]

SGB_MIN_SIZE_PX = 600
SGB_MAX_SIZE_PX = 1000


class SGBImportError(ValueError):
    """A Scene-Graph-Benchmark file that cannot be used (one line naming file and key)."""


def sgb_resized_size_wh(image_size_wh: tuple[int, int], min_size_px: int = SGB_MIN_SIZE_PX,
                        max_size_px: int = SGB_MAX_SIZE_PX) -> tuple[int, int]:
    """The (w, h) maskrcnn-benchmark's ``Resize.get_size`` gives an image of ``image_size_wh``."""
    w, h = image_size_wh
    size = float(min_size_px)
    lo, hi = float(min(w, h)), float(max(w, h))
    if hi / lo * size > max_size_px:
        size = float(int(round(max_size_px * lo / hi)))
    if (w <= h and w == size) or (h <= w and h == size):
        return (int(w), int(h))
    if w < h:
        return (int(size), int(size * h / w))
    return (int(size * w / h), int(size))


def load_sgb(prediction_path: str | Path, info_path: str | Path, image_index: int | str,
             box_score_min: float = 0.0, rel_score_min: float = 0.0, top_k_rels: int | None = 20,
             image_size_wh: tuple[int, int] | None = None) -> SceneGraph:
    """One image's scene graph: boxes scoring >= ``box_score_min`` (ids 1..n in file order), the
    ``top_k_rels`` best relations scoring >= ``rel_score_min`` between kept boxes."""
    pred_file, info_file = Path(prediction_path), Path(info_path)
    preds = _read_json(pred_file)
    info = _read_json(info_file)
    if not isinstance(preds, dict):
        raise SGBImportError(f"{pred_file}: expected an object mapping image index to prediction, got {_kind(preds)}")
    if not isinstance(info, dict):
        raise SGBImportError(f"{info_file}: expected an object with idx_to_files, ind_to_classes, "
                             f"ind_to_predicates, got {_kind(info)}")
    key = str(image_index)
    if key not in preds:
        some = ", ".join(sorted(preds, key=lambda k: (len(k), k))[:10])
        raise SGBImportError(f"{pred_file}: expected image index {key} among the keys, got only: {some or 'none'}")
    entry = preds[key]
    where = f"{pred_file} [{key}]"
    if not isinstance(entry, dict):
        raise SGBImportError(f"{where}: expected an object, got {_kind(entry)}")
    classes = _str_list(info, "ind_to_classes", info_file)
    predicates = _str_list(info, "ind_to_predicates", info_file)
    boxes, labels, scores = _parallel(entry, ("bbox", "bbox_labels", "bbox_scores"), where)
    size_wh = _original_size(info, info_file, image_index, image_size_wh)
    rw, rh = sgb_resized_size_wh(size_wh)
    sx, sy = size_wh[0] / float(rw), size_wh[1] / float(rh)
    objects, new_id = [], {}
    for i, (box, label, score) in enumerate(zip(boxes, labels, scores)):
        if not (isinstance(box, list) and len(box) == 4 and all(_is_num(v) for v in box)):
            raise SGBImportError(f"{where} bbox[{i}]: expected [x1, y1, x2, y2], got {json.dumps(box)[:60]}")
        name = _label(classes, label, f"{where} bbox_labels[{i}]", "ind_to_classes")
        if not _is_num(score):
            raise SGBImportError(f"{where} bbox_scores[{i}]: expected a number, got {json.dumps(score)[:40]}")
        if score < box_score_min:
            continue
        x1, y1, x2, y2 = (float(v) for v in box)
        xywh = (round(x1 * sx, 2), round(y1 * sy, 2), round(max(0.0, x2 - x1) * sx, 2), round(max(0.0, y2 - y1) * sy, 2))
        new_id[i] = len(objects) + 1
        objects.append(SceneObject(id=new_id[i], name=normalise_name(name) or name, box_xywh=xywh, score=float(score)))
    pairs, rel_labels, rel_scores = _parallel(entry, ("rel_pairs", "rel_labels", "rel_scores"), where)
    rels = []
    for k, (pair, label, score) in enumerate(zip(pairs, rel_labels, rel_scores)):
        if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(v, int) for v in pair)):
            raise SGBImportError(f"{where} rel_pairs[{k}]: expected [subject index, object index], got {json.dumps(pair)[:40]}")
        if not all(0 <= v < len(boxes) for v in pair):
            raise SGBImportError(f"{where} rel_pairs[{k}]: expected indices below {len(boxes)} (the box count), got {pair}")
        pred = _label(predicates, label, f"{where} rel_labels[{k}]", "ind_to_predicates")
        if not _is_num(score):
            raise SGBImportError(f"{where} rel_scores[{k}]: expected a number, got {json.dumps(score)[:40]}")
        s, o = pair
        if score >= rel_score_min and s in new_id and o in new_id and s != o:
            rels.append(Relation(new_id[s], normalise_predicate(pred), new_id[o], float(score)))
    rels.sort(key=lambda r: -r.score)
    if top_k_rels is not None:
        rels = rels[: max(0, int(top_k_rels))]
    return SceneGraph(objects=tuple(objects), relations=tuple(rels), image_size_wh=size_wh,
                      image_id=key, source=f"{pred_file}#{key}")


def _original_size(info: dict, info_file: Path, image_index, fallback: tuple[int, int] | None) -> tuple[int, int]:
    files = info.get("idx_to_files")
    path = None
    if files is not None:
        if not isinstance(files, list):
            raise SGBImportError(f"{info_file} idx_to_files: expected a list of image paths, got {_kind(files)}")
        try:
            idx = int(image_index)
        except ValueError:
            raise SGBImportError(f"image index: expected an integer, got {image_index!r}") from None
        if 0 <= idx < len(files) and isinstance(files[idx], str):
            path = Path(files[idx])
            if not path.is_absolute() and not path.exists():
                path = info_file.parent / path
    if path is not None and path.is_file():
        size = _size_of_image(path)
        if size is not None:
            return size
    if fallback is not None:
        if not (len(fallback) == 2 and all(_is_num(v) and v > 0 for v in fallback)):
            raise SGBImportError(f"image_size_wh: expected (width, height) in pixels, got {fallback!r}")
        return (int(fallback[0]), int(fallback[1]))
    raise SGBImportError(f"{info_file} idx_to_files[{image_index}]: expected a readable image to take the original size from, "
                         f"got {str(path) if path else 'no entry'}; pass image_size_wh")


def _read_json(path: Path) -> Any:
    if not path.exists():
        raise SGBImportError(f"expected a JSON file, got nothing at {path}")
    try:
        return load_json_file(path)  # a regular file, bounded, nesting and numbers checked
    except SceneError as exc:
        msg = str(exc)
        if msg.startswith(f"invalid JSON in {path} at line "):
            msg = f"{path}: expected JSON, got a syntax error at line {msg.split(' at line ', 1)[1]}"
        raise SGBImportError(msg) from None


def _parallel(entry: dict, keys: tuple[str, str, str], where: str) -> tuple[list, list, list]:
    """Three lists of one length (``bbox``, ``bbox_labels``, ``bbox_scores``)."""
    a, b, c = (_list(entry, k, where) for k in keys)
    if not (len(a) == len(b) == len(c)):
        raise SGBImportError(f"{where}: expected {keys[0]}, {keys[1]} and {keys[2]} of one length, "
                             f"got {len(a)}, {len(b)}, {len(c)}")
    return a, b, c


def _list(entry: dict, key: str, where: str) -> list:
    if key not in entry:
        raise SGBImportError(f"{where}: expected key {key!r}, got keys {', '.join(sorted(entry)) or 'none'}")
    value = entry[key]
    if not isinstance(value, list):
        raise SGBImportError(f"{where} {key}: expected a list, got {_kind(value)}")
    return value


def _str_list(info: dict, key: str, info_file: Path) -> list[str]:
    value = _list(info, key, str(info_file))
    if not all(isinstance(v, str) for v in value):
        raise SGBImportError(f"{info_file} {key}: expected a list of names, got a non-string entry")
    return value


def _label(names: list[str], label: Any, where: str, table: str) -> str:
    if not isinstance(label, int) or isinstance(label, bool):
        raise SGBImportError(f"{where}: expected an integer index into {table}, got {json.dumps(label)[:40]}")
    if not 1 <= label < len(names):
        raise SGBImportError(f"{where}: expected an index 1..{len(names) - 1} into {table} (0 is background), got {label}")
    return names[label]


def _size_of_image(path: Path) -> tuple[int, int] | None:
    """Width and height from the image's header (no decoding), else by decoding a sane one."""
    try:
        with path.open("rb") as fh:
            head = fh.read(1 << 20)
    except OSError:
        return None
    size = image_size_from_header(head)
    if size is not None:
        return size if size[0] > 0 and size[1] > 0 else None
    try:
        image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    except cv2.error:
        return None
    if image is None or image.shape[0] * image.shape[1] > MAX_IMAGE_PIXELS:
        return None
    return (int(image.shape[1]), int(image.shape[0]))


def _is_num(v: Any) -> bool:
    """A finite number (not a bool, not NaN, not a 400-digit integer)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(float(v)) and abs(float(v)) <= 1e9
    except OverflowError:
        return False


def _kind(v: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", type(None): "null"}.get(type(v), type(v).__name__)
