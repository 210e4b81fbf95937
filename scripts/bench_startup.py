#!/usr/bin/env python3
"""Start-up time and memory of the text-mode assistant.

* **Time to ready**: ``python -m assistant.cli --no-log`` (the checkout's own code, from its
  folder; ``--code DIR`` another checkout, for before/after in one run) is started with pipes; the clock runs from
  the spawn until its first prompt (the greeting, "What should I get?") is read from its stdout,
  and until the answer to a first command typed at once ("the cup" -> "Do you mean ...?"): with
  no disk embedding cache, with one primed by an earlier run (a known command), and for a new
  word (which waits for the model).
  Then "quit" is written and the process exits; its peak RSS comes from ``os.wait4`` (the rusage of
  that one child). Median (and min/max) over ``--runs`` runs.
* **Spoken** (``--spoken``): ``--recorded`` with a first command spoken by espeak-ng ("the cup"):
  the clock runs from the spawn until the prompt after it is ready (the "said" line of the
  recorded channel's transcript); also the recogniser's latency on that first clip.
* **Breakdown**: a fresh ``python`` subprocess does the start-up steps one after the other and
  times each (interpreter start, from the parent's spawn clock; import numpy; the project's modules;
  loading the sentence model, in whatever way the code does it; loading the demo scene and
  building the DialogueEngine, which embeds its labels), with the peak RSS after each step and
  whether torch got imported. Median per step over ``--breakdown-runs``.
  ``project alone`` imports the project's modules in a fresh interpreter.

    python scripts/bench_startup.py [--quick] [--runs 5] [--spoken] [--code DIR] [--json PATH]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CODE = ROOT                        # the checkout measured (--code)
VENV_BIN = ROOT / ".venv" / "bin"
READY_TEXT = "What should I get"
FIRST_COMMAND = "the cup"          # on the demo scene: asks "Do you mean the green cup ...?"
PROJECT_MODULES = "assistant.cli, assistant.channels, dialogue.engine, dialogue.session, perception.loaders, perception.language.parser"
PROJECT_MODULES_BEFORE_WINGS = PROJECT_MODULES.replace("perception.language.parser", "perception.parser")

STEPS_CODE = r"""
import json, resource, sys, time
out = [["interpreter start (spawn to first line)", (time.time() - float(sys.argv[1])) * 1000,
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024]]
t0 = time.perf_counter()
def mark(name):
    global t0
    t = time.perf_counter(); out.append([name, (t - t0) * 1000, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024]); t0 = t
import numpy; mark("import numpy")
import %s; mark("import project modules")
try:
    from dialogue.grounding.similarity import Similarity
except ImportError:  # a checkout from before the wings (commit ab44366), for --code
    from dialogue.similarity import Similarity
