"""CenterNet and YOLO11n fused: calibration, per-class weighted box fusion, the --detector choice,
the second look over the fused detector, colours from masks, and the pictures.

Real models run on the shipped ``docs/second_look_coco9.png`` (COCO photo 9 three times) and, when
../shared/data/coco is there, on the 20 COCO photos. Tests that need the YOLO file fail without it
unless the set-up was ``--permissive`` (then they skip with that reason).
"""
from __future__ import annotations

import argparse
import json

import cv2
import numpy as np
import pytest

from perception.vision.annotate import draw_scene_graph, outlines_by_object, source_tag
from perception.vision.detector import CenterNetDetector, Detection, DetectorError, DetectorOptions, match_detections
from perception.vision.choice import add_detector_arguments
from perception.vision.fusion import (IDENTITY, YOLO11N_ON_CENTERNET, FusedDetector, ScoreCalibration,
                                      detector_from_args, detector_summary, fuse_detections, make_detector)
from perception.vision.image_graph import ImageGraphOptions, build_scene_graph, colour_names
from perception.vision.proposals import peaks
from perception.vision.second_look import FrameEvidence, LookOptions, SecondLook
from perception.scene import iou as iou_of
from perception.language.parser import parse
from test_detector import COCO, needs_coco
from test_yolo import SHIPPED, yolo_or_skip


@pytest.fixture(scope="module")
def shipped():
    return cv2.imread(str(SHIPPED))


@pytest.fixture(scope="module")
def fused():
    yolo_or_skip()
    return make_detector("both")


def test_calibration_is_monotone_and_checked():
    cal = YOLO11N_ON_CENTERNET
    xs = np.linspace(0, 1, 101)
    ys = [cal(x) for x in xs]
    assert all(b >= a for a, b in zip(ys, ys[1:])) and cal(0.0) == 0.0
    assert cal(0.1) > 0.1 and cal(0.9) < 0.9  # YOLO's low scores are worth more, its high ones less
    assert IDENTITY(0.37) == pytest.approx(0.37)
    with pytest.raises(ValueError, match="increasing"):
        ScoreCalibration((0.0, 0.5, 0.4), (0.0, 0.1, 0.2))
    with pytest.raises(ValueError, match="equally long"):
        ScoreCalibration((0.0, 1.0), (0.0,))


def test_fusion_averages_agreeing_boxes_and_keeps_lone_ones():
    a = [Detection("cup", 0.4, (10.0, 10.0, 20.0, 20.0), source="centernet"),
         Detection("bowl", 0.5, (100.0, 100.0, 40.0, 20.0), source="centernet"),
         Detection("chair", 0.12, (0.0, 50.0, 30.0, 30.0), source="centernet")]
    b = [Detection("cup", 0.6, (12.0, 10.0, 20.0, 20.0), source="yolo11n"),
         Detection("cup", 0.3, (200.0, 10.0, 20.0, 20.0), source="yolo11n"),
         Detection("chair", 0.4, (1.0, 50.0, 30.0, 30.0), source="yolo11n"),
         Detection("wine glass", 0.5, (100.0, 100.0, 40.0, 20.0), source="yolo11n")]
    out = {(d.class_name, round(d.box_xywh[0])): d for d in fuse_detections([a, b], 0.55, agree_min=0.2)}
    cup = out[("cup", 11)]
    assert cup.score == pytest.approx(1 - 0.6 * 0.4) and cup.source == "centernet+yolo11n"
    assert cup.box_xywh[0] == pytest.approx((10 * 0.4 + 12 * 0.6) / 1.0)
    assert out[("cup", 200)].score == 0.3 and out[("cup", 200)].source == "yolo11n"
    # a weak peak agreeing with a box does not raise it: the best member's score stands
    assert out[("chair", 1)].score == pytest.approx(0.4)
    # other classes are never fused, however much they overlap
    assert out[("bowl", 100)].source == "centernet" and out[("wine glass", 100)].source == "yolo11n"
    assert [d.score for d in fuse_detections([a, b])] == sorted((d.score for d in fuse_detections([a, b])), reverse=True)


