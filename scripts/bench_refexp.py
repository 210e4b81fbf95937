"""Benchmark of head nouns on real referring expressions: Google RefExp (5,000 human descriptions of
COCO objects, each with the target's category).

Usage::

    .venv/bin/python scripts/bench_refexp.py [--data DIR] [--limit N] [--quick] [--no-wordnet]
        [--errors 40] [--json PATH]

Every expression is parsed by ``perception.language.parser.parse``; the target node's name (the head noun)
is compared with the target's COCO category the way the matcher compares a said name with an
object's names, through the lexicon and WordNet only (no embeddings): the category and the
everyday names a detector class carries (``lexicon.everyday_names``: "couch" -> sofa, "person" ->
man, woman, ...). A generic head ("one", "thing") or an empty parse counts as a miss.

Figures, overall and per category:

* **head maps to the category**: the strict figure, the parse's head noun against the category;
* **or its whole**: the head names none of the categories and is a part or garment of a whole
  that maps ("the arm of the man", "the man's arm", "the chair leg", or WordNet's wholes of the
  head: "the tabletop", "a hand holding a corn dog", "the red sweater"): the matcher offers the
  whole when the scene has no such part (the README's headline);
* **or offered as the closest**: no name matches, but the matcher would offer an object of the
  target's category as the closest one ("goat" for a sheep, "planter" for a potted plant), so
  one yes/no question reaches it (uses the sentence model as the matcher does);
* **halves**: the first two figures on the first and the second half of the expressions (rules
  were written from failures of the first half only);
* **false matches**: expressions whose head (or whole) also matches another category than the
  target's, of the detector's 80 (an upper bound: the images' other annotations are not in
  ``../shared``), and of the target categories of other expressions on the same image.

And the words taken as the head when it fails, most frequent first, with an example each.
Many misses are the dataset's own category choices (a "chair" annotated as couch, a "goat" as
sheep, a "van" as car), which no head-noun rule should "fix". ``--no-wordnet`` measures the
lexicon alone.
"""
from __future__ import annotations

import argparse
import collections
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / ".." / "shared" / "data" / "refexp"
sys.path.insert(0, str(ROOT))


def load(data: Path) -> list[dict]:
    path = data / "refexp_gt_5000.json"
    if not path.is_file():
        raise SystemExit(f"skipped: {path} is absent (../shared/data/refexp)")
    items = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(items, list) or not all("refexp" in i and "target_category" in i for i in items[:10]):
        raise SystemExit(f"expected a list of {{refexp, target_category}} in {path}")
    return items


