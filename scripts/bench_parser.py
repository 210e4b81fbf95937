"""Benchmark of the rule-based language scene graph parser on FACTUAL (VG region captions).

Usage::

    .venv/bin/python scripts/bench_parser.py [--split test|dev] [--json PATH] [--repeats 5] [--errors N]

For every caption, ``perception.language.parser.parse`` gives a graph; its triplets
(``LanguageGraph.triplets()``: edges plus ``(node, "is", attribute)``) are compared with the gold
scene graph (``"( girl , on , bed ) , ( girl , is , young )"``). Both sides get the same
normalisation before comparison:

* nouns (subject, and object unless the predicate is ``is``): ``lexicon.normalise_name`` (lower
  case, single spaces, last word singular);
* predicates: lower case, auxiliaries and ``the`` dropped (``is on`` -> ``on``, ``on the side of``
  -> ``on side of``; a bare ``is`` stays, as it marks attributes), every word lemmatised by a few suffix rules (``sitting in`` -> ``sit in``,
  ``parked on`` -> ``park on``, ``holds`` -> ``hold``, ``has`` -> ``have``; ``lie``/``lying``/``laying`` all -> ``lay``, as
  FACTUAL's annotators write it);
* attributes: lower case, single spaces.

Figures: micro-averaged triplet precision, recall and F1 over all captions; exact set match (the
caption's triplet set, plus its isolated nodes such as gold ``( pole )``, equals the gold one); mean
parse time per caption (the median over ``--repeats`` passes). Exact string matching is stricter
than the SPICE F1 FACTUAL reports (SPICE also accepts WordNet synonyms), so the reference figures
for the Stanford rule-based parser (SPICE F1 64.77, set match 19.30 on test) are an indication,
not a like-for-like comparison. Numbers in gold (``( boats , is , 5 )``) count against recall: the
parser does not emit counts as attributes.
"""
from __future__ import annotations

import argparse
import csv
import json
import re
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT / ".." / "shared"
sys.path.insert(0, str(ROOT))

from perception.language.lexicon import normalise_name  # noqa: E402
from perception.language.parser import parse  # noqa: E402

_AUX = {"is", "are", "was", "were", "be", "been", "being", "am"}
_IRREGULAR = {
    "has": "have", "had": "have", "having": "have", "lying": "lay", "laying": "lay", "lies": "lay",
    "lie": "lay", "lays": "lay", "lied": "lay",
    "made": "make", "held": "hold", "worn": "wear", "hung": "hang", "sat": "sit", "stood": "stand",
    "left": "leave", "built": "build", "shown": "show", "grown": "grow", "seen": "see",
    "drawn": "draw", "written": "write", "thrown": "throw", "stuck": "stick", "sold": "sell",
    "kept": "keep", "laid": "lay", "lit": "light", "tied": "tie", "dying": "die", "tying": "tie",
    "opening": "open", "covering": "cover", "entering": "enter", "covered": "cover",
    "opened": "open", "entered": "enter", "does": "do", "goes": "go", "skiing": "ski",
    "towards": "toward", "leaving": "leave", "leaves": "leave",
}
_VOWELS = set("aeiou")


def _restore_e(stem: str) -> str:
    """``mak`` -> ``make``, ``rid`` -> ``ride``, ``curv`` -> ``curve``: stems that lost an e."""
    if stem.endswith(("v", "z", "c", "ais", "ois", "aus", "dg", "rg")) or (
            len(stem) > 4 and stem.endswith("at") and stem[-3] not in _VOWELS):
        return stem + "e"
    if len(stem) <= 4 and len(stem) >= 2 and stem[-1] not in _VOWELS | set("wxy") and stem[-2] in _VOWELS \
            and (len(stem) == 2 or stem[-3] not in _VOWELS):
        return stem + "e"
    return stem


def lemma(word: str) -> str:
    """A crude lemma of one predicate word (the same rules for parser output and gold)."""
    w = word.lower()
    if w in _IRREGULAR:
        return _IRREGULAR[w]
    for suffix in ("ing", "ed"):
        if w.endswith(suffix) and len(w) >= len(suffix) + 2:
            stem = w[: -len(suffix)]
            if suffix == "ed" and stem.endswith("i"):
                return stem[:-1] + "y"
            if len(stem) > 2 and stem[-1] == stem[-2] and stem[-1] not in "lsfz":
                return stem[:-1]
            return _restore_e(stem)
    if len(w) > 3 and w.endswith("s") and not w.endswith(("ss", "us", "is")):
        if w.endswith("ies"):
            return w[:-3] + "y"
        if w.endswith(("ches", "shes", "sses", "xes")):
            return w[:-2]
        return w[:-1]
    return w


