"""Detectors: the packaged CenterNet on real COCO photos, and YOLOv8 decoding.

The COCO checks need ../shared/data/coco (20 COCO train photos with ground-truth boxes) and skip
without it. Recall floors sit a little under what was measured at the default threshold 0.3
(cup 0.36, bowl 0.50, bottle 0.50, person 0.54; precision 0.63), so a regression in preprocessing
(BGR input, wrong scaling, class offset) fails them.
"""
from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception.vision.detector import (CenterNetDetector, Detection, Detector, DetectorError, DetectorOptions,
                                 YoloV8OnnxDetector, coco_class_names, decode_centernet,
                                 decode_yolov8, locate_model, match_detections, merge_detections)
from perception.scene import iou

COCO = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "coco"
needs_coco = pytest.mark.skipif(not (COCO / "boxes_compact.json").is_file(),
                                reason=f"COCO photos with ground truth not found at {COCO}")


@pytest.fixture(scope="module")
def centernet():
    return CenterNetDetector()


@pytest.fixture(scope="module")
def coco_runs(centernet):
    entries = json.loads((COCO / "boxes_compact.json").read_text())
    return [(e, centernet.detect(cv2.imread(str(COCO / "images" / e["file_name"])))) for e in entries]


def _match(entries_and_dets, iou_min=0.5):
    """Per-class (true positives, ground truths) and overall (tp, detections), greedy by score."""
    gt_hits, gt_n, det_tp, det_n = {}, {}, 0, 0
    for entry, dets in entries_and_dets:
        objs = [o for o in entry["objects"] if not o["iscrowd"]]
        pairs = match_detections(dets, [(o["category"], o["bbox_xywh"]) for o in objs], iou_min)
        used = set(pairs.values())
        det_n += len(dets)
        det_tp += len(pairs)
        for i, o in enumerate(objs):
            gt_n[o["category"]] = gt_n.get(o["category"], 0) + 1
            gt_hits[o["category"]] = gt_hits.get(o["category"], 0) + (i in used)
    return gt_hits, gt_n, det_tp, det_n


@needs_coco
def test_recall_per_class_at_default_threshold(coco_runs):
    hits, n, tp, nd = _match(coco_runs)
    recall = {c: hits[c] / n[c] for c in n}
    floors = {"cup": 0.30, "bowl": 0.42, "bottle": 0.42, "person": 0.46}
    for cls, floor in floors.items():
        assert recall[cls] >= floor, f"{cls}: recall {recall[cls]:.2f} < {floor} ({hits[cls]}/{n[cls]})"
    assert sum(hits.values()) / sum(n.values()) >= 0.30
    assert tp / nd >= 0.55, f"precision {tp / nd:.2f}"


@needs_coco
def test_class_order_and_pixel_scale_on_a_known_photo(centernet):
    """000000000164.jpg: the chair at the bottom (GT [159, 409, 151, 71]) and the refrigerator."""
    image = cv2.imread(str(COCO / "images" / "000000000164.jpg"))
    dets = centernet.detect(image)
    best = {name: max((iou(d.box_xywh, gt), d) for d in dets if d.class_name == name)[0]
            for name, gt in [("chair", (159.0, 409.2, 151.4, 70.8)), ("refrigerator", (428.7, 171.1, 96.7, 138.0))]}
    assert best["chair"] > 0.7 and best["refrigerator"] > 0.6
    assert all(0 <= d.box_xywh[0] and d.box_xywh[0] + d.box_xywh[2] <= 640.01 for d in dets)
    assert dets == sorted(dets, key=lambda d: -d.score) and all(d.score >= 0.3 for d in dets)
    gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)  # gray and BGRA inputs are accepted
    assert centernet.detect(gray) and centernet.detect(cv2.cvtColor(image, cv2.COLOR_BGR2BGRA))


def test_packaged_model_and_classes():
    assert locate_model().name == "centernet_coco.onnx" and locate_model().stat().st_size > 5_000_000
    names = coco_class_names()
    assert len(names) == 80 and names[0] == "person" and names[41] == "cup" and names[79] == "toothbrush"
    assert isinstance(CenterNetDetector(), Detector)


