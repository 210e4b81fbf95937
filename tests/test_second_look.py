"""The second look: peaks, tiles, votes over frames, the look for a named thing, honest words, the
ImageNet classifier. The real CenterNet and EfficientNet-Lite2 run on drawn pictures and (when
../shared is there) on the Visual Genome photos."""
from __future__ import annotations

import io
import json

import cv2
import numpy as np
import pytest

from conftest import SHARED, need_shared, write_video
from dialogue.channel import Utterance
from dialogue.engine import DialogueEngine
from dialogue.honest import unknown_noun_text
from perception.vision.detector import Detection, DetectorOptions
from perception.vision.detector import CenterNetDetector, coco_class_names
from perception.vision.image_graph import default_detector
from perception.language.parser import parse
from perception.language.words import default_words
from perception.vision.proposals import class_agnostic, peaks, select, tile_boxes, tile_peaks, vote
from perception.scene import iou
from perception.vision.second_look import (FrameEvidence, LookOptions, SecondLook, SceneLooker, detector_classes_for,
                                    requests_from)

VG = SHARED / "data" / "vg" / "images"


def drawn(disc=True, shift=0):
    """A red disc over a flat rectangle: the real detector sees a red kite in it."""
    img = np.full((360, 480, 3), 235, np.uint8)
    cv2.rectangle(img, (60, 200), (420, 330), (40, 90, 160), -1)
    if disc:
        cv2.circle(img, (200 + shift, 160), 30, (30, 30, 200), -1)
    return img


def test_tiles_cover_the_frame_and_overlap():
    tiles = tile_boxes((640, 480), 2, 0.25)
    assert len(tiles) == 4
    assert min(x for x, _, _, _ in tiles) == 0 and max(x + w for x, _, w, _ in tiles) == 640
    assert max(y + h for _, y, _, h in tiles) == 480
    (x0, _, w0, _), (x1, _, _, _) = tiles[0], tiles[1]
    assert x1 < x0 + w0  # neighbours overlap
    with pytest.raises(ValueError, match="grid"):
        tile_boxes((640, 480), 0)


def test_vote_keeps_what_most_frames_see_and_averages_boxes():
    a = Detection("cup", 0.6, (10, 10, 20, 20))
    frames = [[a, Detection("bowl", 0.4, (100, 100, 30, 30))],
              [Detection("cup", 0.4, (12, 10, 20, 20))],
              [Detection("cup", 0.5, (14, 10, 20, 20)), Detection("cup", 0.9, (300, 300, 10, 10))]]
    out = vote(frames, 0.5)
    assert [d.class_name for d in out] == ["cup"]  # the bowl and the second cup are seen once in three
    assert out[0].box_xywh[0] == pytest.approx(12.0) and out[0].score == pytest.approx(0.5)
    assert vote([[a]]) == [a] and vote([]) == []
    assert len(vote(frames, 0.3)) == 3
    with pytest.raises(ValueError, match="min_share"):
        vote(frames, 0.0)


def test_peaks_reproduce_the_detector_and_hold_everything_below_it():
    det = default_detector()
    img = drawn()
    all_peaks = peaks(det, img)
    assert len(all_peaks) >= 50 and all_peaks == sorted(all_peaks, key=lambda d: -d.score)
    assert select(all_peaks, det.options) == det.detect(img)
    assert any(d.score < det.options.score_min for d in all_peaks)
    boxes = class_agnostic(all_peaks, 0.6, 0.002, (480, 360))
    assert boxes and all(iou(a, b) < 0.6 for i, a in enumerate(boxes) for b in boxes[i + 1:])
    tiled = tile_peaks(det, img)
    assert tiled and all(0 <= d.box_xywh[0] and d.box_xywh[0] + d.box_xywh[2] <= 480.5 for d in tiled)


def test_requests_and_detector_classes():
    graph = parse("the leftmost mug next to the sofa")
    reqs = {r.noun: r for r in requests_from(graph)}
    assert reqs["mug"].need == 2 and reqs["mug"].target and not reqs["sofa"].target
    assert detector_classes_for("mug", ("cup", "couch")) == ("cup",)
    assert detector_classes_for("sofa", ("cup", "couch")) == ("couch",)
    assert detector_classes_for("lamp", ("cup", "couch")) == ()
    assert [r.noun for r in requests_from(parse("the red thing"))] == []


