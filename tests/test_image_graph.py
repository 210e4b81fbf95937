"""Geometric relations and pixel attributes on pictures drawn with OpenCV at test time.

The detector here is a stand-in that returns the drawn boxes: the test draws the objects, so the
boxes are known exactly and only the graph building is under test (the real detector is tested on
COCO photos in test_detector.py).
"""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from perception.vision.camera import ImageError
from perception.vision.detector import Detection
from perception.vision.image_graph import (ImageGraphOptions, build_scene_graph, colour_names, geometric_relations,
                                    scene_from_image, size_attributes)
from perception.scene import SceneObject

WHITE = (255, 255, 255)


class DrawnDetector:
    """Returns the boxes the test drew, whatever the image."""

    def __init__(self, detections):
        self.detections = list(detections)

    def detect(self, image_bgr):
        return list(self.detections)


def canvas(w=400, h=300, colour=WHITE):
    return np.full((h, w, 3), colour, np.uint8)


def draw(img, name, x, y, w, h, bgr, score=0.9):
    cv2.rectangle(img, (x, y), (x + w - 1, y + h - 1), bgr, -1)
    return Detection(name, score, (float(x), float(y), float(w), float(h)))


def triples(scene):
    return {(scene.object(r.subject_id).name, r.predicate, scene.object(r.object_id).name) for r in scene.relations}


def test_red_square_on_blue_rectangle():
    img = canvas()
    dets = [draw(img, "square", 160, 140, 60, 60, (0, 0, 230)), draw(img, "rectangle", 50, 200, 300, 60, (220, 60, 0))]
    scene = scene_from_image(img, detector=DrawnDetector(dets))
    t = triples(scene)
    assert ("square", "on", "rectangle") in t
    assert ("rectangle", "under", "square") in t
    # a support relation suppresses left/right/above/below for that pair
    assert not any(p in {"left of", "right of", "above", "below"} for _, p, _ in t)
    square, rect = scene.objects
    assert square.attributes[0] == "red" and rect.attributes[0] == "blue"
    assert scene.image_size_wh == (400, 300)
    assert [o.id for o in scene.objects] == [1, 2]
    on = [r for r in scene.relations if r.predicate == "on"][0]
    assert 0.5 < on.score <= 1.0


def test_square_beside_rectangle_is_not_on_it():
    img = canvas()
    dets = [draw(img, "square", 10, 140, 40, 60, (0, 0, 230)), draw(img, "rectangle", 120, 150, 200, 50, (220, 60, 0))]
    t = triples(build_scene_graph(img, dets))
    assert ("square", "on", "rectangle") not in t
    assert ("square", "left of", "rectangle") in t and ("rectangle", "right of", "square") in t


def test_containment_gives_in_and_contains():
    img = canvas()
    dets = [draw(img, "orange", 150, 120, 40, 40, (0, 140, 255)), draw(img, "bowl", 100, 80, 200, 150, (0, 170, 0))]
    t = triples(build_scene_graph(img, dets))
    assert ("orange", "in", "bowl") in t and ("bowl", "contains", "orange") in t


def test_inside_a_table_box_reads_as_on_the_table():
    img = canvas(600, 400)
    dets = [draw(img, "cup", 250, 200, 40, 50, (0, 0, 230)), draw(img, "dining table", 50, 150, 500, 230, (19, 69, 139))]
    t = triples(build_scene_graph(img, dets))
    assert ("cup", "on", "dining table") in t and ("cup", "in", "dining table") not in t


def test_next_to_and_left_right():
    img = canvas()
    dets = [draw(img, "cup", 100, 150, 40, 50, (0, 0, 230)), draw(img, "bottle", 150, 130, 30, 70, (0, 170, 0))]
    scene = build_scene_graph(img, dets)
    t = triples(scene)
    assert ("cup", "next to", "bottle") in t and ("bottle", "next to", "cup") in t
    assert ("cup", "left of", "bottle") in t and ("bottle", "right of", "cup") in t
    assert ("cup", "near", "bottle") not in t  # next to suppresses near


def test_above_below_and_far_pairs_have_no_direction():
    img = canvas(400, 600)
    dets = [draw(img, "clock", 150, 40, 60, 60, (40, 40, 40)), draw(img, "tv", 120, 170, 120, 80, (120, 120, 120)),
            draw(img, "cat", 10, 540, 30, 30, (0, 140, 255))]
    t = triples(build_scene_graph(img, dets))
    assert ("clock", "above", "tv") in t and ("tv", "below", "clock") in t
    assert not any({s, o} == {"clock", "cat"} for s, _, o in t)  # too far apart for any relation