def run(items: list[dict], use_wordnet: bool) -> dict:
    from dialogue.grounding.similarity import Similarity
    from perception.language.parser import parse

    try:
        sim = Similarity(use_embeddings=False, use_wordnet=use_wordnet)
    except TypeError:  # the code before WordNet (for a "before" figure)
        sim = Similarity(use_embeddings=False)
    classes = ROOT / "perception" / "models" / "coco_classes.txt"   # the detector's 80 classes
    categories = sorted({c.strip() for c in classes.read_text(encoding="utf-8").splitlines() if c.strip()}
                        | {i["target_category"] for i in items})
    mapped = _Mapper(sim, categories)
    in_image: dict[object, set[str]] = collections.defaultdict(set)
    for item in items:
        in_image[item.get("coco_image_id", id(item))].add(item["target_category"])
    per_cat: dict[str, list[int]] = collections.defaultdict(lambda: [0, 0])
    fails: collections.Counter[str] = collections.Counter()
    example: dict[str, str] = {}
    how_counts: collections.Counter[str] = collections.Counter()
    whole = near = 0
    rows = []               # per expression: (strict, resolved, with offers, false strict, false resolved, false in image)
    offered = _offer_check(use_wordnet)
    try:
        from dialogue.grounding.matching import STRONG_NAMES as strong
        from dialogue.grounding.matching import reads_as_part as as_part
    except ImportError:     # the code before the part reading (for a "before" figure)
        strong, as_part = frozenset(), (lambda g, sim: False)
    t0 = time.perf_counter()
    for item in items:
        text, cat = item["refexp"], item["target_category"]
        g = parse(text)
        head = "" if g.is_empty else g.target_node().name
        m = mapped.match(head, cat) if head else None
        part = bool(head) and as_part(g, sim)      # "the hood of the car": only the part's names count
        ok = m is not None and m.ok and m.how != "generic" and not (part and m.how not in strong)
        heads = mapped.categories(head, strong if part else None)
        # the names the matcher falls back to when no object has the head's name: the whole it is part of
        names = [head] if heads or not head else wholes(g, sim)
        reached = set().union(*(mapped.categories(n) for n in names)) if names else set()
        resolved = ok or cat in reached
        per_cat[cat][0] += ok
        per_cat[cat][1] += 1
        if ok:
            how_counts[m.how] += 1
        elif resolved:
            whole += 1      # "the arm of the man", "the chair leg", "a hand holding a corn dog": offered the whole
        offer = not resolved and bool(head) and offered(g, cat)
        near += offer       # "goat" for a sheep: offered as the closest object ("Do you mean the sheep?")
        others = in_image[item.get("coco_image_id", id(item))] - {cat}
        rows.append((ok, resolved, resolved or offer, bool(heads - {cat}), bool(reached - {cat}), bool(reached & others)))
        if not ok:
            key = f"{head or '(nothing)'} -> {cat}"
            fails[key] += 1
            example.setdefault(key, text)
    seconds = time.perf_counter() - t0
    use_wordnet = bool(getattr(sim, "use_wordnet", False)) and sim.wordnet() is not None
    hits = sum(v[0] for v in per_cat.values())
    n = max(1, len(items))
    half = len(items) // 2
    shared = sum(1 for item in items if len(in_image[item.get("coco_image_id", id(item))]) > 1)
    return {"expressions": len(items), "head_matches_category": hits, "accuracy": hits / n,
            "whole_matches_category": whole, "accuracy_with_wholes": (hits + whole) / n,
            "offered_as_closest": near, "accuracy_with_offers": (hits + whole + near) / n,
            "halves": {name: {"n": len(part), "accuracy": _share(part, 0), "accuracy_with_wholes": _share(part, 1)}
                       for name, part in (("first", rows[:half]), ("second", rows[half:]))},
            "false_matches": {"categories": len(categories), "head": sum(r[3] for r in rows),
                              "head_rate": sum(r[3] for r in rows) / n, "with_wholes": sum(r[4] for r in rows),
                              "with_wholes_rate": sum(r[4] for r in rows) / n,
                              "same_image": sum(r[5] for r in rows), "same_image_expressions": shared},
            "wordnet": use_wordnet, "how": dict(how_counts), "seconds": seconds,
            "per_category": {c: {"n": v[1], "accuracy": v[0] / v[1]} for c, v in sorted(per_cat.items())},
            "failures": [{"head_to_category": k, "count": n, "example": example[k]} for k, n in fails.most_common()]}


def _share(rows: list[tuple], column: int) -> float:
    return sum(1 for r in rows if r[column]) / max(1, len(rows))


class _Mapper:
    """The matcher's name test against every category, cached by word: ``categories(word)`` is
    the set of categories whose name or everyday names the word matches (not generically)."""

    def __init__(self, sim, categories: list[str]) -> None:
        from perception.language.lexicon import everyday_names, normalise_name

        self.sim = sim
        self.names = {c: (c, normalise_name(c), *everyday_names(c)) for c in categories}
        self._cache: dict[str, frozenset[str]] = {}

    def match(self, said: str, cat: str):
        names = self.names.get(cat)
        if names is None:
            from perception.language.lexicon import everyday_names, normalise_name
            names = self.names[cat] = (cat, normalise_name(cat), *everyday_names(cat))
        return self.sim.name(said, names)

    def categories(self, said: str, only: frozenset[str] | None = None) -> frozenset[str]:
        """``only``: the ways of matching that count (the matcher's strong names for a part)."""
        hit = self._cache.get(said)
        if hit is None:
            hit = {c: self.match(said, c).how for c in self.names if _good(self.match(said, c))} if said else {}
            self._cache[said] = hit
        return frozenset(c for c, how in hit.items() if only is None or how in only)


def _good(m) -> bool:
    return m.ok and m.how != "generic"