def test_locate_model_errors(tmp_path):
    with pytest.raises(DetectorError, match="detector model not found: .*nope.onnx"):
        locate_model(tmp_path / "nope.onnx")
    with pytest.raises(DetectorError, match="scripts/convert_detector.sh"):
        locate_model(file_name="not_installed.onnx")
    with pytest.raises(DetectorError, match="expected a uint8 image"):
        CenterNetDetector().detect(np.zeros((10, 10, 3), np.float32))


def test_decode_centernet_scales_and_merges():
    rows = np.array([[0, 0, 256, 256, 0.9, 41],      # cup, top-left quarter
                     [2, 2, 256, 258, 0.5, 41],      # duplicate of it
                     [256, 256, 512, 512, 0.8, 45],  # bowl
                     [10, 10, 50, 50, 0.1, 0]], np.float32)  # below threshold
    dets = decode_centernet(rows[None], (640, 480), coco_class_names())
    assert [d.class_name for d in dets] == ["cup", "bowl"]
    assert dets[0].box_xywh == (0.0, 0.0, 320.0, 240.0)
    assert dets[1].box_xywh == (320.0, 240.0, 320.0, 240.0)


def test_merge_detections_keeps_other_classes():
    a = Detection("cup", 0.9, (0, 0, 10, 10))
    b = Detection("cup", 0.5, (1, 0, 10, 10))
    c = Detection("bowl", 0.4, (1, 0, 10, 10))
    assert merge_detections([b, a, c], 0.6) == [a, c]


def _yolo_head(n_cls=3):
    """1 x (4+C) x 6 anchors in a 640 input: two overlapping class-1 boxes, one class-2, noise."""
    anchors = [  # cx, cy, w, h, class scores...
        (320, 320, 100, 80, [0.0, 0.9, 0.1]),
        (324, 322, 100, 80, [0.0, 0.7, 0.0]),   # NMS removes it
        (100, 400, 40, 40, [0.05, 0.0, 0.6]),
        (500, 200, 50, 50, [0.1, 0.1, 0.1]),    # below threshold
        (322, 320, 100, 80, [0.0, 0.0, 0.5]),   # same place, other class: kept
        (600, 600, 20, 20, [0.2, 0.0, 0.0]),
    ]
    out = np.zeros((1, 4 + n_cls, len(anchors)), np.float32)
    for k, (cx, cy, w, h, scores) in enumerate(anchors):
        out[0, :, k] = [cx, cy, w, h, *scores]
    return out


def test_decode_yolov8_nms_and_letterbox():
    names = ("cup", "bottle", "bowl")
    head = _yolo_head()
    # a 1280x640 image letterboxed into 640: scale 0.5, padded 160 px top and bottom
    dets = decode_yolov8(head, names, (1280, 640), scale=0.5, pad_xy=(0, 160), options=DetectorOptions(score_min=0.25))
    assert [(d.class_name, round(d.score, 2)) for d in dets] == [("bottle", 0.9), ("bowl", 0.6), ("bowl", 0.5)]
    assert dets[0].box_xywh == pytest.approx((540.0, 240.0, 200.0, 160.0))
    # the transposed export layout (1 x anchors x (4+C)) decodes the same
    assert decode_yolov8(head.transpose(0, 2, 1), names, (1280, 640), 0.5, (0, 160),
                         DetectorOptions(score_min=0.25)) == dets
    with pytest.raises(DetectorError, match="expected 1 x 5 x anchors for 1 classes"):
        decode_yolov8(head, names[:1], (640, 640))


# --- a tiny YOLOv8-layout ONNX file, written here without the onnx package -------------------
def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        b, n = n & 0x7F, n >> 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _field(num: int, value) -> bytes:
    if isinstance(value, int):
        return _varint(num << 3) + _varint(value)
    data = value.encode() if isinstance(value, str) else value
    return _varint(num << 3 | 2) + _varint(len(data)) + data