def test_make_detector_choices_and_lines(tmp_path, monkeypatch):
    cn = make_detector("centernet")
    assert isinstance(cn, CenterNetDetector) and detector_summary(cn, "centernet") == "detector: centernet"
    assert "CenterNet alone" in detector_summary(cn, None) and "scripts/setup.sh" in detector_summary(cn, None)
    with pytest.raises(DetectorError, match="expected one of centernet, yolo, both"):
        make_detector("ssd")
    monkeypatch.setenv("ASSISTANT_MODELS_DIR", str(tmp_path))  # nothing installed there
    assert isinstance(make_detector(None), CenterNetDetector)
    (tmp_path / "yolo11n.onnx").write_bytes(b"x")  # a file left behind by an earlier set-up ...
    (tmp_path / "PERMISSIVE").write_text("x")     # ... does not count after a --permissive one
    assert isinstance(make_detector(None), CenterNetDetector)
    line = detector_summary(make_detector(None), None)       # and the start-up line says it was chosen
    assert "--permissive" in line and "not installed" not in line
    (tmp_path / "yolo11n.onnx").unlink()
    with pytest.raises(DetectorError, match="not installed"):
        make_detector("both")
    p = argparse.ArgumentParser()
    add_detector_arguments(p)
    args = p.parse_args(["--detector", "centernet"])
    args.score_min, args.class_score_min = 0.4, ["dining table=0.2"]
    det = detector_from_args(args)
    assert det.options.score_min == 0.4 and det.options.threshold("dining table") == 0.2


def test_fused_detector_on_a_shipped_photo(fused, shipped):
    assert isinstance(fused, FusedDetector) and fused.name == "centernet+yolo11n"
    assert detector_summary(fused, None) == "detector: centernet+yolo11n (fused)"
    dets = fused.detect(shipped)
    assert all(d.score >= 0.3 for d in dets) and dets == sorted(dets, key=lambda d: -d.score)
    sources = {d.source for d in dets}
    assert "centernet+yolo11n" in sources, sources
    bowls = [d for d in dets if d.class_name == "bowl"]
    cn_bowls = [d for d in CenterNetDetector().detect(shipped) if d.class_name == "bowl"]
    assert len(bowls) >= max(3, len(cn_bowls))
    yolo_alone = make_detector("yolo").detect(shipped)
    assert yolo_alone and {d.source for d in yolo_alone} == {"yolo11n"}


def test_second_look_over_the_fused_detector_reuses_the_frame_and_tiles_with_centernet(fused, shipped, monkeypatch):
    runs = []
    for d in fused.detectors:  # a spy on each backend: which one runs, on what size of image
        real = d.detect_with
        monkeypatch.setattr(d, "detect_with", lambda image, options, real=real, name=d.name:
                            (runs.append((name, image.shape[:2])), real(image, options))[1])
    ev = FrameEvidence([shipped], fused, options=LookOptions())
    assert sorted(runs) == [("centernet", shipped.shape[:2]), ("yolo11n", shipped.shape[:2])]  # once each
    scene = ev.scene()
    look = SecondLook(ev, scene)
    result = look.look_again(parse("the broccoli on the left"), scene)
    frame_runs = [r for r in runs if r[1] == shipped.shape[:2]]
    assert len(frame_runs) == 2, "the second look reads the frame's pass again, it does not rerun it"
    assert {name for name, size in runs if size != shipped.shape[:2]} == {"centernet"}, "tiles: CenterNet alone"
    assert "broccoli" in [o.name for o in result.scene.objects]
    assert all(d.source for d in look.detections)


