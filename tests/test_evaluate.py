"""The evaluation harness: simulated user, success by IoU, null targets, missing scenes, the
report and the histogram, image cases and the detection split."""
from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from assistant.eval_cmd import main as eval_main
from assistant.evaluate import evaluate, run_case
from assistant.simuser import SimulatedUser
from assistant.suite import SuiteError, load_suite
from conftest import SHARED, make_scene, need_shared
from dialogue.channel import Expectation, Prompt
from dialogue.options import DialogueOptions
from dialogue.reply_forms import reply_form
from perception.language.parser import parse


def test_user_answers_only_what_was_asked(demo):
    user = SimulatedUser(demo, demo.object(6).box_xywh, seed=1)
    expect = Expectation("reply")
    for kind in ("info", "result", "not_found", "goodbye"):
        assert user(Prompt("OK, the red cup.", kind), expect) is None  # type: ignore[arg-type]
    assert user(Prompt("Do you mean something?", "question"), expect) is None  # no options named: nothing to pick
    assert user.answers == []


def test_user_picks_the_target_option_in_rotating_words(demo):
    options = ("the green cup on the table", "the white cup next to the laptop", "the red cup on the sofa")
    prompt = Prompt("Do you mean ...?", "question", options, (4, 5, 6))
    forms = set()
    for seed in range(40):
        answer = SimulatedUser(demo, demo.object(6).box_xywh, seed=seed)(prompt, Expectation("reply"))
        forms.add(answer)
        reply = reply_form(answer, "choice", 3, parse)
        assert reply.kind in ("choice", "describe"), answer
        if reply.kind == "choice":
            assert reply.index == 2, answer
    assert len(forms) >= 4  # "the third one", "three", "number three", "the one on the sofa", ...
    again = [SimulatedUser(demo, demo.object(6).box_xywh, seed=7)(prompt, Expectation("reply")) for _ in range(2)]
    assert again[0] == again[1]  # seeded


def test_user_says_none_yes_and_no(demo):
    none = SimulatedUser(demo, demo.object(9).box_xywh, seed=0)(Prompt("?", "question", ("a", "b"), (4, 5)), Expectation())
    assert reply_form(none, "choice", 2, parse).kind == "none"
    yes = SimulatedUser(demo, demo.object(4).box_xywh, seed=0)(Prompt("?", "validation", ("a",), (4,)), Expectation())
    no = SimulatedUser(demo, demo.object(5).box_xywh, seed=0)(Prompt("?", "validation", ("a",), (4,)), Expectation())
    assert reply_form(yes, "validation", 1, parse).kind == "yes"
    assert reply_form(no, "validation", 1, parse).kind == "no"


def test_success_counts_a_duplicate_annotation_by_iou(sim):
    from assistant.suite import Case

    scene = make_scene([(1, "cup", ["red"], (100, 100, 50, 50)), (2, "cup", ["red"], (104, 100, 50, 50)),
                        (3, "plate", [], (300, 300, 80, 20))], [])
    case = Case("dup", "the red cup", "clear", scene=None, target=2)
    r = run_case(case, scene, DialogueOptions(), sim)
    assert r.success and r.iou is not None and r.iou >= 0.5 and r.questions == 0


def test_null_target_succeeds_only_when_not_found(sim, demo):
    from assistant.suite import Case

    ok = run_case(Case("n1", "the banana", "wrong", target=None), demo, DialogueOptions(), sim)
    assert ok.success and ok.status == "not_found"
    bad = run_case(Case("n2", "the red cup", "wrong", target=None), demo, DialogueOptions(), sim)
    assert not bad.success and bad.failure == "grounded something that is not there"


def write_suite(tmp_path, lines):
    p = tmp_path / "suite.jsonl"
    p.write_text("\n".join(json.dumps(x) for x in lines) + "\n")
    return p


def test_missing_scene_is_skipped_not_failed(tmp_path, demo):
    from assistant.paths import demo_scene_path

    suite = write_suite(tmp_path, [
        {"id": "a", "scene": str(demo_scene_path()), "command": "the cup", "target": 6, "category": "vague"},
        {"id": "b", "scene": "no/such/scene.json", "command": "the cup", "target": 1, "category": "clear"}])
    ev = evaluate(load_suite(suite), ["default"])
    s = ev.summary("default")
    assert s["cases"] == 1 and s["success_rate"] == 1.0
    assert [r.case_id for r in ev.skipped()] == ["b"] and "missing scene file" in ev.skipped()[0].skipped_reason


