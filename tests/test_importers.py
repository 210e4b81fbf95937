"""Scene-Graph-Benchmark.pytorch custom output: a file pair written here round-trips."""
from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from perception.importers import SGBImportError, load_sgb, sgb_resized_size_wh

CLASSES = ["__background__", "cup", "table", "plate", "man"]
PREDICATES = ["__background__", "on", "near", "holding", "sitting on"]


def write_pair(tmp_path, image_files, predictions):
    info = {"idx_to_files": [str(p) for p in image_files], "ind_to_classes": CLASSES, "ind_to_predicates": PREDICATES}
    pred_path, info_path = tmp_path / "custom_prediction.json", tmp_path / "custom_data_info.json"
    pred_path.write_text(json.dumps(predictions))
    info_path.write_text(json.dumps(info))
    return pred_path, info_path


def prediction(boxes, labels, scores, pairs, rel_labels, rel_scores):
    return {"bbox": boxes, "bbox_labels": labels, "bbox_scores": scores,
            "rel_pairs": pairs, "rel_labels": rel_labels, "rel_scores": rel_scores}


def test_resize_rule_matches_maskrcnn_benchmark():
    assert sgb_resized_size_wh((1600, 1200)) == (800, 600)
    assert sgb_resized_size_wh((800, 600)) == (800, 600)
    assert sgb_resized_size_wh((600, 900)) == (600, 900)
    assert sgb_resized_size_wh((3000, 1000)) == (999, 333)   # the long side caps at 1000
    assert sgb_resized_size_wh((640, 480)) == (800, 600)


def test_round_trip_with_image_file(tmp_path):
    image = tmp_path / "kitchen.jpg"
    cv2.imwrite(str(image), np.zeros((1200, 1600, 3), np.uint8))   # resized by SGB to 800x600
    preds = {"0": prediction(
        boxes=[[100, 200, 150, 260], [20, 250, 780, 590], [300, 240, 400, 280], [10, 10, 50, 50]],
        labels=[1, 2, 3, 4], scores=[0.9, 0.8, 0.6, 0.1],
        pairs=[[0, 1], [2, 1], [0, 2], [3, 1], [1, 0]], rel_labels=[1, 1, 2, 1, 3],
        rel_scores=[0.7, 0.6, 0.3, 0.9, 0.05])}
    pred_path, info_path = write_pair(tmp_path, [image], preds)
    scene = load_sgb(pred_path, info_path, 0, box_score_min=0.5, rel_score_min=0.1, top_k_rels=2)
    assert scene.image_size_wh == (1600, 1200)
    assert [(o.id, o.name) for o in scene.objects] == [(1, "cup"), (2, "table"), (3, "plate")]
    assert scene.objects[0].box_xywh == (200.0, 400.0, 100.0, 120.0)   # x2 scale back
    assert scene.objects[0].score == pytest.approx(0.9)
    # the man (score 0.1) is dropped with his relation; top 2 of the rest by score
    assert [(r.subject_id, r.predicate, r.object_id, r.score) for r in scene.relations] == \
        [(1, "on", 2, 0.7), (3, "on", 2, 0.6)]
    assert scene.image_id == "0" and scene.source.endswith("custom_prediction.json#0")


def test_missing_image_uses_given_size(tmp_path):
    preds = {"3": prediction([[0, 0, 999, 333]], [1], [0.5], [], [], [])}
    pred_path, info_path = write_pair(tmp_path, ["/no/such/a.jpg"] * 4, preds)
    scene = load_sgb(pred_path, info_path, "3", image_size_wh=(3000, 1000))
    x, y, w, h = scene.objects[0].box_xywh
    assert (x, y) == (0, 0) and w == pytest.approx(3000, abs=0.01) and h == pytest.approx(1000, abs=0.01)
    with pytest.raises(SGBImportError, match=r"idx_to_files\[3\]: expected a readable image .*pass image_size_wh"):
        load_sgb(pred_path, info_path, 3)


@pytest.mark.parametrize("mutate, message", [
    (lambda p: p["0"].pop("rel_scores"), r"custom_prediction.json \[0\]: expected key 'rel_scores'"),
    (lambda p: p["0"].update(bbox=[[1, 2, 3]]), r"bbox\[0\]: expected \[x1, y1, x2, y2\], got \[1, 2, 3\]"),
    (lambda p: p["0"].update(bbox_labels=[9]), r"bbox_labels\[0\]: expected an index 1..4 into ind_to_classes"),
    (lambda p: p["0"].update(rel_pairs=[[0, 5]]), r"rel_pairs\[0\]: expected indices below 1"),
    (lambda p: p["0"].update(bbox_scores=[]), r"expected bbox, bbox_labels and bbox_scores of one length, got 1, 1, 0"),
    (lambda p: p["0"].update(rel_labels=["on"]), r"rel_labels\[0\]: expected an integer index into ind_to_predicates"),
])
def test_errors_name_file_and_key(tmp_path, mutate, message):
    preds = {"0": prediction([[0, 0, 10, 10]], [1], [0.9], [[0, 0]], [1], [0.5])}
    mutate(preds)
    pred_path, info_path = write_pair(tmp_path, [], preds)
    with pytest.raises(SGBImportError, match=message) as info:
        load_sgb(pred_path, info_path, 0, image_size_wh=(800, 600))
    assert "\n" not in str(info.value)


def test_file_level_errors(tmp_path):
    pred_path, info_path = write_pair(tmp_path, [], {"0": prediction([], [], [], [], [], [])})
    with pytest.raises(SGBImportError, match="expected image index 7 among the keys, got only: 0"):
        load_sgb(pred_path, info_path, 7, image_size_wh=(10, 10))
    with pytest.raises(SGBImportError, match="expected a JSON file, got nothing at"):
        load_sgb(tmp_path / "nope.json", info_path, 0)
    pred_path.write_text("{not json")
    with pytest.raises(SGBImportError, match="expected JSON, got a syntax error at line 1"):
        load_sgb(pred_path, info_path, 0)
    info_path.write_text(json.dumps({"ind_to_classes": CLASSES}))
    pred_path.write_text(json.dumps({"0": prediction([], [], [], [], [], [])}))
    with pytest.raises(SGBImportError, match="custom_data_info.json: expected key 'ind_to_predicates'"):
        load_sgb(pred_path, info_path, 0, image_size_wh=(10, 10))
