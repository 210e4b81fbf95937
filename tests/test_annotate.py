"""Annotated PNGs (pixels checked) and scene-graph JSON that loads back."""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from perception.vision.annotate import (HIGHLIGHT_BGR, OPTION_COLOURS_BGR, AnnotateError, draw_options, draw_result,
                                 draw_scene_graph, outlines_by_object, scene_to_json, write_png, write_scene_json)
from perception.vision.detector import Detection
from perception.vision.yolo import InstanceMask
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


def disc_mask(box, centre_xy=(150, 160), radius_px=30, size_wh=(400, 300)):
    """A seg model's instance mask of a disc, made the way YOLO11n-seg gives one: 32 -> 1 prototype
    over the 640-pixel letterboxed input (scale 1.6, 80 pixels of padding above for 400 x 300)."""
    scale = 640 / max(size_wh)
    pad_y = (640 - round(size_wh[1] * scale)) // 2
    yy, xx = np.mgrid[0:160, 0:160]
    cx, cy, r = centre_xy[0] * scale / 4, (centre_xy[1] * scale + pad_y) / 4, radius_px * scale / 4
    protos = np.where((xx + 0.5 - cx) ** 2 + (yy + 0.5 - cy) ** 2 <= r * r, 5.0, -5.0).astype(np.float32)[None]
    return InstanceMask(np.array([1.0], np.float32), protos, (scale, 0, pad_y, *size_wh), box)


def test_question_and_result_outline_the_masks():
    """A disc-shaped mask inside a square box (a cup the seg model outlined): the question and the
    result draw its outline in the option's / highlight colour, inside the box, where a box alone
    draws nothing; objects without a mask get their box only."""
    box = (100.0, 110.0, 100.0, 100.0)
    objs = (SceneObject(1, "cup", box), SceneObject(2, "cup", (260.0, 110.0, 80.0, 80.0)))
    sc = SceneGraph(objs, (), image_size_wh=(400, 300))
    outlines = outlines_by_object([Detection("cup", 0.8, box, mask=disc_mask(box)), Detection("cup", 0.7, objs[1].box_xywh)])
    assert list(outlines) == [1]
    # the disc's leftmost and top points (120, 160) and (150, 130); its centre (150, 160)
    plain = draw_options(gray_image(), sc, [1, 2])
    asked = draw_options(gray_image(), sc, [1, 2], outlines=outlines)
    colour = OPTION_COLOURS_BGR[0]
    for x, y in ((120, 160), (150, 130), (179, 160)):
        assert has_colour(asked[y - 2:y + 3, x - 2:x + 3], colour) and not has_colour(plain[y - 2:y + 3, x - 2:x + 3], colour)
    assert tuple(asked[160, 150]) == (128, 128, 128)                 # inside the outline: the picture
    assert has_colour(asked[110:113, 100:200], colour)               # the box is still there
    assert np.array_equal(asked[100:200, 255:345], plain[100:200, 255:345])   # no mask: box only
    done = draw_result(gray_image(), sc, 1, outlines=outlines)
    assert has_colour(done[158:163, 118:123], HIGHLIGHT_BGR)
    assert not has_colour(draw_result(gray_image(), sc, 1)[158:163, 118:123], HIGHLIGHT_BGR)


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


def test_the_web_views_frame_outlines_the_masks_in_white():
    from assistant.pictures import annotated_frame

    box = (100.0, 110.0, 100.0, 100.0)
    sc = SceneGraph((SceneObject(1, "cup", box),), (), image_size_wh=(400, 300))
    outlines = outlines_by_object([Detection("cup", 0.8, box, mask=disc_mask(box))])
    framed = annotated_frame(sc, gray_image(), outlines=outlines)
    plain = annotated_frame(sc, gray_image())
    for x, y in ((120, 160), (150, 130), (150, 189)):
        assert has_colour(framed[y - 2:y + 3, x - 2:x + 3], (255, 255, 255))
        assert not has_colour(plain[y - 2:y + 3, x - 2:x + 3], (255, 255, 255))
    assert tuple(framed[160, 150]) == (128, 128, 128)