def _value_info(name: str, dims) -> bytes:
    shape = b"".join(_field(1, _field(1, d)) for d in dims)
    return _field(1, name) + _field(2, _field(1, _field(1, 1) + _field(2, shape)))


def _tensor(name: str, array: np.ndarray) -> bytes:
    return b"".join(_field(1, d) for d in array.shape) + _field(2, 1) + _field(8, name) + \
        _field(9, array.astype("<f4").tobytes())


def _node(op: str, inputs, outputs, attrs=b"") -> bytes:
    return b"".join(_field(1, i) for i in inputs) + b"".join(_field(2, o) for o in outputs) + _field(4, op) + attrs


def write_tiny_yolo_onnx(path: Path, head: np.ndarray, input_px: int = 64) -> None:
    """output = head + 0 * mean(images): a constant YOLOv8 head that still depends on the input."""
    axes = _field(1, "axes") + b"".join(_field(8, a) for a in (1, 2, 3)) + _field(20, 7)
    keep = _field(1, "keepdims") + _field(3, 1) + _field(20, 2)
    graph = (_field(1, _node("ReduceMean", ["images"], ["m"], _field(5, axes) + _field(5, keep)))
             + _field(1, _node("Mul", ["m", "zero"], ["z"]))
             + _field(1, _node("Add", ["head", "z"], ["output0"]))
             + _field(2, "tiny_yolo")
             + _field(5, _tensor("head", head)) + _field(5, _tensor("zero", np.zeros((1,), np.float32)))
             + _field(11, _value_info("images", (1, 3, input_px, input_px)))
             + _field(12, _value_info("output0", head.shape)))
    model = _field(1, 7) + _field(2, "igsg-test") + _field(8, _field(1, "") + _field(2, 13)) + _field(7, graph)
    path.write_bytes(model)


def test_yolov8_onnx_detector_end_to_end(tmp_path):
    head = _yolo_head() * np.array([0.1, 0.1, 0.1, 0.1, 1, 1, 1], np.float32)[None, :, None]  # 64 px input
    path = tmp_path / "tiny_yolo.onnx"
    write_tiny_yolo_onnx(path, head)
    det = YoloV8OnnxDetector(path, ["cup", "bottle", "bowl"], input_px=64)
    assert isinstance(det, Detector)
    dets = det.detect(np.zeros((64, 128, 3), np.uint8))  # scale 0.5, pad 16 px top and bottom
    assert [d.class_name for d in dets] == ["bottle", "bowl", "bowl"]
    assert dets[0].box_xywh == pytest.approx((54.0, 24.0, 20.0, 16.0), abs=1e-3)
    with pytest.raises(DetectorError, match="expected the model's class names"):
        YoloV8OnnxDetector(path, [])
    broken = tmp_path / "broken.onnx"
    broken.write_bytes(b"\x00garbage")
    with pytest.raises(DetectorError, match="cannot load YOLOv8 model"):
        YoloV8OnnxDetector(broken, ["cup"])


def test_detection_is_frozen():
    d = Detection("cup", 0.5, (1.0, 2.0, 3.0, 4.0))
    with pytest.raises(AttributeError):
        d.score = 0.9  # type: ignore[misc]


def test_per_class_threshold():
    rows = np.array([[0, 0, 256, 256, 0.25, 60], [256, 256, 512, 512, 0.25, 41]], np.float32)  # table, cup
    opts = DetectorOptions(class_score_min=(("dining table", 0.2),))
    assert [d.class_name for d in decode_centernet(rows, (512, 512), coco_class_names(), opts)] == ["dining table"]
    assert decode_centernet(rows, (512, 512), coco_class_names()) == []


def test_match_detections_is_greedy_by_score_and_takes_each_truth_once():
    dets = [Detection("cup", 0.4, (0, 0, 10, 10)), Detection("cup", 0.9, (1, 0, 10, 10)),
            Detection("bowl", 0.8, (0, 0, 10, 10))]
    truths = [("cup", (0, 0, 10, 10)), ("bowl", (50, 50, 10, 10))]
    assert match_detections(dets, truths) == {1: 0}   # the better cup takes the truth; the bowl is elsewhere
