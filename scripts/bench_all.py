#!/usr/bin/env python3
"""Run every benchmark of the project and print one Markdown report.

Discovers ``scripts/bench_*.py`` (all but this one) when it runs, and runs each in turn in its own
subprocess with the project's Python. What a script accepts is read from its ``--help``: it gets
``--json PATH`` (into a temporary folder) when it takes one, ``--quick`` when it takes one and this
run is quick, and per-script settings that keep the whole run short (``bench_speech.py --limit``,
``bench_parser.py --repeats`` in quick runs, no spoken commands in ``bench_speech.py`` quick runs). Its Markdown stdout becomes one section of the report;
its JSON is gathered into ``--json``. A benchmark that fails, times out, or whose data (../shared)
is absent is one ``skipped: reason`` row, never a traceback; the exit status is 0 unless
``--strict`` (then 1 when any was skipped).

    .venv/bin/python scripts/bench_all.py [--quick] [--out report.md] [--json all.json]
        [--only grounding,startup] [--timeout 400] [--speech-limit 10] [--strict]
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "scripts"
# run first (cheap, always has its data), the rest in name order
ORDER = ("bench_grounding", "bench_startup", "bench_serve", "bench_soak", "bench_parser", "bench_detector",
         "bench_second_look", "bench_speech")
LONG = {"bench_soak": 3.0}  # timeout factor of benchmarks that run long by design (10,000 commands)


def python_exe() -> str:
    exe = ROOT / ".venv" / "bin" / "python"
    return str(exe) if exe.exists() else sys.executable


def discover(only: set[str] | None) -> list[Path]:
    found = sorted(p for p in SCRIPTS.glob("bench_*.py") if p.stem != "bench_all")
    found.sort(key=lambda p: (ORDER.index(p.stem) if p.stem in ORDER else len(ORDER), p.stem))
    if only:
        found = [p for p in found if p.stem in only or p.stem.removeprefix("bench_") in only]
    return found


def options_of(script: Path, timeout: float = 60) -> set[str] | str:
    """The long options a script's --help lists, or a reason string when --help fails."""
    try:
        r = subprocess.run([python_exe(), str(script), "--help"], capture_output=True, text=True, cwd=str(ROOT),
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return f"--help did not answer in {timeout:.0f} s"
    if r.returncode != 0:
        return _reason(r.stderr or r.stdout, r.returncode)
    return set(re.findall(r"(--[a-z][a-z0-9-]*)", r.stdout))


def command_for(script: Path, opts: set[str], json_path: Path, quick: bool, speech_limit: int) -> list[str]:
    cmd = [python_exe(), str(script)]
    if "--json" in opts:
        cmd += ["--json", str(json_path)]
    if quick and "--quick" in opts:
        cmd.append("--quick")
    if script.stem == "bench_speech" and "--limit" in opts:
        cmd += ["--limit", str(speech_limit)]
    if quick and script.stem == "bench_speech" and "--parts" in opts:   # spoken commands are the slow part
        cmd += ["--parts", "recognisers,choices,yesno"]
    if quick and script.stem == "bench_parser" and "--repeats" in opts:
        cmd += ["--repeats", "1"]
    return cmd


def _reason(text: str, rc: int | None) -> str:
    """One line: the last meaningful line a failing script printed."""
    lines = [ln.strip() for ln in (text or "").splitlines() if ln.strip() and not ln.startswith("done ")]
    last = lines[-1] if lines else f"exit status {rc}"
    if last.startswith(("Traceback", "File ")):
        last = f"exit status {rc}"
    return re.sub(r"\s+", " ", last)[:300]


def run_one(script: Path, tmp: Path, quick: bool, timeout: float, speech_limit: int) -> dict:
    name = script.stem
    opts = options_of(script)
    if isinstance(opts, str):
        return {"name": name, "status": "skipped", "reason": opts, "seconds": 0.0, "command": ""}
    json_path = tmp / f"{name}.json"
    cmd = command_for(script, opts, json_path, quick, speech_limit)
    shown = " ".join(["python", f"scripts/{script.name}", *[a if a != str(json_path) else "PATH" for a in cmd[2:]]])
    t0 = time.perf_counter()
    try:
        timeout = timeout * (1.0 if quick else LONG.get(name, 1.0))
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=str(ROOT), timeout=timeout,
                           env={**os.environ, "PYTHONUNBUFFERED": "1"})
    except subprocess.TimeoutExpired:
        return {"name": name, "status": "skipped", "reason": f"timed out after {timeout:.0f} s",
                "seconds": time.perf_counter() - t0, "command": shown}
    secs = time.perf_counter() - t0
    if r.returncode != 0:
        return {"name": name, "status": "skipped", "reason": _reason(r.stderr + "\n" + r.stdout, r.returncode),
                "seconds": secs, "command": shown}
    data = None
    if json_path.is_file():
        try:
            data = json.loads(json_path.read_text())
        except ValueError:
            data = None
    return {"name": name, "status": "ok", "seconds": secs, "command": shown, "markdown": r.stdout.strip(),
            "json": data, "json_written": "--json" in opts and data is not None}