def norm_predicate(pred: str) -> str:
    words = re.sub(r"[\s_]+", " ", pred.lower()).strip().split()
    if words == ["is"] or not words:
        return "is"
    while len(words) > 1 and words[0] in _AUX:
        words = words[1:]
    words = [w for w in words if w != "the"] or words
    return " ".join(lemma(w) for w in words)


def norm_triplet(s: str, p: str, o: str) -> tuple[str, str, str]:
    pred = norm_predicate(p)
    obj = re.sub(r"\s+", " ", o.lower()).strip() if pred == "is" else normalise_name(o)
    return normalise_name(s), pred, obj


_GROUP = re.compile(r"\(([^()]*)\)")


def gold_graph(text: str) -> tuple[set[tuple[str, str, str]], set[str]]:
    """Gold triplets and isolated nodes of one FACTUAL ``scene_graph`` cell."""
    triplets: set[tuple[str, str, str]] = set()
    singles: set[str] = set()
    for group in _GROUP.findall(text):
        parts = [p.strip() for p in group.split(" , ")]
        if len(parts) == 3:
            triplets.add(norm_triplet(*parts))
        elif len(parts) == 1 and parts[0]:
            singles.add(normalise_name(parts[0]))
    return triplets, singles - {t[0] for t in triplets} - {t[2] for t in triplets if t[1] != "is"}


def predicted_graph(graph) -> tuple[set[tuple[str, str, str]], set[str]]:
    """Our triplets; a node reads as its modifiers and head ("train track": head track, modifier
    train), as FACTUAL names nodes by the whole compound."""
    def label(i: int) -> str:
        n = graph.nodes[i]
        return " ".join((*getattr(n, "modifiers", ()), n.name))
    triplets = {norm_triplet(label(e.subject), e.predicate, label(e.object)) for e in graph.edges}
    triplets |= {norm_triplet(label(i), "is", a) for i, n in enumerate(graph.nodes) for a in n.attributes}
    linked = {label(e.subject) for e in graph.edges} | {label(e.object) for e in graph.edges}
    singles = {normalise_name(label(i)) for i, n in enumerate(graph.nodes) if not n.attributes and label(i) not in linked}
    return triplets, singles


def run(rows: list[dict[str, str]], repeats: int, errors: int) -> dict[str, float]:
    tp = n_pred = n_gold = match = 0
    shown = 0
    for row in rows:
        gold, gold_single = gold_graph(row["scene_graph"])
        pred, pred_single = predicted_graph(parse(row["caption"]))
        tp += len(pred & gold)
        n_pred += len(pred)
        n_gold += len(gold)
        ok = pred == gold and pred_single == gold_single
        match += ok
        if not ok and shown < errors:
            shown += 1
            print(f"- {row['caption']!r}\n    gold {sorted(gold)} {sorted(gold_single)}\n"
                  f"    ours {sorted(pred)} {sorted(pred_single)}")
    times = []
    captions = [r["caption"] for r in rows]
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        for c in captions:
            parse(c)
        times.append((time.perf_counter() - t0) / max(1, len(captions)))
    p = tp / n_pred if n_pred else 0.0
    r = tp / n_gold if n_gold else 0.0
    return {
        "captions": len(rows), "gold_triplets": n_gold, "predicted_triplets": n_pred, "true_positives": tp,
        "precision": 100 * p, "recall": 100 * r, "f1": 100 * (2 * p * r / (p + r) if p + r else 0.0),
        "set_match": 100 * match / max(1, len(rows)), "ms_per_caption": 1000 * statistics.median(times),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--split", choices=("test", "dev"), default="test")
    ap.add_argument("--json", type=Path, help="write the figures as JSON to this path")
    ap.add_argument("--repeats", type=int, default=5, help="timing passes (median reported)")
    ap.add_argument("--errors", type=int, default=0, help="print this many mismatching captions")
    args = ap.parse_args(argv)
    path = SHARED / "data" / "factual" / f"{args.split}.csv"
    if not path.is_file():
        print(f"bench_parser: FACTUAL data not found at {path.resolve()} (../shared is absent); nothing to do")
        return 2
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    res = run(rows, args.repeats, args.errors)
    print(f"\nFACTUAL {args.split} ({res['captions']} captions), rule-based parser (perception.language.parser)\n")
    print("| precision | recall | F1 | set match | ms / caption |")
    print("|---:|---:|---:|---:|---:|")
    print(f"| {res['precision']:.2f} | {res['recall']:.2f} | {res['f1']:.2f} | {res['set_match']:.2f} "
          f"| {res['ms_per_caption']:.3f} |")
    print("\nReference (FACTUAL paper, Stanford rule-based parser, test, SPICE F1 with synonyms): "
          "F1 64.77, set match 19.30.")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"split": args.split, **res}, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
