"""YOLO11n (Ultralytics export with NMS), its masks, and the set-up step that installs it.

The real-model checks run YOLO11n and YOLO11n-seg on a picture the project ships
(``docs/second_look_coco9.png``: COCO photo 9, a lunch box of bowls with broccoli, three times side by
side) and, when ../shared/data/coco is there, on the 20 COCO photos. Without the YOLO files they fail,
saying how to install them, unless ``scripts/setup.sh --permissive`` chose to go without (then they skip).
"""
from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception.vision.detector import DetectorError, DetectorOptions
from perception.vision.yolo import (InstanceMask, UltralyticsNmsDetector, decode_nms_rows, letterbox,
                                    locate_yolo_model, permissive_setup, yolo_installed)

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "docs" / "second_look_coco9.png"
sys.path.insert(0, str(ROOT / "scripts"))


def yolo_or_skip(name: str = "yolo11n", **kw) -> UltralyticsNmsDetector:
    if not yolo_installed(name):
        if permissive_setup():
            pytest.skip(f"{name} is not installed: a permissive set-up (scripts/setup.sh --permissive) has no AGPL-3.0 models")
        pytest.fail(f"{name} is not installed: run scripts/setup.sh (or scripts/setup.sh --permissive to go without)")
    return UltralyticsNmsDetector(name, **kw)


@pytest.fixture(scope="module")
def shipped():
    image = cv2.imread(str(SHIPPED))
    assert image is not None, f"cannot read {SHIPPED}"
    return image


def test_locate_yolo_model_says_how_to_install(tmp_path, monkeypatch):
    monkeypatch.setenv("ASSISTANT_MODELS_DIR", str(tmp_path))
    with pytest.raises(DetectorError, match=r"not installed in .*scripts/setup\.sh.*--detector centernet"):
        locate_yolo_model()
    with pytest.raises(DetectorError, match="YOLO model not found"):
        locate_yolo_model(tmp_path / "nothing.onnx")
    with pytest.raises(DetectorError, match="expected one of yolo11n, yolo11n-seg"):
        locate_yolo_model(None, "yolo99")
    assert not yolo_installed() and not permissive_setup()
    (tmp_path / "PERMISSIVE").write_text("x")
    assert permissive_setup()
    (tmp_path / "yolo11n.onnx").write_bytes(b"x")
    assert locate_yolo_model() == tmp_path / "yolo11n.onnx"


def test_decode_nms_rows_undoes_the_letterbox_and_applies_thresholds():
    # image 200 x 100 -> scale 3.2 into 640, padded 160 px top and bottom
    canvas, scale, pad_x, pad_y = letterbox(np.zeros((100, 200, 3), np.uint8))
    assert canvas.shape == (640, 640, 3) and scale == pytest.approx(3.2) and (pad_x, pad_y) == (0, 160)
    rows = np.array([[[32, 192, 96, 256, 0.9, 41],        # cup: (10, 10) 20 x 20
                      [320, 160 + 160, 640, 480, 0.2, 39],  # bottle below the 0.3 threshold
                      [0, 0, 0, 0, 0.0, 0],               # padding row
                      [33, 193, 97, 257, 0.5, 41]]], np.float32)  # a duplicate of the cup
    names = [f"c{i}" for i in range(80)]
    names[41], names[39] = "cup", "bottle"
    dets = decode_nms_rows(rows, names, (200, 100), scale, (pad_x, pad_y), DetectorOptions(), source="yolo11n")
    assert [d.class_name for d in dets] == ["cup"]
    assert dets[0].box_xywh == pytest.approx((10.0, 10.0, 20.0, 20.0), abs=0.01) and dets[0].source == "yolo11n"
    low = decode_nms_rows(rows, names, (200, 100), scale, (pad_x, pad_y),
                          DetectorOptions(class_score_min=(("bottle", 0.1),)))
    assert sorted(d.class_name for d in low) == ["bottle", "cup"]
    with pytest.raises(DetectorError, match="rows of at least 6"):
        decode_nms_rows(np.zeros((1, 3, 4)), names, (200, 100), 1.0, (0, 0))


