"""Scene files: the project's JSON format, Visual Genome entries, and every bad input."""
from __future__ import annotations

import json

import pytest

from conftest import VG_SCENES, need_shared
from perception.loaders import SceneError, load_scene, scene_from_dict, scene_to_dict


def write(tmp_path, data, name="scene.json"):
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else json.dumps(data, allow_nan=True))
    return p


PROJECT = {"image_size_wh": [640, 480], "objects": [
    {"id": 1, "name": "Coffee Cups", "attributes": ["Green"], "box_xywh": [10, 20, 30, 40], "score": 0.9},
    {"id": 2, "name": " table ", "box_xywh": [0, 50, 300, 100]}],
    "relations": [{"subject": 1, "predicate": "ON", "object": 2}]}


def test_project_format_normalises_names_and_predicates(tmp_path):
    scene = load_scene(write(tmp_path, PROJECT))
    cup = scene.object(1)
    assert (cup.name, cup.attributes, cup.box_xywh, cup.score) == ("coffee cup", ("green",), (10, 20, 30, 40), 0.9)
    assert scene.object(2).name == "table"
    assert [(r.subject_id, r.predicate, r.object_id) for r in scene.relations] == [(1, "on", 2)]
    assert scene.image_size_wh == (640, 480)


def test_round_trip(tmp_path):
    scene = load_scene(write(tmp_path, PROJECT))
    again = scene_from_dict(scene_to_dict(scene))
    assert again.objects == scene.objects and again.relations == scene.relations


def test_visual_genome_with_nested_relationships(tmp_path):
    entry = [{"image_id": 7, "objects": [{"object_id": 10, "names": ["Men"], "x": 1, "y": 2, "w": 3, "h": 4}],
              "relationships": [{"predicate": "WEARING",
                                 "subject": {"object_id": 10, "names": ["men"], "x": 1, "y": 2, "w": 3, "h": 4},
                                 "object": {"object_id": 11, "name": "Glasses", "x": 1, "y": 2, "w": 2, "h": 1,
                                            "attributes": ["black"]}}]},
             {"image_id": 8, "objects": [], "relationships": []}]
    scene = load_scene(write(tmp_path, entry), image_id=7)
    assert scene.object(10).name == "man" and scene.object(11).name == "glasses"
    assert scene.object(11).attributes == ("black",)
    assert [(r.subject_id, r.predicate, r.object_id) for r in scene.relations] == [(10, "wearing", 11)]


def test_visual_genome_shared_file_selected_by_image_id():
    need_shared(VG_SCENES)
    scene = load_scene(VG_SCENES, image_id=4)
    assert scene.image_size_wh == (640, 480)
    chair = scene.object(1060303)
    assert chair.name == "chair" and "black" in chair.attributes
    assert any(r.predicate == "next to" and r.subject_id == 1060303 for r in scene.relations)
    couch = scene.object(1060310)
    assert couch.name == "couch" and "futon" in couch.aliases


@pytest.mark.parametrize("content, expected", [
    ("{\n  \"objects\": [\n    {\"id\": 1,}\n  ]\n}", "invalid JSON in .*scene.json at line 3"),
    ({"objects": [{"id": 5, "box_xywh": [1, 2, 3, 4]}]}, r"object #0 \(id 5\) has no name"),
    ({"objects": [{"id": 5, "name": "cup"}]}, r"object #0 \(id 5\) 'cup' has no box_xywh"),
    ({"objects": [{"id": 5, "name": "cup", "box_xywh": [1, 2, 3]}]}, r"expected box_xywh as \[x, y, w, h\]"),
    ({"objects": [{"id": 5, "name": "cup", "box_xywh": [1, 2, 0, 4]}]}, "positive box width"),
    ({"objects": [{"id": 1, "name": "cup", "box_xywh": [1, 2, 3, 4]}],
      "relations": [{"subject": 1, "predicate": "on", "object": 9}]}, "unknown object id 9"),
    ([{"image_id": 1, "objects": [{"object_id": 3, "names": ["cup"], "x": 1, "y": 1}], "relationships": []}],
     r"\(id 3\) 'cup' has no box"),
    ("[1, 2]", "expected a scene object or a list"),
    ({"objects": None}, "expected an 'objects' list, got NoneType"),
    ({"objects": [{"id": [1], "name": "cup", "box_xywh": [1, 2, 3, 4]}]}, "expected an id that is a number or a string"),
    ({"objects": [{"id": 1, "name": 5, "box_xywh": [1, 2, 3, 4]}]}, "expected a name that is a string"),
    ({"objects": [{"id": 1, "name": "cup", "attributes": 5, "box_xywh": [1, 2, 3, 4]}]}, "expected a word or a list"),
    ({"objects": [{"id": 1, "name": "cup", "box_xywh": ["1", 2, 3, 4]}]}, "expected four numbers in the box"),
    ({"objects": [{"id": 1, "name": "cup", "box_xywh": [1, 2, float("nan"), 4]}]}, "expected finite numbers"),
    ({"image_size_wh": ["a", "b"], "objects": []}, "expected a positive image width and height"),
    ({"objects": [], "relations": {"a": 1}}, "expected a 'relations' list"),
    ([{"image_id": 1, "objects": ["cup"], "relationships": []}], "object #0: expected an object, got 'cup'"),
    ([{"image_id": 1, "objects": [{"object_id": 1, "names": ["cup"], "x": 0, "y": 0, "w": "9", "h": 9}],
       "relationships": []}], "expected numbers in x, y, w, h"),
    ([{"image_id": 1, "objects": [], "relationships": ["x"]}], "relationship #0: expected an object"),
])
def test_bad_scene_files_give_one_clear_line(tmp_path, content, expected):
    with pytest.raises(SceneError, match=expected) as info:
        load_scene(write(tmp_path, content))
    assert "\n" not in str(info.value)


def test_missing_file_and_unknown_image_id(tmp_path):
    with pytest.raises(SceneError, match="scene file not found"):
        load_scene(tmp_path / "nope.json")
    two = [{"image_id": 1, "objects": [], "relationships": []}, {"image_id": 2, "objects": [], "relationships": []}]
    p = write(tmp_path, two)
    with pytest.raises(SceneError, match="no image with id 9; valid ids: 1, 2"):
        load_scene(p, image_id=9)
    with pytest.raises(SceneError, match="holds 2 images; choose one with an image id: 1, 2"):
        load_scene(p)


def test_unreadable_file(tmp_path):
    p = tmp_path / "bin.json"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SceneError, match="cannot read scene file"):
        load_scene(p)
