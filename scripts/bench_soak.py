#!/usr/bin/env python3
"""Soak: memory and time per turn over a long session and over many sessions in one process.

* **One long session**: ``--commands`` commands (10,000) through one :class:`Session` on the demo
  scene with the real parser, matcher, embeddings (the model loaded first) and a session log on disk. A simulated person
  gives commands from a fixed rotation (clear, vague, wrong, not solvable; one in ``--new-every``
  names a word never seen before) and answers every question ("the second one", "yes", "no",
  "none of them"...). The resident set size (``/proc/self/statm``, current, not peak) is sampled
  every 500 commands; the slope is a least-squares fit of RSS over commands after the warm-up
  (the first fifth), in KB per command. Each turn (the engine, the log and the channel between
  one heard line and the next) is timed: p50 / p99 in ms. Log bytes per command from the log file.
* **Many sessions**: ``--sessions`` sessions (1,000) in one process, each a new engine and a new
  log over the same scene with 3 commands; RSS every 100 sessions and its slope per session.

    .venv/bin/python scripts/bench_soak.py [--quick] [--commands 10000] [--sessions 1000] [--json PATH]
"""
from __future__ import annotations

import argparse
import gc
import json
import os
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

COMMANDS = ["the cup", "the white cup next to the laptop", "the plate", "the yellow cup", "the banana",
            "the green cup under the table", "the leftmost cup", "the book", "the lamp", "the cup on the sofa",
            "grab the laptop", "the pillow", "the red thing", "the mug"]
REPLIES = ["the second one", "yes", "the first one", "no", "none of them", "the one on the sofa", "two", "repeat",
           "cancel", "the red one", "what", "the second one the second one"]


def rss_kb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1024


def slope(xs: list[float], ys: list[float]) -> float:
    if len(xs) < 2:
        return 0.0
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    den = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / den if den else 0.0


class SoakChannel:
    """A simulated person: commands from a rotation (a new word one in ``new_every``), an answer to
    every question; times each turn between hears; ends after ``commands`` commands."""

    def __init__(self, commands: int, new_every: int, sample_every: int, seed: int = 7) -> None:
        self.limit = commands
        self.new_every = new_every
        self.sample_every = sample_every
        self.rng = random.Random(seed)
        self.given = 0
        self.turn_ms: list[float] = []
        self.samples: list[tuple[int, float]] = []
        self._t = None
        self._replies = 0

    def _word(self) -> str:
        return "".join(self.rng.choice("bdfgklmnprstvz") + self.rng.choice("aeiou") for _ in range(3))

    def hear(self, expect):
        now = time.perf_counter()
        if self._t is not None:
            self.turn_ms.append((now - self._t) * 1000)
        if expect.kind == "reply" and self._replies < 3:
            self._replies += 1
            text = REPLIES[(self.given + self._replies) % len(REPLIES)]
        else:
            if self.given % self.sample_every == 0:
                gc.collect()
                self.samples.append((self.given, rss_kb()))
            if self.given >= self.limit:
                return None
            self.given += 1
            self._replies = 0
            text = f"the {self._word()}" if self.new_every and self.given % self.new_every == 0 \
                else COMMANDS[self.given % len(COMMANDS)]
        from dialogue.channel import Utterance

        self._t = time.perf_counter()
        return Utterance(text, source="script")

    def say(self, prompt) -> None:
        pass

    def close(self) -> None:
        pass


def pct(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))] if s else 0.0


