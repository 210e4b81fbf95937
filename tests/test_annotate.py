"""Annotated PNGs (pixels checked) and scene-graph JSON that loads back."""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from perception.vision.annotate import (HIGHLIGHT_BGR, OPTION_COLOURS_BGR, AnnotateError, draw_options, draw_result,
                                 draw_scene_graph, scene_to_json, write_png, write_scene_json)
from perception.loaders import load_scene
from perception.scene import Relation, SceneGraph, SceneObject

COCO_164 = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "coco" / "images" / "000000000164.jpg"


def scene():
    objs = (SceneObject(1, "cup", (40.0, 100.0, 60.0, 60.0), ("red",), score=0.8),
            SceneObject(2, "cup", (200.0, 100.0, 60.0, 60.0), ("blue",), score=0.7),
            SceneObject(3, "table", (10.0, 160.0, 380.0, 120.0), score=0.6))
    rels = (Relation(1, "on", 3, 0.9), Relation(2, "on", 3, 0.8), Relation(1, "left of", 2, 0.5))
    return SceneGraph(objs, rels, image_size_wh=(400, 300), image_id="drawn", source="test")


def gray_image():
    return np.full((300, 400, 3), 128, np.uint8)


def has_colour(region: np.ndarray, bgr) -> bool:
    return bool(np.all(region.reshape(-1, 3) == np.array(bgr, np.uint8), axis=1).any())


def test_options_numbered_in_question_order(tmp_path):
    img = gray_image()
    out = draw_options(img, scene(), [2, 1], labels=["blue cup", "red cup"])
    assert np.array_equal(img, gray_image())          # the input is left alone
    # option 1 is object 2 (first colour), option 2 is object 1 (second colour): on their box edges
    assert has_colour(out[100:103, 200:260], OPTION_COLOURS_BGR[0])
    assert has_colour(out[100:103, 40:100], OPTION_COLOURS_BGR[1])
    assert not has_colour(out[170:280, 10:390], OPTION_COLOURS_BGR[0])  # table is not an option
    path = write_png(tmp_path / "q" / "question.png", out)
    back = cv2.imread(str(path))
    assert back.shape == out.shape and np.array_equal(back, out)
    with pytest.raises(AnnotateError, match="labels: expected 2"):
        draw_options(img, scene(), [1, 2], labels=["only one"])
    with pytest.raises(AnnotateError, match="no object with id 9"):
        draw_options(img, scene(), [9])


def test_result_highlight_inside_box_and_dimmed_outside(tmp_path):
    img = gray_image()
    img[120:140, 60:80] = (10, 200, 30)
    out = draw_result(img, scene(), 2)
    x, y, w, h = 200, 100, 60, 60
    frame = np.concatenate([out[y:y + h, x:x + 3].reshape(-1, 3), out[y + h - 3:y + h, x:x + w].reshape(-1, 3)])
    assert np.all(frame == np.array(HIGHLIGHT_BGR, np.uint8), axis=1).mean() > 0.9
    assert tuple(out[y + 30, x + 30]) == (128, 128, 128)      # inside: untouched
    assert out[250, 380, 0] < 80 and out[130, 70, 1] < 120     # outside: dimmed
    write_png(tmp_path / "result.png", out)
    assert cv2.imread(str(tmp_path / "result.png"))[y + h - 1, x + 30].tolist() == list(HIGHLIGHT_BGR)


def test_scene_graph_picture_has_relation_panel():
    out = draw_scene_graph(gray_image(), scene(), panel_width_px=300)
    assert out.shape == (300, 700, 3)
    panel = out[:, 400:]
    assert (panel == 255).mean() > 0.8 and (panel < 100).any()  # white panel with dark text


def test_scene_json_round_trip(tmp_path):
    s = scene()
    data = scene_to_json(s)
    assert data["format"] == "igsg-scene/1" and data["image_size_wh"] == [400, 300]
    assert data["objects"][0] == {"id": 1, "name": "cup", "aliases": [], "attributes": ["red"],
                                  "box_xywh": [40.0, 100.0, 60.0, 60.0], "score": 0.8}
    back = load_scene(write_scene_json(s, tmp_path / "out" / "scene.json"))
    assert [o.name for o in back.objects] == ["cup", "cup", "table"]
    assert [(r.subject_id, r.predicate, r.object_id) for r in back.relations] == \
        [(1, "on", 3), (2, "on", 3), (1, "left of", 2)]
    assert back.image_size_wh == (400, 300)


@pytest.mark.skipif(not COCO_164.is_file(), reason=f"COCO photo not found at {COCO_164}")
def test_real_photo_pictures(tmp_path):
    from perception.vision.camera import read_image
    from perception.vision.image_graph import scene_from_image

    sg = scene_from_image(COCO_164)
    image = read_image(COCO_164)
    glasses = [o.id for o in sg.objects if o.name == "wine glass"][:3]
    assert len(glasses) >= 2
    for name, pic in [("graph.png", draw_scene_graph(image, sg)), ("options.png", draw_options(image, sg, glasses)),
                      ("result.png", draw_result(image, sg, glasses[0]))]:
        assert cv2.imread(str(write_png(tmp_path / name, pic))) is not None
    assert load_scene(write_scene_json(sg, tmp_path / "graph.json")).objects == sg.objects
