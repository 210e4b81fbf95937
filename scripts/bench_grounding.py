#!/usr/bin/env python3
"""Grounding latency per dialogue turn on synthetic scene graphs of growing size.

Scenes are generated deterministically (seeded RNG): household nouns with several objects of one
kind, colour attributes, boxes in a 1280x720 image and about 1.5 relations per object (on, next to,
under, in front of, behind). For each size (10, 50, 200, 1,000 objects) and policy (default, paper,
ingress) one ``DialogueEngine.handle`` is timed for

* a **command** that leads to a question (parse + match + question phrasing), and
* the **reply** to that question ("the first one" / "yes"),

with **warm** caches: the scene's labels were embedded when the engine was built, the ingress
object captions were embedded, and one untimed command has run; every timed command is a new text,
as in a session (ingress still embeds each new command sentence). Medians and p90 over ``--commands`` commands; only commands that led to a question count.

**Cold**: a fresh scene whose attributes are made-up words never embedded in this process; timed are
building the engine (it embeds the labels in one batch) and the first command (``--cold-repeats``
fresh scenes each). ``engine build (warm)`` is building a second engine on an already-seen scene.

Growth: each warm median as a ratio to the 10-object one, and the exponent ``k`` of a least-squares
fit ``ms ~ edges^k``. Goal: <= 2 ms at 50 objects and <= 20 ms at 1,000 (warm command turn).
Timings are reported, never asserted.

    .venv/bin/python scripts/bench_grounding.py [--quick] [--sizes 10,50,200,1000]
        [--policies default,paper,ingress] [--commands 200] [--cold-repeats 3] [--json PATH]
"""
from __future__ import annotations

import argparse
import json
import math
import random
import resource
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

NOUNS = ("cup", "mug", "plate", "bowl", "bottle", "book", "remote", "laptop", "chair", "table", "lamp",
         "pillow", "phone", "box", "vase", "plant", "spoon", "knife", "keyboard", "glass", "towel", "bag")
COMMON = ("cup", "book", "bottle", "plate")          # drawn more often: several objects of one kind
COLOURS = ("red", "blue", "green", "white", "black", "yellow", "grey", "brown")
PREDICATES = ("on", "next to", "under", "in front of", "behind")
VERBS = ("", "bring me ", "get ", "pass me ", "can you hand me ", "please grab ", "find ", "give me ")
GOALS_MS = {50: 2.0, 1000: 20.0}


def made_up_word(rng: random.Random) -> str:
    """A pronounceable word no model has embedded in this process (an adjective-like label)."""
    syl = [rng.choice("bdfgklmnprstvz") + rng.choice("aeiou") for _ in range(rng.randint(2, 3))]
    return "".join(syl) + rng.choice(("ish", "y", "ous", "ic", "en"))


def make_scene(n: int, seed: int, fresh_words: int = 0):
    """A deterministic scene of ``n`` objects; ``fresh_words`` > 0 adds made-up attributes from a
    pool of that many new words (cold labels)."""
    from perception.scene import Relation, SceneGraph, SceneObject

    rng = random.Random(seed)
    pool = [made_up_word(rng) + str(seed % 997) for _ in range(fresh_words)]
    objects = [SceneObject(0, "table", (100.0, 300.0, 1080.0, 400.0), ("brown",))]
    for i in range(1, n):
        name = rng.choice(COMMON) if rng.random() < 0.4 else rng.choice(NOUNS)
        w, h = rng.uniform(30, 250), rng.uniform(30, 200)
        box = (rng.uniform(0, 1280 - w), rng.uniform(0, 720 - h), w, h)
        attrs = [rng.choice(COLOURS)] if rng.random() < 0.8 else []
        if pool:
            attrs.append(rng.choice(pool))
        objects.append(SceneObject(i, name, tuple(round(v, 1) for v in box), tuple(attrs)))
    rels, seen = [], set()
    target = round(1.5 * n)
    while len(rels) < target and n > 1:
        s, o = rng.randrange(n), rng.randrange(n)
        if rng.random() < 0.3:
            o = 0  # many things are on/under the table
        if s == o or (s, o) in seen:
            continue
        seen.add((s, o))
        rels.append(Relation(s, rng.choice(PREDICATES), o))
    return SceneGraph(tuple(objects), tuple(rels), (1280, 720), image_id=f"synthetic-{n}-{seed}", source="synthetic")


