"""The CLI's other inputs and channels, run in-process: photos, a camera (a video file made by
the test), annotated pictures, the scene dump, live mode without a microphone, recorded audio."""
from __future__ import annotations

import io
import json
import shutil

import cv2
import numpy as np
import pytest

from assistant.cli import main
from conftest import SHARED, need_shared, write_video


def drawn_picture():
    """A red disc over a flat rectangle: the real detector sees a red kite in it."""
    img = np.full((360, 480, 3), 235, np.uint8)
    cv2.rectangle(img, (60, 200), (420, 330), (40, 90, 160), -1)
    cv2.circle(img, (200, 160), 30, (30, 30, 200), -1)
    return img


def run(monkeypatch, capsys, args, stdin=""):
    monkeypatch.setattr("sys.stdin", io.StringIO(stdin))
    code = main([*args, "--no-log"])
    out = capsys.readouterr()
    return code, out.out, out.err


def last_json(text):
    return json.loads([line for line in text.splitlines() if line.startswith("{")][-1])


def test_image_mode_grounds_and_annotates(tmp_path, monkeypatch, capsys):
    photo = tmp_path / "drawn.png"
    cv2.imwrite(str(photo), drawn_picture())
    code, out, _ = run(monkeypatch, capsys, ["--image", str(photo), "--annotate", str(tmp_path / "pics")], "the red kite\n")
    assert code == 0
    result = last_json(out)
    assert result["name"] == "kite" and result["image_size_wh"] == [480, 360] and result["image_id"] == "drawn"
    pic = cv2.imread(str(next((tmp_path / "pics").glob("result_*.png"))))
    assert pic.shape == (360, 480, 3)


def test_coco_photo_question_has_distinguishable_options(tmp_path, monkeypatch, capsys):
    photo = need_shared(SHARED / "data" / "coco" / "images" / "000000000164.jpg")
    code, out, _ = run(monkeypatch, capsys, ["--image", str(photo), "--annotate", str(tmp_path)], "the cup\nthe first one\n")
    assert code == 0
    question = next(line for line in out.splitlines() if "Do you mean" in line)
    result = last_json(out)
    options = result["options_asked"][0]
    assert len(options) >= 2 and len(set(options)) == len(options), question
    assert result["status"] == "grounded" and result["name"] in ("cup", "wine glass")
    assert list(tmp_path.glob("question_*.png")) and list(tmp_path.glob("result_*.png"))


def test_camera_mode_reads_a_fresh_frame_per_command(tmp_path, monkeypatch, capsys):
    video = write_video(tmp_path / "cam.avi", [drawn_picture()] * 30)
    code, out, _ = run(monkeypatch, capsys, ["--camera", str(video)], "the kite\nthe red kite\n")
    assert code == 0
    results = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    assert [r["name"] for r in results] == ["kite", "kite"]


def test_scene_dump(tmp_path, capsys):
    photo = tmp_path / "drawn.png"
    cv2.imwrite(str(photo), drawn_picture())
    assert main(["scene", "--image", str(photo), "--json", str(tmp_path / "g.json"), "--png", str(tmp_path / "g.png")]) == 0
    from perception.loaders import load_scene

    scene = load_scene(tmp_path / "g.json")
    assert "kite" in scene.names() and cv2.imread(str(tmp_path / "g.png")) is not None
    assert "kite" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--image", "/no/such.png"], "cannot read image"),
    (["--camera", "/no/such.avi"], ""),
    (["--image", "a.png", "--scene", "b.json"], "expected one of --scene, --image, --camera"),
    (["--recorded", "/no/script.json"], ""),
    (["--live", "--asr", "klingon"], "expected backend one of"),
])
def test_start_up_errors(monkeypatch, capsys, args, message):
    code, _, err = run(monkeypatch, capsys, args)
    assert code == 2 and len(err.strip().splitlines()) == 1 and message in err and "Traceback" not in err