def test_instance_mask_comes_from_the_prototypes_in_image_pixels():
    protos = np.full((32, 160, 160), -5.0, np.float32)
    protos[0, 40:80, 20:60] = 5.0          # prototype cells 4 px of the 640 input each
    coeffs = np.zeros(32, np.float32)
    coeffs[0] = 1.0
    # image 320 x 320: scale 2, no padding; cells 20-60 / 40-80 -> image x 40-120, y 80-160
    mask = InstanceMask(coeffs, protos, (2.0, 0, 0, 320, 320), (20.0, 60.0, 120.0, 120.0))
    bits = mask.box_pixels()
    assert bits.shape == (120, 120) and mask.origin_xy == (20, 60)
    ys, xs = np.nonzero(bits)
    assert (xs.min() + 20, xs.max() + 20) == pytest.approx((40, 119), abs=2)
    assert (ys.min() + 60, ys.max() + 60) == pytest.approx((80, 159), abs=2)
    assert mask.area_px() == pytest.approx(80 * 80, rel=0.1)


def test_yolo11n_on_a_shipped_photo(shipped):
    det = yolo_or_skip()
    assert det.name == "yolo11n" and det.model_path.name == "yolo11n.onnx"
    raw = det.detect_with(shipped, DetectorOptions(score_min=0.0, max_detections=300))
    bowls = [d for d in raw if d.class_name == "bowl" and d.score >= 0.4]
    assert len(bowls) >= 3, raw[:6]
    assert any(d.class_name == "broccoli" and d.score >= 0.3 for d in raw)
    assert min(d.score for d in raw) < 0.25, "the set-up lowers the 0.25 score cut baked into the graph"
    h, w = shipped.shape[:2]
    assert all(0 <= d.box_xywh[0] and d.box_xywh[0] + d.box_xywh[2] <= w + 0.01 and d.box_xywh[3] <= h for d in raw)
    assert all(d.mask is None for d in raw)
    assert det.detect(cv2.cvtColor(shipped, cv2.COLOR_BGR2GRAY))  # gray input is accepted


def test_yolo11n_seg_masks_lie_inside_their_boxes(shipped):
    det = yolo_or_skip("yolo11n-seg")
    dets = det.detect(shipped)
    bowls = [d for d in dets if d.class_name == "bowl"]
    assert bowls and all(d.mask is not None for d in dets)
    for d in bowls:
        bits = d.mask.box_pixels()
        area = d.box_xywh[2] * d.box_xywh[3]
        assert bits.shape[0] <= d.box_xywh[3] + 2 and bits.shape[1] <= d.box_xywh[2] + 2
        assert 0.3 * area <= bits.sum() <= area, (d, int(bits.sum()))
    no_masks = yolo_or_skip("yolo11n-seg", masks=False).detect(shipped)
    assert [d.box_xywh for d in no_masks] == [d.box_xywh for d in dets] and all(d.mask is None for d in no_masks)


def test_a_file_of_another_layout_is_refused_in_one_line(tmp_path):
    from test_detector import _yolo_head, write_tiny_yolo_onnx

    path = tmp_path / "raw_head.onnx"  # a YOLOv8 raw head (anchors x 7), not rows after NMS
    write_tiny_yolo_onnx(path, _yolo_head().transpose(0, 2, 1))
    det = UltralyticsNmsDetector(path, class_names=["cup", "bottle", "bowl"], input_px=64)
    with pytest.raises(DetectorError, match="expected 1xNx6 rows"):
        det.detect(np.zeros((64, 64, 3), np.uint8))
    broken = tmp_path / "broken.onnx"
    broken.write_bytes(b"\x00garbage")
    with pytest.raises(DetectorError, match="cannot load YOLO model"):
        UltralyticsNmsDetector(broken)


def test_get_yolo_checks_hashes_and_patches_only_the_score_cut(tmp_path):
    import get_yolo

    with pytest.raises(ValueError, match="is not the pinned"):
        get_yolo.patch_score_cut("yolo11n.onnx", b"not the model")
    assert not get_yolo.installed(tmp_path)
    fake = tmp_path / "fake.tar.gz"
    fake.write_bytes(b"x")
    with pytest.raises(ValueError, match="sha256"):
        get_yolo.install(fake, tmp_path)
    model = locate_yolo_model() if yolo_installed() else None
    if model is not None:  # the installed file differs from the shipped one in its 4 cut bytes only
        assert get_yolo.sha256(model.read_bytes()) == get_yolo.PATCHED_SHA256["yolo11n.onnx"]