def long_session(scene, sim, options, commands: int, new_every: int, folder: Path) -> dict:
    from dialogue.engine import DialogueEngine
    from dialogue.session import Session, SessionLog

    log_path = folder / "soak.jsonl"
    ch = SoakChannel(commands, new_every, 500)
    engine = DialogueEngine(scene, options, sim=sim)
    t0 = time.perf_counter()
    report = Session(scene, ch, engine=engine, log=SessionLog(log_path)).run()
    wall = time.perf_counter() - t0
    warm = [(n, kb) for n, kb in ch.samples if n >= commands // 5]
    results = getattr(report, "result_count", None)
    if results is None:
        results = len(report.results)
    return {"commands": ch.given, "turns": len(ch.turn_ms), "results": results, "wall_s": wall,
            "turn_ms_p50": statistics.median(ch.turn_ms), "turn_ms_p99": pct(ch.turn_ms, 0.99),
            "rss_kb_samples": ch.samples, "rss_mb_start": warm[0][1] / 1024 if warm else 0.0,
            "rss_mb_end": ch.samples[-1][1] / 1024,
            "slope_kb_per_command": slope([n for n, _ in warm], [kb for _, kb in warm]),
            "log_bytes": log_path.stat().st_size, "log_bytes_per_command": log_path.stat().st_size / max(1, ch.given)}


def many_sessions(scene, sim, options, sessions: int, folder: Path) -> dict:
    from dialogue.engine import DialogueEngine
    from dialogue.session import Session, SessionLog

    samples, turn_ms = [], []
    for i in range(sessions + 1):
        if i % 100 == 0:
            gc.collect()
            samples.append((i, rss_kb()))
        if i == sessions:
            break
        ch = SoakChannel(3, 0, 10 ** 9, seed=i)
        log = SessionLog(folder / f"s{i % 10}.jsonl")
        Session(scene, ch, engine=DialogueEngine(scene, options, sim=sim), log=log).run()
        turn_ms.extend(ch.turn_ms)
    warm = [(n, kb) for n, kb in samples if n >= sessions // 5]
    return {"sessions": sessions, "turn_ms_p50": statistics.median(turn_ms), "turn_ms_p99": pct(turn_ms, 0.99),
            "rss_kb_samples": samples, "rss_mb_start": warm[0][1] / 1024 if warm else 0.0, "rss_mb_end": samples[-1][1] / 1024,
            "slope_kb_per_session": slope([n for n, _ in warm], [kb for _, kb in warm])}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--commands", type=int, default=None, help="commands in the long session (default 10000; --quick 2000)")
    ap.add_argument("--sessions", type=int, default=None, help="sessions in one process (default 1000; --quick 200)")
    ap.add_argument("--new-every", type=int, default=10, help="one command in N names a new word (0: never)")
    ap.add_argument("--policy", default="default")
    ap.add_argument("--lexical", action="store_true", help="no sentence embeddings (no model)")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    commands = args.commands or (2000 if args.quick else 10_000)
    sessions = args.sessions or (200 if args.quick else 1000)
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    from assistant.paths import demo_scene_path
    from dialogue.options import DialogueOptions
    from dialogue.grounding.similarity import Similarity, SimilarityError
    from perception.loaders import load_scene

    try:
        options = DialogueOptions(policy=args.policy, use_embeddings=not args.lexical)
        sim = Similarity(options.similarity_threshold, None, options.use_embeddings)
        if options.use_embeddings:
            sim._model()  # loaded as in a real session (the command line loads it in the background at once)
        scene = load_scene(demo_scene_path())
        with tempfile.TemporaryDirectory(prefix="bench-soak-") as d:
            one = long_session(scene, sim, options, commands, args.new_every, Path(d))
            many = many_sessions(scene, sim, options, sessions, Path(d))
    except (SimilarityError, ValueError, OSError) as exc:
        print(f"bench_soak: {exc}", file=sys.stderr)
        return 2
    print(f"\nSoak on the demo scene, policy {args.policy}{', lexical' if args.lexical else ''} "
          f"({f'one command in {args.new_every} a new word' if args.new_every else 'no new words'})\n")
    print("| run | size | turn p50 (ms) | turn p99 (ms) | RSS after warm-up -> end (MB) | slope after warm-up | log bytes per command |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    print(f"| one session | {one['commands']:,} commands, {one['turns']:,} turns | {one['turn_ms_p50']:.2f} | "
          f"{one['turn_ms_p99']:.2f} | {one['rss_mb_start']:.0f} -> {one['rss_mb_end']:.0f} | "
          f"{one['slope_kb_per_command']:.3f} KB per command | {one['log_bytes_per_command']:.0f} |")
    print(f"| many sessions | {many['sessions']:,} sessions of 3 commands | {many['turn_ms_p50']:.2f} | "
          f"{many['turn_ms_p99']:.2f} | {many['rss_mb_start']:.0f} -> {many['rss_mb_end']:.0f} | "
          f"{many['slope_kb_per_session']:.3f} KB per session | - |")
    print("\nRSS every 500 commands (MB): " + ", ".join(f"{kb / 1024:.1f}" for _, kb in one["rss_kb_samples"]))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"policy": args.policy, "lexical": args.lexical, "new_every": args.new_every,
                                         "one_session": one, "many_sessions": many}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