def make_commands(scene, count: int, seed: int) -> list[str]:
    """Distinct commands about kinds that occur more than once (so they usually lead to a question)."""
    rng = random.Random(seed)
    kinds: dict[str, list] = {}
    for o in scene.objects:
        kinds.setdefault(o.name, []).append(o)
    multi = [k for k, v in kinds.items() if len(v) > 1] or list(kinds)
    out, seen = [], set()
    for _ in range(count * 20):
        if len(out) >= count:
            break
        noun = rng.choice(multi)
        obj = rng.choice(kinds[noun])
        colour = next((a for a in obj.attributes if a in COLOURS), None)
        rel = next((r for r in scene.relations_of(obj.id) if r.subject_id == obj.id), None)
        form = rng.randrange(4)
        phrase = f"the {colour + ' ' if colour and form in (1, 3) else ''}{noun}"
        if rel is not None and form >= 2:
            phrase += f" {rel.predicate} the {scene.object(rel.object_id).name}"
        text = rng.choice(VERBS) + phrase + rng.choice(("", " please", " for me"))
        if text not in seen:
            seen.add(text)
            out.append(text)
    return out


def _ms(t0: float) -> float:
    return (time.perf_counter() - t0) * 1000.0


def _p90(xs: list[float]) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, math.ceil(0.9 * len(xs)) - 1)] if xs else float("nan")


def ask_and_reply(engine, text: str) -> tuple[float, float | None]:
    """(command ms, reply ms or None when the command did not lead to a question)."""
    from dialogue.channel import Utterance
    from dialogue.engine import State

    t0 = time.perf_counter()
    turn = engine.handle(Utterance(text))
    cmd_ms = _ms(t0)
    if engine.state is not State.WAITING_REPLY:
        return cmd_ms, None
    kind = turn.prompts[0].kind if turn.prompts else ""
    t0 = time.perf_counter()
    engine.handle(Utterance("the first one" if kind == "question" else "yes"))
    reply_ms = _ms(t0)
    if engine.state is State.WAITING_REPLY:
        engine.handle(Utterance("cancel"))
    return cmd_ms, reply_ms


def bench_warm(n: int, policy: str, sim, commands: int, seed: int) -> dict:
    from dialogue.engine import DialogueEngine
    from dialogue.options import DialogueOptions
    from perception.language.parser import parse

    scene = make_scene(n, seed)
    opts = DialogueOptions(policy=policy)
    DialogueEngine(scene, opts, sim=sim)               # labels embedded here (untimed)
    t0 = time.perf_counter()
    engine = DialogueEngine(scene, opts, sim=sim)
    build_ms = _ms(t0)
    if policy == "ingress" and sim.use_embeddings:      # ingress compares the command with object captions
        from dialogue.policies.ingress import caption
        sim.warm(caption(o.id, scene) for o in scene.objects)
    texts = make_commands(scene, commands + 1, seed + 1)
    ask_and_reply(engine, texts[0])                     # untimed: first-command costs
    cmd, rep, parse_ms = [], [], []
    for text in texts[1:]:
        t0 = time.perf_counter()
        parse(text)
        parse_ms.append(_ms(t0))
        c, r = ask_and_reply(engine, text)
        if r is not None:
            cmd.append(c)
            rep.append(r)
    return {"objects": n, "edges": len(scene.relations), "policy": policy, "commands": len(texts) - 1,
            "asked": len(cmd), "command_ms_median": statistics.median(cmd) if cmd else None,
            "command_ms_p90": _p90(cmd) if cmd else None,
            "reply_ms_median": statistics.median(rep) if rep else None, "reply_ms_p90": _p90(rep) if rep else None,
            "parse_ms_median": statistics.median(parse_ms), "engine_build_warm_ms": build_ms}


def bench_cold(n: int, policy: str, sim, repeats: int, seed: int) -> dict:
    from dialogue.engine import DialogueEngine
    from dialogue.options import DialogueOptions
    from dialogue.grounding.similarity import cache_size

    builds, firsts, new_labels = [], [], []
    for k in range(repeats):
        scene = make_scene(n, seed + 1000 * (k + 1), fresh_words=max(5, min(n, 60)))
        before = cache_size()
        t0 = time.perf_counter()
        engine = DialogueEngine(scene, DialogueOptions(policy=policy), sim=sim)
        builds.append(_ms(t0))
        new_labels.append(cache_size() - before)
        text = make_commands(scene, 1, seed + 7 + k)[0]
        firsts.append(ask_and_reply(engine, text)[0])
    return {"engine_build_cold_ms": statistics.median(builds), "new_labels": statistics.median(new_labels),
            "first_command_cold_ms": statistics.median(firsts), "cold_repeats": repeats}


def fit_exponent(edges: list[int], ms: list[float]) -> float | None:
    pts = [(math.log(e), math.log(m)) for e, m in zip(edges, ms) if e > 0 and m and m > 0]
    if len(pts) < 2:
        return None
    mx, my = statistics.fmean(p[0] for p in pts), statistics.fmean(p[1] for p in pts)
    den = sum((x - mx) ** 2 for x, _ in pts)
    return sum((x - mx) * (y - my) for x, y in pts) / den if den else None


