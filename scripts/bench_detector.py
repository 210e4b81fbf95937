#!/usr/bin/env python3
"""Detector benchmark on the COCO photos in ../shared/data/coco.

First each backend alone and fused (``--backends``, default centernet, yolo, yolo-seg, both; scores
on CenterNet's scale, see ``perception/vision/fusion.py``): recall and precision at 0.2 and 0.3, AP50
(all-point, mean over the ground truth's classes, detections >= 0.05) and median ms per frame. Then:
Per-category recall and precision at IoU 0.5 at score thresholds 0.2 / 0.3 / 0.4 (one run at the
lowest threshold, filtered for the others), and median milliseconds per frame for detection and for
building the scene graph (relations + attributes). Prints a Markdown table; ``--json PATH`` also
writes the figures. Exits 2 with one line when the shared data is absent.

    .venv/bin/python scripts/bench_detector.py [--data DIR] [--json out.json] [--repeat 1] [--second-look]
        [--backends centernet,yolo,yolo-seg,both] [--per-class centernet|yolo|both]

``--second-look`` adds the side-by-side table of ``bench_second_look.py``'s detector part: plain,
tiles, the second look before and after its fused views, and with the classifier confirming weak
peaks, each with recall, precision and time per frame.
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

THRESHOLDS = (0.2, 0.3, 0.4)
FOCUS = ("cup", "bowl", "bottle", "wine glass", "book", "person", "remote", "spoon", "knife", "chair",
         "dining table", "potted plant", "teddy bear", "donut", "carrot")


def match(objects, dets, iou_min=0.5):
    """Greedy by score: (set of matched GT indices, number of true-positive detections per class)."""
    from perception.vision.detector import match_detections

    pairs = match_detections(dets, [(o["category"], o["bbox_xywh"]) for o in objects], iou_min)
    tp_by_class: dict[str, int] = {}
    for k in pairs:
        tp_by_class[dets[k].class_name] = tp_by_class.get(dets[k].class_name, 0) + 1
    return set(pairs.values()), tp_by_class


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "coco")
    ap.add_argument("--json", type=Path, help="also write the figures as JSON here")
    ap.add_argument("--repeat", type=int, default=1, help="timing runs per image (median over all)")
    ap.add_argument("--second-look", action="store_true",
                    help="also plain / tiles / second look / classifier side by side (bench_second_look.py)")
    ap.add_argument("--backends", default="centernet,yolo,yolo-seg,both",
                    help="backends side by side (centernet, yolo, yolo-seg, both, both-seg; '' for none)")
    ap.add_argument("--per-class", choices=("centernet", "yolo", "both"), default=None,
                    help="backend of the per-class table (default: the default detector)")
    ap.add_argument("--agree-min", type=float, default=None, help="fusion: override agree_min (for measuring)")
    args = ap.parse_args(argv)
    boxes = args.data / "boxes_compact.json"
    if not boxes.is_file():
        print(f"bench_detector: shared COCO data not found at {args.data} (needs boxes_compact.json and images/)",
              file=sys.stderr)
        return 2
    import cv2
    from perception.vision.detector import DetectorOptions
    from perception.vision.image_graph import build_scene_graph

    entries = json.loads(boxes.read_text())
    names = [b.strip() for b in args.backends.split(",") if b.strip()]
    if names:
        try:
            side = backends_part(args.data, entries, names, args.agree_min)
        except RuntimeError as exc:
            print(f"bench_detector: {exc}", file=sys.stderr)
            return 2
        print(backends_table(side, len(entries)))
        print()
    from perception.vision.fusion import make_detector

    try:  # the per-class table: the --per-class backend (default: the default detector)
        det = make_detector(args.per_class, DetectorOptions(score_min=min(THRESHOLDS), max_detections=100))
    except RuntimeError as exc:
        print(f"bench_detector: {exc}", file=sys.stderr)
        return 2
    print(f"Per class, {getattr(det, 'name', args.per_class)}:\n")
    default_score = DetectorOptions().score_min
    runs, det_ms, graph_ms, n_objects, n_relations = [], [], [], [], []
    for e in entries:
        image = cv2.imread(str(args.data / "images" / e["file_name"]))
        if image is None:
            print(f"bench_detector: cannot read {e['file_name']}", file=sys.stderr)
            return 2
        dets = None
        for _ in range(max(1, args.repeat)):
            t0 = time.perf_counter()
            dets = det.detect(image)
            det_ms.append((time.perf_counter() - t0) * 1000)
        at_default = [d for d in dets if d.score >= default_score]
        t0 = time.perf_counter()
        scene = build_scene_graph(image, at_default)
        graph_ms.append((time.perf_counter() - t0) * 1000)
        n_objects.append(len(scene.objects))
        n_relations.append(len(scene.relations))
        runs.append((e, dets))
    results = {}
    for th in THRESHOLDS:
        gt_n, gt_hit, det_n, det_tp = {}, {}, {}, {}
        for e, dets in runs:
            objs = [o for o in e["objects"] if not o.get("iscrowd")]
            kept = [d for d in dets if d.score >= th]
            used, tp = match(objs, kept)
            for i, o in enumerate(objs):
                gt_n[o["category"]] = gt_n.get(o["category"], 0) + 1
                gt_hit[o["category"]] = gt_hit.get(o["category"], 0) + (i in used)
            for d in kept:
                det_n[d.class_name] = det_n.get(d.class_name, 0) + 1
            for c, k in tp.items():
                det_tp[c] = det_tp.get(c, 0) + k
        per = {c: {"gt": gt_n.get(c, 0), "recall": gt_hit.get(c, 0) / gt_n[c] if gt_n.get(c) else None,
                   "detections": det_n.get(c, 0), "precision": det_tp.get(c, 0) / det_n[c] if det_n.get(c) else None}
               for c in sorted(set(gt_n) | set(det_n))}
        results[str(th)] = {"recall": sum(gt_hit.values()) / max(1, sum(gt_n.values())),
                            "precision": sum(det_tp.values()) / max(1, sum(det_n.values())),
                            "gt": sum(gt_n.values()), "detections": sum(det_n.values()), "per_class": per}
    timing = {"detect_ms_median": statistics.median(det_ms), "graph_ms_median": statistics.median(graph_ms),
              "objects_median": statistics.median(n_objects), "relations_median": statistics.median(n_relations),
              "images": len(runs), "default_score_min": default_score}
    print(table(results, timing))
    if args.second_look:
        from bench_second_look import detector_part, print_detector

        print()
        print_detector(detector_part(args.data, None))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"backends": side if names else {}, "thresholds": results, "timing": timing},
                                        indent=1) + "\n")
    return 0


def _backend(name: str, agree_min):
    from perception.vision.fusion import FusedDetector, make_detector

    kind, _, seg = name.partition("-")
    det = make_detector(kind, yolo_model="yolo11n-seg" if seg else "yolo11n")
    if agree_min is not None and isinstance(det, FusedDetector):
        det.agree_min = agree_min
    return det


def average_precision(scored: list[tuple[float, bool]], n_gt: int) -> float:
    """All-point interpolated AP (VOC 2010+) from (score, true positive) pairs of one class."""
    if n_gt == 0:
        return 0.0
    scored = sorted(scored, key=lambda x: -x[0])
    tp = cum = 0
    rec, prec = [0.0], [1.0]
    for _, ok in scored:
        cum += 1
        tp += ok
        rec.append(tp / n_gt)
        prec.append(tp / cum)
    for i in range(len(prec) - 2, -1, -1):
        prec[i] = max(prec[i], prec[i + 1])
    return sum((rec[i] - rec[i - 1]) * prec[i] for i in range(1, len(rec)))


def backends_part(data: Path, entries: list, names: list[str], agree_min=None) -> dict:
    """Each backend (scores on CenterNet's scale) on every photo once at 0.05: R/P at 0.2 and 0.3,
    AP50 (mean over the ground truth's classes), median ms per frame."""
    import cv2
    from perception.vision.detector import DetectorOptions, match_detections

    low = DetectorOptions(score_min=0.05, max_detections=300)
    out = {}
    for name in names:
        det = _backend(name, agree_min)
        per_image, ms = [], []
        for e in entries:
            image = cv2.imread(str(data / "images" / e["file_name"]))
            t0 = time.perf_counter()
            dets = det.detect_with(image, low)
            ms.append((time.perf_counter() - t0) * 1000)
            per_image.append((e, dets))
        row = {"ms_per_frame": round(statistics.median(ms), 1), "detector": getattr(det, "name", name)}
        for th in (0.2, 0.3):
            hit = n_gt = n_det = 0
            for e, dets in per_image:
                objs = [o for o in e["objects"] if not o.get("iscrowd")]
                kept = [d for d in dets if d.score >= th]
                pairs = match_detections(kept, [(o["category"], o["bbox_xywh"]) for o in objs])
                hit, n_gt, n_det = hit + len(pairs), n_gt + len(objs), n_det + len(kept)
            row[f"recall@{th}"], row[f"precision@{th}"] = round(hit / max(1, n_gt), 3), round(hit / max(1, n_det), 3)
        scored: dict[str, list] = {}
        gt_count: dict[str, int] = {}
        for e, dets in per_image:
            objs = [o for o in e["objects"] if not o.get("iscrowd")]
            for o in objs:
                gt_count[o["category"]] = gt_count.get(o["category"], 0) + 1
            pairs = match_detections(dets, [(o["category"], o["bbox_xywh"]) for o in objs])
            for k, d in enumerate(dets):
                scored.setdefault(d.class_name, []).append((d.score, k in pairs))
        row["ap50"] = round(sum(average_precision(scored.get(c, []), n) for c, n in gt_count.items()) / len(gt_count), 3)
        out[name] = row
    return out


def backends_table(side: dict, images: int) -> str:
    lines = [f"Detector backends on {images} COCO photos (IoU 0.5; scores on CenterNet's scale; AP50 all-point "
             "over the ground truth's classes, from detections >= 0.05):", "",
             "| backend | R / P @0.2 | R / P @0.3 | AP50 | ms per frame | vs CenterNet |", "|---|---|---|---|---|---|"]
    base = side.get("centernet", {}).get("ms_per_frame")
    for name, r in side.items():
        ratio = f"{r['ms_per_frame'] / base:.2f}x" if base else "-"
        lines.append(f"| {name} ({r['detector']}) | {r['recall@0.2']:.2f} / {r['precision@0.2']:.2f} | "
                     f"{r['recall@0.3']:.2f} / {r['precision@0.3']:.2f} | {r['ap50']:.3f} | {r['ms_per_frame']:.0f} | {ratio} |")
    return "\n".join(lines)


def table(results, timing) -> str:
    def f(v):
        return "-" if v is None else f"{v:.2f}"

    head = "| class | GT | " + " | ".join(f"R@{t} | P@{t}" for t in THRESHOLDS) + " |"
    lines = [head, "|" + "---|" * (2 + 2 * len(THRESHOLDS))]
    lines.append("| **all** | {} | ".format(results[str(THRESHOLDS[0])]["gt"]) + " | ".join(
        f"{f(results[str(t)]['recall'])} | {f(results[str(t)]['precision'])}" for t in THRESHOLDS) + " |")
    per0 = results[str(THRESHOLDS[0])]["per_class"]
    for c in [c for c in FOCUS if c in per0 and per0[c]["gt"]]:
        cells = []
        for t in THRESHOLDS:
            p = results[str(t)]["per_class"].get(c, {})
            cells.append(f"{f(p.get('recall'))} | {f(p.get('precision'))}")
        lines.append(f"| {c} | {per0[c]['gt']} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append(f"{timing['images']} images; median per frame: detection {timing['detect_ms_median']:.1f} ms, "
                 f"scene graph (relations + colours, at score >= {timing['default_score_min']}) "
                 f"{timing['graph_ms_median']:.1f} ms for a median of {timing['objects_median']:.0f} objects and "
                 f"{timing['relations_median']:.0f} relations.")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