def test_live_mode_without_a_microphone_uses_text(monkeypatch, capsys):
    code, out, err = run(monkeypatch, capsys, ["--live"], "the cup\nthe second one\n")
    assert code == 0
    assert "using text input instead" in err and err.count("voice input unavailable") == 1
    assert last_json(out)["object_id"] == 5


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
def test_recorded_mode_from_synthesised_wavs(tmp_path, monkeypatch, capsys):
    from audio import synthesise

    wavs = [synthesise("the cup", tmp_path / "01.wav", voice="en-us"),
            synthesise("the second one", tmp_path / "02.wav", voice="en-gb")]
    script = tmp_path / "script.json"
    script.write_text(json.dumps([w.name for w in wavs]))
    out_dir = tmp_path / "out"
    code, out, _ = run(monkeypatch, capsys, ["--recorded", str(script), "--audio-out", str(out_dir)])
    assert code == 0
    assert last_json(out)["object_id"] == 5
    records = [json.loads(x) for x in (out_dir / "transcript.jsonl").read_text().splitlines()]
    assert [r["event"] for r in records if r["event"] == "heard"] == ["heard", "heard"]
    assert list(out_dir.glob("prompt_*.wav"))


def test_scene_graph_benchmark_output_as_the_scene(tmp_path, monkeypatch, capsys):
    classes = ["__background__", "cup", "table", "sofa"]
    preds = {"0": {"bbox": [[100, 100, 140, 150], [50, 140, 500, 300], [400, 100, 440, 150], [520, 80, 780, 400]],
                   "bbox_labels": [1, 2, 1, 3], "bbox_scores": [0.9, 0.8, 0.85, 0.7],
                   "rel_pairs": [[0, 1], [2, 3]], "rel_labels": [1, 1], "rel_scores": [0.6, 0.5]}}
    cv2.imwrite(str(tmp_path / "room.jpg"), np.zeros((600, 800, 3), np.uint8))  # SGB's own size: no rescaling
    info = {"idx_to_files": [str(tmp_path / "room.jpg")], "ind_to_classes": classes,
            "ind_to_predicates": ["__background__", "on"]}
    (tmp_path / "p.json").write_text(json.dumps(preds))
    (tmp_path / "i.json").write_text(json.dumps(info))
    code, out, _ = run(monkeypatch, capsys, ["--sgb", str(tmp_path / "p.json"), str(tmp_path / "i.json")],
                       "the cup on the sofa\n")
    assert code == 0 and last_json(out)["object_id"] == 3
    code, _, err = run(monkeypatch, capsys, ["--sgb", str(tmp_path / "p.json"), str(tmp_path / "nope.json")])
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_more_start_up_errors(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    photo = tmp_path / "drawn.png"
    cv2.imwrite(str(photo), drawn_picture())
    (tmp_path / "empty").mkdir()
    cases = [
        (["--annotate", str(tmp_path / "pics")], "expected --image or --camera with --annotate"),
        (["--image", str(photo), "--annotate", str(blocker / "pics")], "cannot write pictures to"),
        (["--recorded", str(tmp_path / "empty")], "expected WAV files in the session folder, found none"),
        (["--image", str(photo), "--class-score-min", "dinning table=0.2"], "expected a detector class name"),
    ]
    for args, message in cases:
        code, _, err = run(monkeypatch, capsys, args)
        assert code == 2 and len(err.strip().splitlines()) == 1 and message in err, (args, err)
    assert main(["scene", "--image", str(photo), "--json", str(blocker / "g.json")]) == 2
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
def test_recorded_output_folder_that_cannot_be_written(tmp_path, monkeypatch, capsys):
    from audio import synthesise

    synthesise("the cup", tmp_path / "wavs" / "01.wav")
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    code, _, err = run(monkeypatch, capsys, ["--recorded", str(tmp_path / "wavs"), "--audio-out", str(blocker / "out")])
    assert code == 2 and "cannot write to" in err and "Traceback" not in err