def test_colour_comes_from_the_mask_when_there_is_one():
    image = np.full((100, 100, 3), 255, np.uint8)                  # a white table ...
    cv2.circle(image, (25, 25), 18, (0, 0, 230), -1)               # ... and a red cup in the box's corner

    class DiscMask:  # a mask as InstanceMask gives it: bits over the box from its top-left corner
        origin_xy = (0, 0)

        def box_pixels(self):
            yy, xx = np.mgrid[0:80, 0:80]
            return (xx - 25) ** 2 + (yy - 25) ** 2 <= 17 ** 2

    box = (0.0, 0.0, 80.0, 80.0)
    assert colour_names(image, box) == ("white",)
    assert colour_names(image, box, mask=DiscMask()) == ("red",)
    det = Detection("cup", 0.9, box, mask=DiscMask())
    assert build_scene_graph(image, [det]).objects[0].attributes == ("red",)
    off = ImageGraphOptions(mask_colours=False)
    assert build_scene_graph(image, [det], off).objects[0].attributes == ("white",)


def test_the_scene_picture_outlines_masks_and_says_who_found_what(shipped):
    seg = yolo_or_skip("yolo11n-seg")
    det = FusedDetector([CenterNetDetector(), seg], [IDENTITY, YOLO11N_ON_CENTERNET])
    dets = det.detect(shipped)
    scene = build_scene_graph(shipped, dets)
    outlines = outlines_by_object(dets)
    assert outlines and all(len(c) >= 1 for c in outlines.values())
    plain = draw_scene_graph(shipped, scene)
    drawn = draw_scene_graph(shipped, scene, outlines=outlines, sources={k + 1: d.source for k, d in enumerate(dets)})
    assert drawn.shape == plain.shape and (drawn != plain).any()
    assert source_tag("centernet+yolo11n-seg") == "C+Y" and source_tag("yolo11n") == "Y"


@needs_coco
def test_fused_recall_beats_each_detector_on_the_coco_photos(fused):
    entries = json.loads((COCO / "boxes_compact.json").read_text())
    totals = {"centernet": [0, 0], "both": [0, 0]}
    cn = CenterNetDetector()
    gt_n = tables = 0
    for e in entries:
        image = cv2.imread(str(COCO / "images" / e["file_name"]))
        truths = [(o["category"], o["bbox_xywh"]) for o in e["objects"] if not o.get("iscrowd")]
        gt_n += len(truths)
        for name, d in (("centernet", cn), ("both", fused)):
            dets = d.detect(image)
            pairs = match_detections(dets, truths)
            totals[name][0] += len(pairs)
            totals[name][1] += len(dets)
            if name == "both":
                tables += sum(truths[i][0] == "dining table" for i in pairs.values())
    recall = {k: v[0] / gt_n for k, v in totals.items()}
    precision = {k: v[0] / v[1] for k, v in totals.items()}
    # measured: CenterNet 0.34 / 0.63, fused 0.55 / 0.61 at 0.3
    assert recall["both"] >= recall["centernet"] + 0.12, recall
    assert precision["both"] >= 0.55, precision
    assert tables >= 3, "CenterNet finds no dining table at 0.3; the fused detector finds most"