def fmt(v, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def table(rows: list[dict], growth: dict, model_load_ms: float, threads: int | None) -> str:
    head = ["policy", "objects", "edges", "asked", "parse ms", "command ms p50", "p90", "reply ms p50", "p90",
            "x vs 10 obj", "build warm ms", "build cold ms (new labels)", "first cmd cold ms"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for r in rows:
        lines.append("| " + " | ".join([
            r["policy"], str(r["objects"]), str(r["edges"]), f"{r['asked']}/{r['commands']}", fmt(r["parse_ms_median"], 3),
            fmt(r["command_ms_median"]), fmt(r["command_ms_p90"]), fmt(r["reply_ms_median"]), fmt(r["reply_ms_p90"]),
            fmt(r.get("ratio_to_10")), fmt(r["engine_build_warm_ms"]),
            f"{fmt(r.get('engine_build_cold_ms'), 0)} ({fmt(r.get('new_labels'))})", fmt(r.get("first_command_cold_ms"), 1)]) + " |")
    lines.append("")
    for policy, g in growth.items():
        goals = ", ".join(f"{n} objects {fmt(ms)} ms vs goal {goal:g} ms: {'met' if ms is not None and ms <= goal else 'NOT met'}"
                          for n, (ms, goal) in g["goals"].items())
        lines.append(f"- {policy}: command ms ~ edges^{fmt(g['exponent'])} (reply ~ edges^{fmt(g['reply_exponent'])})"
                     + (f"; {goals}" if goals else ""))
    lines.append(f"- sentence model load (once per process, untimed elsewhere): {model_load_ms:.0f} ms; "
                 f"torch threads {threads if threads else '-'}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default=None, help="object counts (default 10,50,200,1000; --quick 10,50)")
    ap.add_argument("--policies", default="default,paper,ingress")
    ap.add_argument("--commands", type=int, default=None, help="timed commands per cell (default 200; --quick 15)")
    ap.add_argument("--cold-repeats", type=int, default=None, help="fresh scenes per cold cell (default 3; --quick 1)")
    ap.add_argument("--no-cold", action="store_true", help="skip the cold-label measurements")
    ap.add_argument("--lexical", action="store_true", help="no sentence embeddings (lexicon only)")
    ap.add_argument("--torch-threads", type=int, default=None, help="torch.set_num_threads (default: torch's own)")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--quick", action="store_true", help="small sizes and few commands")
    ap.add_argument("--json", type=Path, help="write the figures as JSON here")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in (args.sizes or ("10,50" if args.quick else "10,50,200,1000")).split(",") if s.strip()]
    policies = [p.strip() for p in args.policies.split(",") if p.strip()]
    commands = args.commands or (15 if args.quick else 200)
    cold_repeats = args.cold_repeats or (1 if args.quick else 3)
    if min(sizes) < 2 or commands < 1:
        print("bench_grounding: expected sizes >= 2 and --commands >= 1", file=sys.stderr)
        return 2

    from dialogue.grounding.similarity import Similarity, SimilarityError, cache_size
    try:
        sim = Similarity(use_embeddings=not args.lexical)
        t0 = time.perf_counter()
        threads = None
        if sim.use_embeddings:
            sim._model()
            import torch
            if args.torch_threads:
                torch.set_num_threads(args.torch_threads)
            threads = torch.get_num_threads()
        model_load_ms = _ms(t0)
    except SimilarityError as exc:
        print(f"bench_grounding: {exc}", file=sys.stderr)
        return 2
    rows = []
    for policy in policies:
        for n in sizes:
            r = bench_warm(n, policy, sim, commands, args.seed + n)
            if not args.no_cold:
                r.update(bench_cold(n, policy, sim, cold_repeats, args.seed + n + 100_000 * (1 + policies.index(policy))))
            rows.append(r)
            print(f"done {policy} {n}", file=sys.stderr)
    growth = {}
    for policy in policies:
        prs = [r for r in rows if r["policy"] == policy]
        base = prs[0]["command_ms_median"]
        for r in prs:
            r["ratio_to_10"] = (r["command_ms_median"] / base) if base and r["command_ms_median"] else None
        growth[policy] = {
            "exponent": fit_exponent([r["edges"] for r in prs], [r["command_ms_median"] for r in prs]),
            "reply_exponent": fit_exponent([r["edges"] for r in prs], [r["reply_ms_median"] for r in prs]),
            "goals": {n: (next((r["command_ms_median"] for r in prs if r["objects"] == n), None), g)
                      for n, g in GOALS_MS.items() if n in sizes}}
    print(f"\nGrounding latency per turn (warm caches unless marked cold), ms; {commands} commands per cell\n")
    print(table(rows, growth, model_load_ms, threads))
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"- labels embedded in this process: {cache_size()}; peak RSS {rss_mb:.0f} MB")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"sizes": sizes, "policies": policies, "commands": commands,
                                         "cold_repeats": cold_repeats, "model_load_ms": model_load_ms, "torch_threads": threads,
                                         "labels_embedded": cache_size(), "peak_rss_mb": rss_mb, "rows": rows,
                                         "growth": {p: {**g, "goals": {str(k): v for k, v in g["goals"].items()}}
                                                    for p, g in growth.items()}}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