@pytest.mark.parametrize("line, message", [
    ("{not json", "line 1: invalid JSON"),
    ('{"id": "x", "scene": "s.json", "command": "", "target": 1}', "expected a non-empty 'command'"),
    ('{"id": "x", "scene": "s.json", "command": "a cup", "target": 1, "category": "easy"}', "expected category among"),
    ('{"id": "x", "scene": "s.json", "command": "a cup"}', "expected 'target'"),
    ('{"id": "x", "image": "p.jpg", "command": "a cup", "target_box": [1, 2]}', "expected target_box as"),
])
def test_bad_suite_lines(tmp_path, line, message):
    p = tmp_path / "bad.jsonl"
    p.write_text(line + "\n")
    with pytest.raises(SuiteError, match=message):
        load_suite(p)


def test_eval_command_writes_table_report_and_histogram(tmp_path, capsys):
    from assistant.paths import demo_scene_path

    demo_path = str(demo_scene_path())
    suite = write_suite(tmp_path, [
        {"id": "clear", "scene": demo_path, "command": "the white cup next to the laptop", "target": 5, "category": "clear"},
        {"id": "vague", "scene": demo_path, "command": "the cup", "target": 6, "category": "vague"},
        {"id": "wrong", "scene": demo_path, "command": "the banana", "target": None, "category": "wrong"},
        {"id": "pos", "scene": demo_path, "command": "the leftmost cup", "target": 6, "category": "not_solvable"}])
    report, plot = tmp_path / "out" / "r.json", tmp_path / "out" / "h.png"
    assert eval_main([str(suite), "--report", str(report), "--plot", str(plot), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "| default | 4 |" in out and "| paper | 4 |" in out and "| ingress | 4 |" in out
    data = json.loads(report.read_text())
    assert [s["policy"] for s in data["summary"]] == ["default", "paper", "ingress"]
    vague = next(c for c in data["cases"] if c["case_id"] == "vague" and c["policy"] == "default")
    assert vague["success"] and vague["questions"] == 1 and vague["transcript"][0] == ["user", "the cup"]
    img = cv2.imread(str(plot))
    assert img is not None and img.shape[:2] == (420, 720) and (img < 200).any()


def test_eval_rejects_unknown_policy(tmp_path, capsys):
    suite = write_suite(tmp_path, [{"id": "a", "scene": "x.json", "command": "a cup", "target": 1}])
    assert eval_main([str(suite), "--policy", "default,magic"]) == 2
    assert "expected policies among" in capsys.readouterr().err


# --- image cases (scene graphs the assistant builds from pixels) ------------------------------
def test_image_case_end_to_end_with_the_detection_split(tmp_path):
    """A picture drawn at test time goes through the real detector and builder: the flat
    rectangle is no COCO object, so the target is reported as not detected; a null target
    succeeds when the assistant says it cannot see it."""
    img = np.full((360, 480, 3), 235, np.uint8)
    cv2.rectangle(img, (60, 200), (420, 330), (40, 90, 160), -1)
    cv2.circle(img, (200, 160), 30, (30, 30, 200), -1)
    photo = tmp_path / "drawn.png"
    cv2.imwrite(str(photo), img)
    suite = write_suite(tmp_path, [
        {"id": "there", "image": "drawn.png", "command": "the brown table", "target_box": [60, 200, 360, 130],
         "category": "clear"},
        {"id": "absent", "image": "drawn.png", "command": "the banana", "target_box": None, "category": "wrong"}])
    ev = evaluate(load_suite(suite), ["default"])
    there = next(r for r in ev.results if r.case_id == "there")
    assert there.detection["target_detected"] is False and there.failure == "not detected"
    assert "relations" in there.detection and "detections" in there.detection
    absent = next(r for r in ev.results if r.case_id == "absent")
    assert absent.success and absent.detection["target_best_iou"] is None
    summary = ev.summary("default")
    assert summary["failures"] == {"not detected": 1}
    assert summary["image_cases"] == {"cases": 2, "success_rate": 0.5, "target_detected": 0,
                                      "success_rate_when_detected": 0.0, "mean_questions_when_detected": 0.0,
                                      "no_target": 1, "success_rate_no_target": 1.0}


def test_photo_cases_on_coco_and_vg(tmp_path):
    coco = need_shared(SHARED / "data" / "coco" / "images" / "000000000164.jpg")
    vg = need_shared(SHARED / "data" / "vg" / "images")
    from perception.loaders import load_scene

    vg4 = load_scene(SHARED / "data" / "vg" / "scene_graphs.json", image_id=4)
    couch = list(vg4.object(1060310).box_xywh)
    suite = write_suite(tmp_path, [
        {"id": "fridge", "image": str(coco), "command": "the fridge", "target_box": [428.7, 171.07, 96.72, 138.04],
         "category": "clear"},
        {"id": "sofa", "image": str(next(vg.glob("4.*"))), "command": "the sofa", "target_box": couch, "category": "clear"}])
    ev = evaluate(load_suite(suite), ["default"])
    by_id = {r.case_id: r for r in ev.results}
    assert by_id["fridge"].detection["target_detected"] is True
    assert by_id["fridge"].success, by_id["fridge"].transcript
    assert by_id["sofa"].detection["objects"] > 0


@pytest.mark.parametrize("line, message", [
    ('{"id": "a", "scene": "s.json", "command": "the cup", "target": [3]}', "expected 'target' to be an id"),
    ('{"id": "a", "scene": "s.json", "command": "the cup", "target": 1, "image_id": {"x": 1}}', "expected 'image_id'"),
])
def test_suite_ids_are_checked(tmp_path, line, message):
    p = tmp_path / "odd.jsonl"
    p.write_text(line + "\n")
    with pytest.raises(SuiteError, match=message):
        load_suite(p)


def test_case_id_zero_is_kept(tmp_path):
    p = tmp_path / "ids.jsonl"
    p.write_text('{"id": 0, "scene": "s.json", "command": "a cup", "target": 1}\n'
                 '{"id": "1", "scene": "s.json", "command": "a cup", "target": 1}\n')
    assert [c.id for c in load_suite(p)] == ["0", "1"]


def test_a_case_reads_the_same_alone_or_after_other_suites():
    """The simulated user's wording is seeded by a case's place in its own suite file, so running
    suites together (``eval suites/*.jsonl``) gives each case the dialogue it has alone."""
    from pathlib import Path

    suites = Path(__file__).resolve().parents[1] / "suites"
    dev, human = load_suite(suites / "dev.jsonl"), load_suite(suites / "human.jsonl")
    assert [c.position for c in human] == list(range(len(human)))
    vague = [c for c in human if c.category == "vague"][:4]
    alone = evaluate(vague, ["default"])
    after = evaluate(dev[:7] + vague, ["default"])
    by_id = {r.case_id: r.transcript for r in after.results}
    assert all(r.transcript == by_id[r.case_id] for r in alone.results)


def test_spoken_evaluation_hears_a_case_in_one_voice_under_every_policy():
    """``eval --spoken``: each command is synthesised and recognised; the voice is picked by the
    case, so the default and paper policies hear the same command the same way."""
    import shutil
    from pathlib import Path

    from audio_fixtures import whisper_or_skip

    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (sudo apt-get install espeak-ng)")
    whisper_or_skip()
    from assistant.spoken import spoken_channel_factory

    root = Path(__file__).resolve().parents[1]
    # three cases on scenes the project ships, so the test runs without ../shared
    cases = [c for c in load_suite(root / "suites" / "dev.jsonl") if root in c.scene.resolve().parents][:3]
    spoken, voices = spoken_channel_factory(), []

    def factory(inner, seed=None):
        channel = spoken(inner, seed=seed)
        voices.append((seed, channel.voice))
        return channel
    ev = evaluate(cases, ["default", "paper"], channel_factory=factory)
    assert len(voices) == 6 and len(set(voices)) == 3          # three cases, one voice each
    assert len({v for _, v in voices}) == 3                    # ... and the voices rotate between cases
    heard = {}
    for r in ev.results:
        assert r.transcript and r.transcript[0][0] == "user"
        heard.setdefault(r.case_id, set()).add(r.transcript[0][1])
    assert len(heard) == 3 and all(len(v) == 1 for v in heard.values()), heard
