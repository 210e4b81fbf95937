#!/usr/bin/env python3
"""The second look, measured: detector recall/precision plain vs second look vs tiles, the
classifier on household things, and the latency a command on a photo pays for it.

1. Detector (the 20 COCO photos in ../shared/data/coco, IoU 0.5): **plain** (threshold 0.3);
   **tiles** (plain plus every class on the 2x2 tiles at 0.3, merged per class); **second look**
   (plain plus, for each class a command could name, that class's second look: full-frame peaks
   >= 0.1 and tiles >= 0.15 when the photo's graph holds the class, else >= 0.3 or seen by the full
   frame and a tile alike at >= 0.15, or confirmed by the ImageNet classifier), as if every class in
   the photo were named once; side by side: the best box of the views only, no classifier (before),
   the views fused, and the default (fused, classifier confirming).
   Recall over all ground-truth boxes, precision over all kept boxes, crops classified, time per frame.
2. Classifier (the household targets of ``suites/photos.jsonl`` whose noun the detector has no
   class for): how many a second look with the ImageNet classifier puts a box on (IoU >= 0.5),
   and its time per frame (proposals classified in one batch).
3. Classifier on Visual Genome (``../shared/data/vg``): every object of the VG photos whose name has
   ImageNet kin and no detector class, asked for by name: recall, precision, crops, time per frame,
   with the default proposals and with every proposal.
4. Latency per command on a photo: ``DialogueEngine.handle`` for the first command on a fresh photo
   (the engine and sentence model warm), median over the suite's commands, second look off / before
   / default / with ``--classifier``; "typical" = commands naming a detector class (``--commands`` of
   them, spread over the suite).

    .venv/bin/python scripts/bench_second_look.py [--data DIR] [--suite suites/photos.jsonl] [--quick] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


SECOND_LOOK_MODES = {  # name -> LookOptions overrides (the default second look last)
    "second look, best box, no classifier (before)": {"fuse_iou": 1.0, "verify": False},
    "second look, fused views, no classifier": {"verify": False},
    "second look (default: fused views, classifier confirms)": {},
}


def detector_part(data: Path, limit: int | None) -> dict:
    import cv2
    from dataclasses import replace

    from perception.vision.detector import DetectorOptions, match_detections, merge_detections
    from perception.vision.image_graph import default_detector
    from perception.vision.proposals import tile_peaks
    from perception.vision.second_look import FrameEvidence, LookOptions

    entries = json.loads((data / "boxes_compact.json").read_text())[:limit]
    det = default_detector()
    plain_opts = DetectorOptions()
    modes = ("plain", "tiles", *SECOND_LOOK_MODES)
    hits = {m: 0 for m in modes}
    kept_n = {m: 0 for m in modes}
    tp = {m: 0 for m in modes}
    times = {m: [] for m in modes}
    crops = {m: 0 for m in modes}
    gt_total = 0
    for e in entries:
        image = cv2.imread(str(data / "images" / e["file_name"]))
        truths = [(o["category"], o["bbox_xywh"]) for o in e["objects"] if not o.get("iscrowd")]
        gt_total += len(truths)
        t0 = time.perf_counter()
        plain = FrameEvidence([image], det, options=LookOptions()).detections
        times["plain"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        tiled = [d for d in tile_peaks(det, image) if d.score >= plain_opts.score_min]
        tiles = merge_detections(plain + tiled, plain_opts.merge_iou)
        times["tiles"].append(times["plain"][-1] + time.perf_counter() - t0)
        found = {"plain": plain, "tiles": tiles}
        for mode, overrides in SECOND_LOOK_MODES.items():
            t0 = time.perf_counter()
            ev = FrameEvidence([image], det, options=replace(LookOptions(), **overrides))
            present = {d.class_name for d in ev.detections}
            extra = []
            for c in sorted({name for name, _ in truths}):  # every class in the photo named once
                extra += ev.class_candidates(c, c in present)[: ev.options.max_added_per_class]
            found[mode] = merge_detections(list(ev.detections) + extra, plain_opts.merge_iou)
            times[mode].append(time.perf_counter() - t0)
            crops[mode] += ev.crops_classified
        for mode, dets in found.items():
            pairs = match_detections(dets, truths)
            hits[mode] += len(set(pairs.values()))
            tp[mode] += len(pairs)
            kept_n[mode] += len(dets)
    return {m: {"recall": round(hits[m] / max(1, gt_total), 3), "precision": round(tp[m] / max(1, kept_n[m]), 3),
                "boxes": kept_n[m], "ms_per_frame": round(1000 * statistics.median(times[m]), 1),
                "crops": crops[m]} for m in modes} | {"gt": gt_total, "images": len(entries)}


def _suite_cases(suite: Path):
    from assistant.suite import load_suite

    return [c for c in load_suite(suite) if c.image is not None and c.image.exists()]


def classifier_part(suite: Path, limit: int | None) -> dict:
    from perception.vision.camera import read_image
    from perception.vision.detector import coco_class_names
    from perception.vision.image_graph import default_detector
    from perception.language.parser import parse
    from perception.scene import iou
    from perception.vision.second_look import FrameEvidence, LookOptions, SecondLook, detector_classes_for

    cases = [c for c in _suite_cases(suite) if c.target_box is not None]
    cases = [c for c in cases if not detector_classes_for(parse(c.command).target_node().name, coco_class_names())]
    cases = cases[:limit]
    found = {"without classifier": 0, "with classifier": 0}
    unknown = 0
    clf_s = []
    evidence = {}
    for case in cases:
        graph = parse(case.command)
        for mode, on in (("without classifier", False), ("with classifier", True)):
            key = (str(case.image), on)
            if key not in evidence:
                evidence[key] = FrameEvidence([read_image(case.image)], default_detector(), options=LookOptions(classifier=on))
            ev = evidence[key]
            look = SecondLook(ev).look_again(graph)
            if on and "classifier" in ev.timings_s and key not in dict(clf_s):
                clf_s.append((key, ev.timings_s["classifier"]))
            if on and look.unknown:
                unknown += 1
            found[mode] += any(iou(o.box_xywh, case.target_box) >= 0.5 for o in look.added)
    return {"targets": len(cases), **found, "unknown_with_classifier": unknown,
            "classifier_ms_per_frame": round(1000 * statistics.median([s for _, s in clf_s]), 1) if clf_s else None,
            "crops_per_frame": LookOptions().max_crops}


def vg_part(vg: Path, max_crops_all: int = 200) -> dict:
    """The classifier on things the detector has no class for, over every Visual Genome object of the
    shipped VG photos whose name has ImageNet kin: each such name is asked for once per photo ("the
    <name>"); recall = VG objects of the name with an added box on them (IoU >= 0.5), precision = added
    boxes on some VG object of the name. Default proposals (``max_crops``) and every proposal."""
    from dataclasses import replace

    from perception.vision.camera import read_image
    from perception.vision.classifier import imagenet_kin
    from perception.vision.detector import coco_class_names
    from perception.vision.image_graph import default_detector
    from perception.language_graph import LanguageGraph, Node
    from perception.language.lexicon import normalise_name
    from perception.scene import iou
    from perception.vision.second_look import FrameEvidence, LookOptions, SecondLook, detector_classes_for

    graphs = json.loads((vg / "scene_graphs.json").read_text())
    det = default_detector()
    modes = {f"{LookOptions().max_crops} proposals (default)": LookOptions(classifier=True),
             "every proposal": LookOptions(classifier=True, max_crops=max_crops_all)}
    out = {m: {"objects": 0, "found": 0, "added": 0, "right": 0, "names": 0, "crops": 0, "s_per_frame": []}
           for m in modes}
    for g in graphs:
        path = vg / "images" / f"{g['image']['image_id']}.jpg"
        if not path.is_file():
            continue
        by_name: dict[str, list] = {}
        for o in g["objects"]:
            for n in {normalise_name(x) for x in o["names"]}:
                if n and imagenet_kin(n) and not detector_classes_for(n, coco_class_names()):
                    by_name.setdefault(n, []).append((o["x"], o["y"], o["w"], o["h"]))
        image = read_image(path)
        for mode, look in modes.items():
            t0 = time.perf_counter()
            ev = FrameEvidence([image], det, options=look)
            r = out[mode]
            for name, boxes in sorted(by_name.items()):
                added = SecondLook(ev).look_again(LanguageGraph(f"the {name}", (Node(name),))).added
                r["names"] += 1
                r["objects"] += len(boxes)
                r["found"] += sum(any(iou(a.box_xywh, b) >= 0.5 for a in added) for b in boxes)
                r["added"] += len(added)
                r["right"] += sum(any(iou(a.box_xywh, b) >= 0.5 for b in boxes) for a in added)
            r["crops"] += ev.crops_classified
            r["s_per_frame"].append(time.perf_counter() - t0)
    for r in out.values():
        r["recall"] = round(r["found"] / max(1, r["objects"]), 3)
        r["precision"] = round(r["right"] / r["added"], 3) if r["added"] else None
        r["s_per_frame"] = round(statistics.median(r["s_per_frame"]), 2) if r["s_per_frame"] else None
    return out


def latency_part(suite: Path, limit: int | None, detector: str | None = None, modes: str = "") -> dict:
    from dataclasses import replace

    from dialogue.channel import Utterance
    from dialogue.engine import DialogueEngine
    from dialogue.grounding.similarity import Similarity
    from perception.vision.camera import read_image
    from perception.vision.detector import coco_class_names
    from perception.vision.image_graph import default_detector
    from perception.language.parser import parse
    from perception.vision.second_look import FrameEvidence, LookOptions, SecondLook, detector_classes_for

    cases = _suite_cases(suite)
    step = max(1, len(cases) // limit) if limit else 1
    cases = cases[::step][:limit]
    sim = Similarity()
    sim.warm({"cup", "warm"})
    all_modes = {"second look off": None,
                 "second look, best box, no classifier (before)": LookOptions(fuse_iou=1.0, verify=False),
                 "second look on (default: fused views, classifier confirms)": LookOptions(),
                 "with --classifier (also nouns beyond COCO)": LookOptions(classifier=True)}
    wanted = [m.strip() for m in modes.split(",") if m.strip()]
    chosen = {m: v for m, v in all_modes.items() if not wanted or any(w in m for w in wanted)}
    from perception.vision.fusion import make_detector

    det = default_detector() if detector is None else make_detector(detector)
    out: dict = {}
    for mode, look in chosen.items():
        typical, other, cpu = [], [], []
        for case in cases:
            image = read_image(case.image)
            t0, c0 = time.perf_counter(), time.process_time()  # a fresh frame: detect, build, look, ground
            ev = FrameEvidence([image], det, options=look or LookOptions(enabled=False))
            scene = replace(ev.scene(), source=str(case.image))
            engine = DialogueEngine(scene, sim=sim, looker=SecondLook(ev, scene) if look else None)
            engine.handle(Utterance(case.command))
            dt = time.perf_counter() - t0
            cpu.append(time.process_time() - c0)
            named = detector_classes_for(parse(case.command).target_node().name, coco_class_names())
            (typical if named else other).append(dt)
        out[mode] = {"typical_s_median": round(statistics.median(typical), 3) if typical else None,
                     "typical_commands": len(typical),
                     "other_s_median": round(statistics.median(other), 3) if other else None,
                     "other_commands": len(other), "cpu_s_median": round(statistics.median(cpu), 3)}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "coco")
    ap.add_argument("--suite", type=Path, default=ROOT / "suites" / "photos.jsonl")
    ap.add_argument("--json", type=Path, help="also write the figures as JSON here")
    ap.add_argument("--quick", action="store_true", help="a few photos and commands only")
    ap.add_argument("--commands", type=int, default=30, help="commands timed per mode, spread over the suite (30)")
    ap.add_argument("--vg", type=Path, default=ROOT.parent / "shared" / "data" / "vg")
    ap.add_argument("--parts", default="detector,classifier,vg,latency", help="which parts to run (comma-separated)")
    ap.add_argument("--detector", choices=("centernet", "yolo", "both"), default=None,
                    help="latency: this detector (default: the default one, both fused when YOLO11n is installed)")
    ap.add_argument("--modes", default="", help="latency: only the modes whose names contain these words (comma-separated)")
    args = ap.parse_args(argv)
    if not (args.data / "boxes_compact.json").is_file():
        print(f"bench_second_look: shared COCO data not found at {args.data}", file=sys.stderr)
        return 2
    if not args.suite.is_file():
        print(f"bench_second_look: suite not found: {args.suite}", file=sys.stderr)
        return 2
    n = 4 if args.quick else None
    parts = {p.strip() for p in args.parts.split(",")}
    out = {}
    if "detector" in parts:
        out["detector"] = det = detector_part(args.data, n)
        print_detector(det)
    if "classifier" in parts:
        out["classifier"] = clf = classifier_part(args.suite, 6 if args.quick else None)
        print_classifier(clf, args.suite)
    if "vg" in parts and (args.vg / "scene_graphs.json").is_file() and not args.quick:
        out["vg"] = vgr = vg_part(args.vg)
        print_vg(vgr)
    if "latency" in parts:
        out["latency"] = lat = latency_part(args.suite, 8 if args.quick else args.commands, args.detector, args.modes)
        from perception.vision.fusion import default_choice

        out["latency_detector"] = name = args.detector or f"{default_choice()} (the default)"
        print_latency(lat, name)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


def print_detector(det: dict) -> None:
    print(f"Detector on {det['images']} COCO photos ({det['gt']} boxes, IoU 0.5):\n")
    print("| mode | recall | precision | boxes | crops classified | time per frame (ms) | vs plain |\n"
          "|---|---|---|---|---|---|---|")
    base = det["plain"]["ms_per_frame"] or 1.0
    for m in ("plain", "tiles", *SECOND_LOOK_MODES):
        r = det[m]
        print(f"| {m} | {r['recall']:.2f} | {r['precision']:.2f} | {r['boxes']} | {r['crops']} | "
              f"{r['ms_per_frame']:.0f} | {r['ms_per_frame'] / base:.1f}x |")
    print()


def print_classifier(clf: dict, suite: Path) -> None:
    print(f"Household targets the detector has no class for ({clf['targets']} in {suite.name}): a box on the "
          f"target without the classifier {clf['without classifier']}, with it {clf['with classifier']} "
          f"(ImageNet classifier on {clf['crops_per_frame']} proposals per frame: "
          f"{clf['classifier_ms_per_frame']} ms per frame; {clf['unknown_with_classifier']} nouns it has no class for).\n")


def print_vg(vgr: dict) -> None:
    print("| classifier on Visual Genome objects the detector has no class for (names with ImageNet kin) "
          "| names asked | objects | recall | boxes added | precision | crops | time per frame (s) |\n"
          "|---|---|---|---|---|---|---|---|")
    for m, r in vgr.items():
        prec = "-" if r["precision"] is None else f"{r['precision']:.2f}"
        print(f"| {m} | {r['names']} | {r['objects']} | {r['recall']:.2f} | {r['added']} | {prec} | {r['crops']} "
              f"| {r['s_per_frame']} |")
    print()


def print_latency(lat: dict, detector: str | None = None) -> None:
    if detector:
        print(f"Detector: {detector}\n")
    print("| latency per command on a fresh photo | typical (detector class), median s | other nouns, median s "
          "| CPU s per command (all), median |\n|---|---|---|---|")
    for m, r in lat.items():
        print(f"| {m} | {r['typical_s_median']} ({r['typical_commands']}) | {r['other_s_median']} "
              f"({r['other_commands']}) | {r['cpu_s_median']} |")


if __name__ == "__main__":
    sys.exit(main())