def test_a_kind_of_a_detector_class_is_looked_for_as_that_class():
    # the matcher takes an armchair for a chair; the second look looks for chairs when told "armchair"
    wn, names = default_words().wordnet, coco_class_names()
    assert detector_classes_for("armchair", names, wn) == ("chair",)
    assert detector_classes_for("sedan", names, wn) == ("car",)
    assert detector_classes_for("duck", names, wn) == ("bird",)
    assert detector_classes_for("cyclist", names, wn) == ("person",)
    assert detector_classes_for("mug", names, wn) == ("cup",)          # everyday names as before
    # a speaker or a pitcher is also a made thing: no person; a poster is first a placard
    for noun in ("speaker", "pitcher", "poster", "lamp", "curtain", "pillow", "shelf"):
        assert detector_classes_for(noun, names, wn) == (), noun
    assert detector_classes_for("armchair", names) == ()                 # without WordNet: names only


def test_a_kind_of_a_class_gets_the_classes_second_look_and_no_dont_know():
    img = cv2.imread(str(need_shared(VG / "5.jpg")))
    ev = FrameEvidence([img], default_detector())
    engine = DialogueEngine(SecondLook(ev).scene, looker=SecondLook(ev))
    turn = engine.handle(Utterance("the armchair"))
    look = next(e for e in turn.events if e.kind == "looked_again")
    assert look.data["requests"][0]["classes"] == ["chair"] and look.data["unknown"] == []
    assert "don't know" not in turn.prompts[0].text and "chair" in turn.prompts[0].text


def test_frames_are_voted_into_one_scene():
    det = default_detector()
    seen = FrameEvidence([drawn(), drawn(shift=2), drawn(disc=False)], det)
    gone = FrameEvidence([drawn(), drawn(disc=False), drawn(disc=False)], det)
    assert "kite" in [d.class_name for d in seen.detections]  # seen in two frames of three
    assert "kite" not in [d.class_name for d in gone.detections]  # seen in one of three
    with pytest.raises(ValueError, match="at least one frame"):
        FrameEvidence([], det)


def test_second_look_finds_what_the_first_missed_and_logs_it():
    img = cv2.imread(str(need_shared(VG / "4.jpg")))
    ev = FrameEvidence([img], default_detector())
    look = SecondLook(ev)
    assert isinstance(look, SceneLooker)
    assert "teddy bear" not in look.scene.names()  # under the detector's threshold
    res = look.look_again(parse("the teddy bear on the sofa"))
    bears = [o for o in res.added if o.name == "teddy bear"]
    assert bears and iou(bears[0].box_xywh, (211, 251, 52, 57)) >= 0.5
    assert res.scene.object(bears[0].id) is bears[0] and any(r.subject_id == bears[0].id for r in res.scene.relations)
    assert [o.id for o in res.scene.objects[: len(look.scene.objects) - len(res.added)]] == \
        list(range(1, len(res.scene.objects) - len(res.added) + 1))  # old objects keep their ids
    entry = res.log["added"][0]
    assert entry["name"] == "teddy bear" and "second look" in entry["how"] and res.log["options"]["score_min"] == 0.1
    # nothing of a class the photo lacks, when the frame's views do not agree on it
    assert SecondLook(ev).look_again(parse("the banana")).added == ()


def test_unknown_nouns_are_reported_and_spoken_honestly():
    img = cv2.imread(str(need_shared(VG / "5.jpg")))
    ev = FrameEvidence([img], default_detector())
    look = SecondLook(ev)
    assert look.look_again(parse("the radiator")).unknown == ("radiator",)
    engine = DialogueEngine(look.scene, looker=SecondLook(ev))
    turn = engine.handle(Utterance("the radiator"))
    assert [e.kind for e in turn.events][:3] == ["heard", "parsed", "looked_again"]
    assert turn.prompts[0].text.startswith("I don't know what a radiator looks like yet; I can see: ")
    turn = engine.handle(Utterance("the chair"))  # a detector class: never "don't know"
    assert "don't know" not in turn.prompts[0].text


def test_honest_wording():
    assert unknown_noun_text("I can't see a heater. I can see: a cup.", "heater") == \
        "I don't know what a heater looks like yet; I can see: a cup."
    assert unknown_noun_text("I can't see an oven. Do you mean the red box?", "oven") == \
        "I don't know what an oven looks like yet. Do you mean the red box?"
    assert unknown_noun_text("Do you mean the cup?", "heater") == "Do you mean the cup?"


def test_look_options_are_checked():
    with pytest.raises(ValueError, match="score_min"):
        LookOptions(score_min=1.5)
    with pytest.raises(ValueError, match="when"):
        LookOptions(when="sometimes")
    assert LookOptions().as_dict()["classifier"] is False and LookOptions().verify is True
    import argparse

    from assistant.argtypes import add_look_arguments, look_options

    ap = argparse.ArgumentParser()
    add_look_arguments(ap)
    assert look_options(ap.parse_args([])).verify and not look_options(ap.parse_args(["--no-verify"])).verify


