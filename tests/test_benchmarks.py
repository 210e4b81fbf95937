"""Smoke test of the benchmark scripts: they run and write valid JSON (no timing assertions)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bench_grounding_quick_tiny_scene_writes_json(tmp_path):
    out = tmp_path / "grounding.json"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_grounding.py"), "--quick", "--lexical",
                        "--sizes", "6", "--commands", "3", "--json", str(out)],
                       capture_output=True, text=True, cwd=str(ROOT), timeout=120)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert [row["objects"] for row in data["rows"]] == [6, 6, 6]
    assert {row["policy"] for row in data["rows"]} == {"default", "paper", "ingress"}
    assert all(row["edges"] > 0 and row["commands"] == 3 for row in data["rows"])
    assert "| policy | objects |" in r.stdout


def test_synthetic_scene_is_deterministic():
    sys.path.insert(0, str(ROOT / "scripts"))
    import bench_grounding as bg

    a, b = bg.make_scene(50, 3), bg.make_scene(50, 3)
    assert a == b and len(a.objects) == 50 and len(a.relations) == 75
    names = [o.name for o in a.objects]
    assert max(names.count(n) for n in set(names)) > 2
    assert all(0 <= o.box_xywh[0] and o.box_xywh[0] + o.box_xywh[2] <= 1280 for o in a.objects)
    assert bg.make_commands(a, 5, 1) == bg.make_commands(b, 5, 1)


def test_bench_serve_tiny_run_writes_json(tmp_path):
    out = tmp_path / "serve.json"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_serve.py"), "--rounds", "2", "--sessions", "3",
                        "--json", str(out)], capture_output=True, text=True, cwd=str(ROOT), timeout=300)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["one_session"]["n"] == 2 and data["concurrent"]["n"] == 6 and data["sessions"] == 3
    assert data["rss_sessions_open_mb"] > 0 and data["concurrent"]["command_p99_ms"] >= data["concurrent"]["command_p50_ms"]
    assert "| 3 at once | 6 |" in r.stdout and "added per session" in r.stdout


def test_bench_refexp_reports_head_nouns_and_their_failures(tmp_path):
    data = tmp_path / "refexp"
    data.mkdir()
    (data / "refexp_gt_5000.json").write_text(json.dumps([
        {"refexp": "the white alarm clock on the table", "target_category": "clock"},
        {"refexp": "a catcher in a blue jersey", "target_category": "person"},
        {"refexp": "blue next to the girl feeding the giraffes", "target_category": "person"},
        {"refexp": "a hand holding a corn dog", "target_category": "person"},
    ]))
    out = tmp_path / "refexp.json"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_refexp.py"), "--data", str(data),
                        "--json", str(out)], capture_output=True, text=True, cwd=str(ROOT), timeout=300)
    assert r.returncode == 0, r.stderr
    res = json.loads(out.read_text())
    assert res["expressions"] == 4
    if res["wordnet"]:
        assert res["head_matches_category"] == 2 and res["failures"][0]["head_to_category"] == "one -> person"
        assert res["whole_matches_category"] == 1          # "a hand holding a corn dog": a person's
        assert res["false_matches"]["categories"] == 80 and res["false_matches"]["head"] == 0
    assert res["halves"]["first"]["n"] + res["halves"]["second"]["n"] == 4
    assert "| head -> category | count | example |" in r.stdout and "False matches" in r.stdout


def test_bench_refexp_without_its_data_says_skipped(tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_refexp.py"), "--data", str(tmp_path)],
                       capture_output=True, text=True, cwd=str(ROOT), timeout=120)
    assert r.returncode != 0 and "skipped:" in r.stderr and "Traceback" not in r.stderr


def test_bench_soak_small_run_writes_json(tmp_path):
    out = tmp_path / "soak.json"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_soak.py"), "--lexical", "--commands", "40",
                        "--sessions", "5", "--json", str(out)], capture_output=True, text=True, cwd=str(ROOT), timeout=300)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["one_session"]["commands"] == 40 and data["many_sessions"]["sessions"] == 5
    assert data["one_session"]["log_bytes_per_command"] > 0 and "| one session |" in r.stdout