sim = Similarity(); sim._model(); mark("load sentence model" + (" (imports torch)" if "torch" in sys.modules else " (no torch)"))
from assistant.paths import demo_scene_path
from perception.loaders import load_scene
from dialogue.engine import DialogueEngine
DialogueEngine(load_scene(demo_scene_path()), sim=sim); mark("demo scene + DialogueEngine (embed labels)")
print("STEPS" + json.dumps(out))
"""


def python_exe() -> str:
    exe = VENV_BIN / "python"
    return str(exe) if exe.exists() else sys.executable


def assistant_command() -> list[str]:
    """The assistant of the measured checkout: its folder is the working directory, so its own
    packages come first (``-m``), whatever the virtual environment has installed."""
    return [python_exe(), "-m", "assistant.cli"]


def time_to_ready(timeout_s: float, command: str = FIRST_COMMAND, env_extra: dict | None = None) -> dict:
    """Spawn the assistant, wait for its first prompt, type ``command`` at once, wait for the
    answer (the first "assistant:" line after it), quit; seconds to each and peak RSS (MB)."""
    import queue
    import threading

    env = {**os.environ, "PYTHONUNBUFFERED": "1", **(env_extra or {})}
    t0 = time.perf_counter()
    proc = subprocess.Popen([*assistant_command(), "--no-log"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, cwd=str(CODE))
    lines: queue.Queue = queue.Queue()  # a reader thread: select() cannot see lines already buffered
    threading.Thread(target=lambda: [lines.put(x) for x in iter(proc.stdout.readline, "")] + [lines.put(None)],
                     daemon=True).start()
    ready_s, answer_s, sent = None, None, False
    try:
        while answer_s is None and time.perf_counter() - t0 < timeout_s:
            try:
                line = lines.get(timeout=0.5)
            except queue.Empty:
                if proc.poll() is not None:
                    break
                continue
            if line is None:
                break
            if ready_s is None and READY_TEXT in line:
                ready_s = time.perf_counter() - t0
                proc.stdin.write(command + "\n")   # typed at once: waits for the model only if it must
                proc.stdin.flush()
                sent = True
            elif sent and line.startswith("assistant:"):
                answer_s = time.perf_counter() - t0
        if ready_s is not None:
            proc.stdin.write("quit\nquit\n")
            proc.stdin.flush()
        proc.stdin.close()
    except BrokenPipeError:
        pass
    usage, deadline = None, time.perf_counter() + max(30.0, timeout_s)  # a busy machine: torch may still be importing
    while proc.returncode is None and time.perf_counter() < deadline:
        try:
            pid, status, ru = os.wait4(proc.pid, os.WNOHANG)   # not proc.poll(): it would reap without rusage
        except ChildProcessError:                              # already reaped above
            break
        if pid:
            proc.returncode, usage = os.waitstatus_to_exitcode(status), ru
        else:
            time.sleep(0.05)
    if proc.returncode is None:
        proc.kill()
        proc.wait()
        raise RuntimeError("the assistant did not exit after 'quit'")
    err = proc.stderr.read()
    if ready_s is None:
        tail = (err.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"no first prompt within {timeout_s:.0f} s (exit {proc.returncode}): {tail}")
    total_s = time.perf_counter() - t0
    return {"command": command, "ready_s": ready_s, "first_answer_s": answer_s, "total_s": total_s,
            "exit": proc.returncode, "peak_rss_mb": usage.ru_maxrss / 1024 if usage is not None else None}


def new_word(i: int) -> str:
    """A word no cache has seen: a fresh nonsense noun per run."""
    import random

    rng = random.Random(time.time_ns() + i)
    return "the " + "".join(rng.choice("bdfgklmnprstvz") + rng.choice("aeiou") for _ in range(4))


def first_answers(runs: int, timeout_s: float) -> dict:
    """The first answer with no disk cache (every word waits for the model), with a primed disk
    cache (a known command), and for a new word with the primed cache. The cache is a fresh
    folder, primed by one run of the known command."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="bench-startup-cache-") as folder:
        off = [time_to_ready(timeout_s, env_extra={"ASSISTANT_EMBEDDING_CACHE": "off"}) for _ in range(runs)]
        time_to_ready(timeout_s, env_extra={"ASSISTANT_EMBEDDING_CACHE": folder})  # primes the cache
        known = [time_to_ready(timeout_s, env_extra={"ASSISTANT_EMBEDDING_CACHE": folder}) for _ in range(runs)]
        new = [time_to_ready(timeout_s, new_word(i), env_extra={"ASSISTANT_EMBEDDING_CACHE": folder})
               for i in range(runs)]
    return {"no_cache": off, "known_command": known, "new_word": new}