def test_a_missing_classifier_leaves_weak_peaks_unconfirmed(tmp_path, monkeypatch, capsys):
    from assistant.cli import main
    from perception.vision import classifier

    def missing(path=None):
        raise classifier.ClassifierError("the ImageNet classifier is not installed: pip install ...")

    monkeypatch.setattr(classifier, "locate_classifier_weights", missing)  # no package: a true boundary
    photo = tmp_path / "drawn.png"
    cv2.imwrite(str(photo), drawn())
    monkeypatch.setattr("sys.stdin", io.StringIO("the kite\n"))
    assert main(["--image", str(photo), "--no-log"]) == 0
    captured = capsys.readouterr()
    assert "weak peaks go unconfirmed (the ImageNet classifier is not installed" in captured.err
    assert '"status": "grounded"' in captured.out
    monkeypatch.setattr("sys.stdin", io.StringIO("the kite\n"))
    assert main(["--image", str(photo), "--no-log", "--classifier"]) != 0  # asked for by name: an error
    assert "not installed" in capsys.readouterr().err


def test_cli_second_look_on_a_photo(monkeypatch, capsys):
    from assistant.cli import main

    photo = need_shared(VG / "4.jpg")
    for flag, found in (("on", True), ("off", False)):
        monkeypatch.setattr("sys.stdin", io.StringIO("the teddy bear on the sofa\n"))
        assert main(["--image", str(photo), "--no-log", "--second-look", flag]) == 0
        result = json.loads([ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("{")][-1])
        assert (result["status"] == "grounded" and result["name"] == "teddy bear") is found


def test_camera_frames_option(tmp_path, monkeypatch, capsys):
    from assistant.cli import main
    from perception.vision.camera import open_camera

    video = write_video(tmp_path / "cam.avi", [drawn()] * 20)
    cam = open_camera(str(video))
    frames = cam.read_frames(3)
    assert len(frames) == 3 and cam.frames_read == 5 + 3
    cam.close()
    monkeypatch.setattr("sys.stdin", io.StringIO("the kite\n"))
    assert main(["--camera", str(video), "--frames", "4", "--no-log"]) == 0
    assert '"name": "kite"' in capsys.readouterr().out
    monkeypatch.setattr("sys.stdin", io.StringIO(""))
    assert main(["--camera", str(video), "--frames", "0", "--no-log"]) == 2
    assert "--frames: expected at least 1" in capsys.readouterr().err


def test_views_are_fused_weighted_box_and_noisy_or():
    from perception.vision.proposals import fuse_views

    full = [Detection("cup", 0.2, (100, 100, 40, 40)), Detection("cup", 0.25, (300, 300, 20, 20))]
    tiles = [Detection("cup", 0.3, (104, 100, 40, 44)), Detection("bowl", 0.5, (100, 100, 40, 40))]
    out = fuse_views([full, tiles], 0.5)
    cup = [d for d in out if d.class_name == "cup" and d.box_xywh[0] < 200]
    assert len(cup) == 1 and cup[0].score == pytest.approx(1 - 0.8 * 0.7)  # two views agree: stronger
    assert cup[0].box_xywh[0] == pytest.approx((100 * 0.2 + 104 * 0.3) / 0.5, abs=0.01)  # score-weighted box
    assert Detection("cup", 0.25, (300, 300, 20, 20)) in out  # one view: kept as it was
    assert [d.class_name for d in out].count("bowl") == 1  # classes never fuse
    assert out == sorted(out, key=lambda d: -d.score)
    # at most one box per view in a fused object: two boxes of one view stay two objects
    twice = fuse_views([[Detection("cup", 0.3, (0, 0, 10, 10)), Detection("cup", 0.2, (1, 0, 10, 10))]])
    assert len(twice) == 2 and fuse_views([]) == []


def test_classifier_confirms_weak_peaks_of_a_class_the_frame_lacks():
    coco = SHARED / "data" / "coco" / "images"
    img = cv2.imread(str(need_shared(coco / "000000000241.jpg")))
    det = CenterNetDetector()  # CenterNet alone scores this purse weakly (fused with YOLO11n it needs no confirming)
    found = SecondLook(FrameEvidence([img], det)).look_again(parse("the purse on the floor"))
    bags = [e for e in found.log["added"] if e["name"] == "handbag"]
    assert bags and "confirmed by the classifier" in bags[0]["how"]
    assert iou(bags[0]["box_xywh"], (342, 468, 65, 72)) >= 0.5
    off = SecondLook(FrameEvidence([img], det, options=LookOptions(verify=False))).look_again(parse("the purse"))
    assert not [e for e in off.log["added"] if e["name"] == "handbag"]  # 0.15 in one view: not enough alone
    # a poster the classifier half takes for a screen (0.16 of its probability) is not a tv
    vg4 = cv2.imread(str(need_shared(VG / "4.jpg")))
    assert SecondLook(FrameEvidence([vg4], det)).look_again(parse("the tv")).added == ()