def test_overlap_lower_bottom_edge_is_in_front():
    img = canvas()
    dets = [draw(img, "box", 100, 100, 120, 100, (200, 0, 0)), draw(img, "vase", 180, 130, 60, 110, (0, 200, 0))]
    t = triples(build_scene_graph(img, dets))
    assert ("vase", "in front of", "box") in t and ("box", "behind", "vase") in t


def test_relations_are_sparse_per_pair_and_object():
    rng = np.random.default_rng(3)
    objs = [SceneObject(i + 1, "cup", (float(x), float(y), 30.0, 40.0))
            for i, (x, y) in enumerate(rng.integers(0, 500, size=(25, 2)))]
    opts = ImageGraphOptions(max_relations_per_pair=2, max_relations_per_object=5)
    rels = geometric_relations(objs, opts)
    per_pair, per_subject = {}, {}
    for r in rels:
        per_pair.setdefault((r.subject_id, r.object_id), set()).add(r.predicate)
        per_subject[r.subject_id] = per_subject.get(r.subject_id, 0) + 1
        assert 0.0 < r.score <= 1.0
    assert max(len(v) for v in per_pair.values()) <= 2
    assert max(per_subject.values()) <= 5


COLOURS_BGR = {
    "white": (250, 250, 250), "black": (10, 10, 10), "gray": (128, 128, 128), "red": (30, 20, 200),
    "orange": (0, 140, 255), "yellow": (0, 220, 240), "green": (40, 160, 30), "blue": (200, 80, 10),
    "purple": (140, 30, 120), "pink": (200, 180, 255), "brown": (30, 70, 130),
}


@pytest.mark.parametrize("name", sorted(COLOURS_BGR))
def test_basic_colour_names(name):
    img = canvas(200, 200, (128, 128, 128) if name == "white" else WHITE)
    cv2.rectangle(img, (40, 40), (159, 159), COLOURS_BGR[name], -1)
    cv2.rectangle(img, (40, 40), (159, 70), (0, 0, 0), -1)  # the edge of the box is not the centre
    assert colour_names(img, (40, 40, 120, 120))[:1] == (name,)


def test_two_coloured_object_gets_both_colours():
    img = canvas(200, 200)
    cv2.rectangle(img, (50, 50), (99, 149), (30, 20, 200), -1)
    cv2.rectangle(img, (100, 50), (149, 149), (250, 250, 250), -1)
    assert set(colour_names(img, (50, 50, 100, 100))) == {"red", "white"}


def test_size_within_class():
    sizes = size_attributes(["cup", "cup", "cup", "plate"],
                            [(0, 0, 100, 100), (0, 0, 50, 50), (0, 0, 52, 50), (0, 0, 10, 10)])
    assert sizes[0] == ("big",) and sizes[3] == ()
    assert sizes[1] == () or sizes[1] == ("small",)
    two = size_attributes(["cup", "cup"], [(0, 0, 80, 80), (0, 0, 40, 40)])
    assert two == [("big",), ("small",)]


def test_scene_from_image_file_and_errors(tmp_path):
    img = canvas()
    dets = [draw(img, "square", 160, 140, 60, 60, (0, 0, 230))]
    path = tmp_path / "drawn.png"
    cv2.imwrite(str(path), img)
    scene = scene_from_image(path, detector=DrawnDetector(dets))
    assert scene.source == str(path) and scene.image_size_wh == (400, 300)
    assert scene.objects[0].name == "square" and scene.objects[0].score == pytest.approx(0.9)
    bad = tmp_path / "broken.jpg"
    bad.write_bytes(b"not an image at all")
    with pytest.raises(ImageError, match=r"cannot read image .*broken\.jpg: "):
        scene_from_image(bad, detector=DrawnDetector(dets))
    with pytest.raises(ImageError, match="cannot read image .*: no such file"):
        scene_from_image(tmp_path / "missing.png", detector=DrawnDetector(dets))


def test_one_box_for_an_object_and_its_table():
    """A close-up: the detector gives the pizza and the table nearly the same box."""
    dets = [Detection("pizza", 0.8, (3.0, 37.0, 637.0, 428.0)), Detection("dining table", 0.4, (1.0, 37.0, 639.0, 428.0))]
    t = triples(build_scene_graph(None, dets))
    assert ("pizza", "on", "dining table") in t
    assert not any(p in {"next to", "near"} for _, p, _ in t)