def _offer_check(use_wordnet: bool):
    """Whether the matcher, finding no object of the head's name in a scene that holds the target,
    would offer the target as the closest object (WordNet backed by embeddings, or embeddings):
    the category stands in for the target object (the sentence model is loaded for this)."""
    from dialogue.grounding.similarity import Similarity
    from perception.scene import SceneObject

    try:
        from dialogue.grounding.closest import name_closeness
        sim = Similarity(use_wordnet=use_wordnet)
    except (ImportError, TypeError):      # the code before closest offers (a "before" figure)
        return lambda g, cat: False

    def check(g, cat: str) -> bool:
        from perception.language.lexicon import everyday_names

        obj = SceneObject(0, cat, (0.0, 0.0, 1.0, 1.0), (), tuple(everyday_names(cat)))
        return name_closeness(g.target_node(), obj, sim)[0] > 0.0
    return check


def wholes(g, sim) -> list[str]:
    """What the target is a part of, as the matcher reads it (:func:`dialogue.grounding.matching.wholes_of`):
    the holder of a "has" edge ("the arm of the man", "the man's arm", "the reflection of a cat"),
    noun modifiers ("the chair leg"), else WordNet's wholes of the head ("a hand holding a corn
    dog": a person's)."""
    node = g.target_node()
    try:
        from dialogue.grounding.matching import wholes_of
        found = list(wholes_of(g, sim))
    except ImportError:   # the code before WordNet's wholes (for a "before" figure)
        found = [g.nodes[e.subject].name for e in g.edges if e.object == g.target and e.predicate == "has"]
    return found + list(getattr(node, "modifiers", ()))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, default=DATA, help="folder with refexp_gt_5000.json")
    ap.add_argument("--limit", type=int, default=0, help="only the first N expressions")
    ap.add_argument("--quick", action="store_true", help="the first 1,000 expressions")
    ap.add_argument("--no-wordnet", action="store_true", help="the lexicon alone")
    ap.add_argument("--errors", type=int, default=40, help="failure head words to list")
    ap.add_argument("--json", type=Path, help="write every figure and failure here")
    a = ap.parse_args(argv)
    items = load(a.data)
    limit = a.limit or (1000 if a.quick else 0)
    if limit:
        items = items[:limit]
    r = run(items, not a.no_wordnet)
    print(f"## Head nouns on Google RefExp ({r['expressions']} human expressions)\n")
    print("| expressions | head maps to the target's category | accuracy | through | or its whole (\"the arm of the man\") | accuracy with wholes | or offered as the closest (\"goat\" for a sheep) | accuracy with offers | WordNet | parse + match per expression |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    how = ", ".join(f"{k} {v}" for k, v in sorted(r["how"].items(), key=lambda kv: -kv[1]))
    print(f"| {r['expressions']} | {r['head_matches_category']} | **{r['accuracy']:.4f}** | {how} | "
          f"{r['whole_matches_category']} | {r['accuracy_with_wholes']:.4f} | {r['offered_as_closest']} | "
          f"{r['accuracy_with_offers']:.4f} | {'yes' if r['wordnet'] else 'no'} | {1000 * r['seconds'] / max(1, r['expressions']):.2f} ms |")
    h, f = r["halves"], r["false_matches"]
    print(f"\nHalves: first {h['first']['n']} {h['first']['accuracy']:.3f} (with wholes {h['first']['accuracy_with_wholes']:.3f}), "
          f"second {h['second']['n']} {h['second']['accuracy']:.3f} (with wholes {h['second']['accuracy_with_wholes']:.3f})")
    print(f"False matches (the name read also matches another of {f['categories']} categories): head {f['head']} "
          f"({f['head_rate']:.3f}), with wholes {f['with_wholes']} ({f['with_wholes_rate']:.3f}); another target "
          f"category of the same image {f['same_image']} (of {f['same_image_expressions']} expressions whose image has two)")
    worst = sorted(((c, v) for c, v in r["per_category"].items() if v["n"] >= 20), key=lambda cv: cv[1]["accuracy"])[:8]
    print("\nLowest categories (20+ expressions): " + ", ".join(f"{c} {v['accuracy']:.2f} ({v['n']})" for c, v in worst))
    print(f"\nHeads taken when the category was missed (top {a.errors} of {len(r['failures'])} kinds):\n")
    print("| head -> category | count | example |")
    print("|---|---|---|")
    for f in r["failures"][:a.errors]:
        print(f"| {f['head_to_category']} | {f['count']} | {f['example']} |")
    if a.json:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(r, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