def spoken_first_command(runs: int, timeout_s: float, folder: Path) -> list[dict]:
    """Start ``--recorded`` with one spoken command (espeak-ng, synthesised once), seconds from the
    spawn to the prompt after it being ready (the transcript's first "said" after "heard")."""
    import tempfile

    sys.path.insert(0, str(ROOT))
    from audio.tts import synthesise

    wav = folder / "command.wav"
    if not wav.exists():
        synthesise(FIRST_COMMAND, wav, voice="en-us", rate_wpm=160)
    script = folder / "script.json"
    script.write_text(json.dumps([str(wav)]))
    out = []
    for i in range(runs):
        audio_out = Path(tempfile.mkdtemp(prefix="run-", dir=folder))  # a fresh transcript per run and checkout
        t_spawn = time.time()
        r = subprocess.run([*assistant_command(), "--no-log", "--quiet", "--recorded", str(script), "--audio-out",
                            str(audio_out)], capture_output=True, text=True, cwd=str(CODE), timeout=timeout_s,
                           env={**os.environ, "ASSISTANT_EMBEDDING_CACHE": "off"})
        events = [json.loads(x) for x in (audio_out / "transcript.jsonl").read_text().splitlines() if x.strip()] \
            if (audio_out / "transcript.jsonl").exists() else []
        heard = next((e for e in events if e.get("event") == "heard"), None)
        said = next((e for e in events if e.get("event") == "said" and heard is not None and e["t"] >= heard["t"]), None)
        if heard is None or said is None:
            raise RuntimeError(f"spoken run: no prompt after the command (exit {r.returncode}): "
                               f"{(r.stderr.strip().splitlines() or ['no output'])[-1]}")
        out.append({"prompt_after_command_s": round(said["t"] - t_spawn, 3), "heard": heard.get("text"),
                    "recogniser_s": heard.get("latency_s"), "said": said.get("text")})
    return out


def project_modules() -> str:
    return PROJECT_MODULES if (CODE / "perception" / "language").is_dir() else PROJECT_MODULES_BEFORE_WINGS


def breakdown_once() -> list[list]:
    r = subprocess.run([python_exe(), "-c", STEPS_CODE % project_modules(), repr(time.time())], capture_output=True, text=True, cwd=str(CODE),
                       env={**os.environ, "PYTHONPATH": str(CODE)}, timeout=300)
    line = next((ln for ln in r.stdout.splitlines() if ln.startswith("STEPS")), None)
    if r.returncode != 0 or line is None:
        raise RuntimeError(f"breakdown failed: {(r.stderr.strip().splitlines() or ['?'])[-1]}")
    return json.loads(line[5:])


def project_alone_ms() -> float:
    code = f"import time; t=time.perf_counter(); import {project_modules()}; print((time.perf_counter()-t)*1000)"
    r = subprocess.run([python_exe(), "-c", code], capture_output=True, text=True, cwd=str(CODE),
                       env={**os.environ, "PYTHONPATH": str(CODE)}, timeout=120)
    if r.returncode != 0:
        raise RuntimeError(f"project import failed: {(r.stderr.strip().splitlines() or ['?'])[-1]}")
    return float(r.stdout.strip().splitlines()[-1])