def test_serve_sessions_look_again_at_the_photo_and_at_client_frames(shipped, tmp_path):
    """``assistant serve --image``: each session's engine has its own second look of the frame, and
    what it adds joins that session's view (so its questions and pictures name the added objects)."""
    from assistant.serve import build_app, build_serve_parser
    from dialogue.channel import Utterance

    photo = tmp_path / "coco9.png"  # the first of the three panels: the photo itself
    cv2.imwrite(str(photo), shipped[:, : shipped.shape[1] // 3])
    _, service, _ = build_app(build_serve_parser().parse_args(["--no-log", "--image", str(photo), "--detector", "centernet"]))
    assert service.view.evidence is not None
    sess = service.open_session()
    assert sess.engine.looker is not None and sess.engine.looker.inner.evidence is service.view.evidence
    before = len(sess.view.scene.objects)
    sess.engine.handle(Utterance("the bowl on the left"))
    assert len(sess.engine.scene.objects) > before, "the second look adds the weak bowls of the frame"
    assert sess.view.scene is sess.engine.scene and sess.view.version == service.view.version
    assert len(service.view.scene.objects) == before, "other sessions start from the frame's own scene"
    ok, png = cv2.imencode(".png", shipped)
    view = service.set_frame(png.tobytes())
    assert view.evidence is not None and view.scene.source == "client frame"
    service.renew_engine(sess)
    assert sess.engine.looker.inner.evidence is view.evidence
    service.close_session(sess)


def test_the_served_frame_outlines_the_seg_model_masks(shipped, tmp_path):
    from assistant.serve import build_app, build_serve_parser

    yolo_or_skip("yolo11n-seg")
    photo = tmp_path / "coco9.png"
    cv2.imwrite(str(photo), shipped[:, : shipped.shape[1] // 3])
    common = ["--no-log", "--image", str(photo), "--detector", "yolo"]
    _, seg, _ = build_app(build_serve_parser().parse_args([*common, "--yolo-model", "yolo11n-seg"]))
    _, boxes, _ = build_app(build_serve_parser().parse_args(common))
    assert seg._outlines(seg.view, None) and boxes._outlines(boxes.view, None) is None
    with_masks = cv2.imdecode(np.frombuffer(seg.frame_png(), np.uint8), cv2.IMREAD_COLOR)
    assert with_masks.shape[:2] == (shipped.shape[0], shipped.shape[1] // 3)
    assert (with_masks == 255).all(axis=2).sum() > (cv2.imread(str(photo)) == 255).all(axis=2).sum() + 100


def test_the_fused_peaks_are_every_box_of_both_detectors_not_centernets_hundred(fused, shipped):
    # CenterNet gives 100 peaks, YOLO11n 300: the fused detector's peaks are not cut at 100
    all_peaks = peaks(fused, shipped)
    assert len(all_peaks) > 100 and all_peaks == sorted(all_peaks, key=lambda d: -d.score)
    assert len(peaks(fused.detectors[0], shipped)) == 100


@needs_coco
def test_the_second_look_reads_weak_peaks_down_to_its_threshold_in_a_busy_frame(fused):
    # COCO 196 (a table of bowls, carrots, spoons): over 100 fused peaks score >= 0.1; every backend's
    # box of 0.1 or more (on CenterNet's scale) is among the peaks the second look reads, in itself
    # or in a fused box of its class
    image = cv2.imread(str(COCO / "images" / "000000000196.jpg"))
    all_peaks = peaks(fused, image)
    assert sum(d.score >= 0.1 for d in all_peaks) > 100
    raw = DetectorOptions(score_min=0.0, merge_iou=1.0, max_detections=300)
    for backend, cal in zip(fused.detectors, fused.calibrations):
        for d in backend.detect_with(image, raw):
            if cal(d.score) >= 0.1:
                assert any(p.class_name == d.class_name and iou_of(p.box_xywh, d.box_xywh) >= 0.55 for p in all_peaks), d


def test_the_second_look_takes_a_weak_box_of_an_unseen_class_that_both_detectors_found(fused, shipped):
    ev = FrameEvidence([shipped], fused, options=LookOptions(verify=False))
    assert ev.found_by_all(Detection("kite", 0.2, (0.0, 0.0, 9.0, 9.0), source="centernet+yolo11n"))
    assert not ev.found_by_all(Detection("kite", 0.2, (0.0, 0.0, 9.0, 9.0), source="yolo11n"))
    alone = FrameEvidence([shipped], CenterNetDetector(), options=LookOptions(verify=False))
    assert not alone.found_by_all(Detection("kite", 0.2, (0.0, 0.0, 9.0, 9.0), source="centernet"))


@needs_coco
def test_boxes_both_detectors_found_are_the_better_evidence_for_an_unseen_class(fused):
    """On the 20 COCO photos: of the weak peaks (>= 0.15) of classes a frame lacks, the ones both
    detectors found are right more often than the ones a full frame and a tile agree on (measured
    0.30 against 0.11), and the second look offers every one of them."""
    entries = json.loads((COCO / "boxes_compact.json").read_text())
    tally = {"both": [0, 0], "frame and tile": [0, 0]}
    offered = 0
    for e in entries:
        image = cv2.imread(str(COCO / "images" / e["file_name"]))
        truths = [(o["category"], o["bbox_xywh"]) for o in e["objects"] if not o.get("iscrowd")]
        ev = FrameEvidence([image], fused, options=LookOptions(verify=False))
        present = {d.class_name for d in ev.detections}
        for d in peaks(fused, image):
            if d.class_name in present or d.score < 0.15:
                continue
            right = any(c == d.class_name and iou_of(d.box_xywh, b) >= 0.5 for c, b in truths)
            tiles = [t for t in ev.tiles() if t.class_name == d.class_name and t.score >= 0.15]
            kinds = (["both"] if ev.found_by_all(d) else []) + \
                    (["frame and tile"] if any(iou_of(d.box_xywh, t.box_xywh) >= 0.5 for t in tiles) else [])
            for k in kinds:
                tally[k][0] += 1
                tally[k][1] += right
            if "both" in kinds:
                found = ev.class_candidates(d.class_name, present=False)
                offered += any(iou_of(d.box_xywh, f.box_xywh) >= 0.5 for f in found)  # it or a merged twin
    precision = {k: v[1] / max(1, v[0]) for k, v in tally.items()}
    assert tally["both"][0] >= 10 and precision["both"] > precision["frame and tile"], (tally, precision)
    assert offered == tally["both"][0]


def test_annotated_question_and_result_outline_the_seg_masks(shipped, tmp_path):
    """``--image ... --yolo-model yolo11n-seg --annotate DIR``: the photo's source gives the masks'
    outlines of its scene, and the question and result pictures draw them in the option's / the
    highlight colour (without outlines those contour pixels keep the photo's colours)."""
    yolo_or_skip("yolo11n-seg")
    from assistant.channels import ScriptedChannel
    from assistant.cli import build_parser
    from assistant.wiring import AnnotatingChannel, SceneSource
    from dialogue.channel import Prompt
    from perception.vision.annotate import HIGHLIGHT_BGR, OPTION_COLOURS_BGR

    photo = tmp_path / "photo.png"
    cv2.imwrite(str(photo), shipped)
    source = SceneSource(build_parser().parse_args(["--image", str(photo), "--yolo-model", "yolo11n-seg"]))
    try:
        scene, image = source.next()
        outlines = source.outlines()
    finally:
        source.close()
    assert outlines and set(outlines) <= {o.id for o in scene.objects}
    oid = max(outlines, key=lambda k: sum(len(c) for c in outlines[k]))
    x, y, w, h = scene.object(oid).box_xywh
    points = np.concatenate([c.reshape(-1, 2) for c in outlines[oid]])
    # inside the object's box, give or take the fused box's shift from YOLO's (the mask is over YOLO's)
    dx, dy = 0.1 * w + 2, 0.1 * h + 2
    assert (points[:, 0] >= x - dx).all() and (points[:, 0] <= x + w + dx).all()
    assert (points[:, 1] >= y - dy).all() and (points[:, 1] <= y + h + dy).all()

    def share(picture, bgr):  # contour points drawn in that colour
        return float(np.mean([tuple(picture[py, px]) == tuple(bgr) for px, py in points
                              if 0 <= py < picture.shape[0] and 0 <= px < picture.shape[1]]))

    pictures = {}
    for name, given in (("with", outlines), ("without", None)):
        channel = AnnotatingChannel(ScriptedChannel([]), tmp_path / name)
        channel.show(scene, image, given)
        channel.say(Prompt("Which one?", "question", options=("the bowl",), option_ids=(oid,)))
        channel.result(oid)
        pictures[name] = [cv2.imread(str(p)) for p in channel.written]
    (q_with, r_with), (q_without, r_without) = pictures["with"], pictures["without"]
    assert share(q_with, OPTION_COLOURS_BGR[0]) > 0.8 > 0.2 > share(q_without, OPTION_COLOURS_BGR[0])
    assert share(r_with, HIGHLIGHT_BGR) > 0.8 > 0.2 > share(r_without, HIGHLIGHT_BGR)