def _demote_headings(md: str) -> str:
    """Keep a script's own headings below this report's section heading."""
    return re.sub(r"^(#{1,4}) ", lambda m: "#" * min(6, len(m.group(1)) + 2) + " ", md, flags=re.M)


def report(results: list[dict], quick: bool, started: str) -> str:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=str(ROOT), timeout=10).stdout.strip() or "?"
    except (OSError, subprocess.TimeoutExpired):
        commit = "?"
    out = ["# Benchmarks", "",
           f"{started}; commit {commit}; Python {platform.python_version()} on {platform.machine()}, "
           f"{os.cpu_count()} CPUs{'; quick run' if quick else ''}. Medians unless stated; nothing here is asserted.",
           "", "| benchmark | status | seconds | command |", "|---|---|---:|---|"]
    for r in results:
        status = "ok" if r["status"] == "ok" else f"skipped: {r['reason']}"
        out.append(f"| {r['name']} | {status.replace('|', '/')} | {r['seconds']:.0f} | `{r['command']}` |")
    for r in results:
        out += ["", f"## {r['name']}", ""]
        if r["status"] != "ok":
            out.append(f"skipped: {r['reason']}")
            continue
        out.append(_demote_headings(r["markdown"]) or "(no output)")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="short runs (each script's --quick or small settings)")
    ap.add_argument("--out", type=Path, help="also write the Markdown report to this file")
    ap.add_argument("--json", type=Path, help="write every benchmark's JSON, gathered, here")
    ap.add_argument("--only", help="comma-separated names (bench_grounding or grounding)")
    ap.add_argument("--timeout", type=float, default=400.0, help="seconds per benchmark before it is skipped")
    ap.add_argument("--speech-limit", type=int, default=None, help="bench_speech --limit (default 10; --quick 3)")
    ap.add_argument("--strict", action="store_true", help="exit 1 when any benchmark was skipped")
    args = ap.parse_args(argv)
    only = {s.strip() for s in args.only.split(",") if s.strip()} if args.only else None
    speech_limit = args.speech_limit or (3 if args.quick else 10)
    started = dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    scripts = discover(only)
    results = []
    with tempfile.TemporaryDirectory(prefix="bench_all_") as tmp:
        for script in scripts:
            print(f"running {script.name} ...", file=sys.stderr, flush=True)
            try:
                res = run_one(script, Path(tmp), args.quick, args.timeout, speech_limit)
            except Exception as exc:  # a broken script never breaks the report
                res = {"name": script.stem, "status": "skipped", "reason": f"{type(exc).__name__}: {exc}",
                       "seconds": 0.0, "command": ""}
            print(f"  {res['status']} in {res['seconds']:.0f} s", file=sys.stderr, flush=True)
            results.append(res)
    md = report(results, args.quick, started)
    print(md)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(md, encoding="utf-8")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({r["name"]: {k: v for k, v in r.items() if k != "markdown"} for r in results},
                                        indent=1) + "\n")
    skipped = [r for r in results if r["status"] != "ok"]
    return 1 if args.strict and (skipped or not results) else 0


if __name__ == "__main__":
    sys.exit(main())