def heavy_in_project_alone() -> list[str]:
    """Top-level packages a plain project import pulls in that are heavy (torch etc.)."""
    code = f"import sys; import {project_modules()}; print(' '.join(m for m in ('torch','sentence_transformers','transformers','cv2','faster_whisper','vosk') if m in sys.modules))"
    r = subprocess.run([python_exe(), "-c", code], capture_output=True, text=True, cwd=str(CODE),
                       env={**os.environ, "PYTHONPATH": str(CODE)}, timeout=120)
    return r.stdout.split() if r.returncode == 0 else ["?"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=None, help="assistant start-ups (default 5; --quick 3)")
    ap.add_argument("--breakdown-runs", type=int, default=None, help="breakdown subprocesses (default 3; --quick 1)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds to wait for the first prompt")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", type=Path, help="write the figures as JSON here")
    ap.add_argument("--spoken", action="store_true", help="also: start -> prompt after a first spoken command")
    ap.add_argument("--code", type=Path, default=None, help="measure the assistant of this checkout (default: this one)")
    args = ap.parse_args(argv)
    global CODE
    if args.code is not None:
        if not (args.code / "assistant" / "cli.py").is_file():
            print(f"bench_startup: expected a checkout with assistant/cli.py, got {args.code}", file=sys.stderr)
            return 2
        CODE = args.code.resolve()
    runs = args.runs or (3 if args.quick else 5)
    b_runs = args.breakdown_runs or (1 if args.quick else 3)
    try:
        modes = first_answers(runs, args.timeout)
        steps_runs = [breakdown_once() for _ in range(b_runs)]
        alone = statistics.median(project_alone_ms() for _ in range(b_runs))
        heavy = heavy_in_project_alone()
        spoken = None
        if args.spoken:
            import tempfile

            with tempfile.TemporaryDirectory(prefix="bench-startup-spoken-") as tmp:
                spoken = spoken_first_command(runs, args.timeout, Path(tmp))
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as exc:
        print(f"bench_startup: {exc}", file=sys.stderr)
        return 2
    ready = modes["known_command"]
    rs = [r["ready_s"] for r in ready]
    rss = [r["peak_rss_mb"] for r in ready if r["peak_rss_mb"] is not None]

    def answer(mode: str) -> float | None:
        got = [r["first_answer_s"] for r in modes[mode] if r["first_answer_s"] is not None]
        return statistics.median(got) if got else None

    names = [s[0] for s in steps_runs[0]]
    steps = [{"step": n, "ms": statistics.median(run[i][1] for run in steps_runs),
              "peak_rss_mb": statistics.median(run[i][2] for run in steps_runs)} for i, n in enumerate(names)]
    total_ms = sum(s["ms"] for s in steps)
    summary = {"runs": runs, "ready_s_median": statistics.median(rs), "ready_s_min": min(rs), "ready_s_max": max(rs),
               "first_answer_s_median": answer("known_command"),
               "first_answer_known_command_s_median": answer("known_command"),
               "first_answer_new_word_s_median": answer("new_word"),
               "first_answer_no_disk_cache_s_median": answer("no_cache"),
               "peak_rss_mb_median": statistics.median(rss) if rss else None, "per_run": modes,
               "breakdown_runs": b_runs, "breakdown": steps, "breakdown_total_ms": total_ms,
               "project_alone_import_ms": alone, "heavy_modules_in_project_import": heavy, "code": str(CODE),
               "load_avg_1min": os.getloadavg()[0], "spoken": spoken,
               "spoken_prompt_after_command_s_median": statistics.median(r["prompt_after_command_s"] for r in spoken)
               if spoken else None}

    def fmt(v: float | None) -> str:
        return f"{v:.2f}" if v is not None else "-"

    print(f"\nStart-up of `python -m assistant.cli --no-log` in {CODE} (text mode, piped), {runs} runs each, "
          f"load average {os.getloadavg()[0]:.2f}\n")
    print("| time to first prompt p50 (s) | min | max | first answer, known command (s) | new word (s) | "
          "no disk cache (s) | peak RSS p50 (MB) |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    print(f"| {fmt(summary['ready_s_median'])} | {min(rs):.2f} | {max(rs):.2f} | {fmt(answer('known_command'))} | "
          f"{fmt(answer('new_word'))} | {fmt(answer('no_cache'))} | {fmt(summary['peak_rss_mb_median'])} |")
    print(f"\n(The command is typed as soon as the greeting appears while the sentence model loads in the "
          f"background. Known command: \"{FIRST_COMMAND}\" with the disk embedding cache primed by one earlier "
          "run; new word: a fresh nonsense noun, which must wait for the model; no disk cache: "
          "ASSISTANT_EMBEDDING_CACHE=off, every label waits for the model.)")
    print(f"\nBreakdown (fresh interpreter, steps in order, median of {b_runs})\n")
    print("| step | ms | share | peak RSS after (MB) |")
    print("|---|---:|---:|---:|")
    for s in steps:
        print(f"| {s['step']} | {s['ms']:.0f} | {100 * s['ms'] / total_ms:.0f}% | {s['peak_rss_mb']:.0f} |")
    print(f"| **sum** | {total_ms:.0f} | 100% | |")
    print(f"\n- project modules imported alone (no torch first): {alone:.0f} ms; heavy packages they pull in: "
          f"{', '.join(heavy) if heavy else 'none'}")
    if spoken:
        print(f"\nSpoken: start -> prompt after a first spoken command (\"{FIRST_COMMAND}\", espeak-ng, --recorded, "
              f"no disk cache): p50 {summary['spoken_prompt_after_command_s_median']:.2f} s over {len(spoken)} runs "
              f"(recogniser on that clip p50 {statistics.median(r['recogniser_s'] or 0 for r in spoken):.2f} s; heard "
              f"{spoken[0]['heard']!r})")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(summary, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
