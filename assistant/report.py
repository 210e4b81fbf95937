"""Evaluation output: the side-by-side table, failures with transcripts, the JSON report and the
questions-per-command histogram as a PNG (drawn with OpenCV, no plotting library)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from assistant.evaluate import Evaluation
from assistant.suite import CATEGORIES

__all__ = ["markdown_table", "failures_text", "write_json", "write_histogram"]

PAPER_ROWS = [("IGSG paper, detector scene graphs (batch 1)", 0.779, 0.89),
              ("IGSG paper, ideal scene graphs", 0.9117, 0.68),
              ("INGRESS (paper's baseline, batch 1)", 0.441, 0.809)]


def markdown_table(ev: Evaluation, with_paper: bool = True) -> str:
    head = "| policy | cases | success | mean questions | " + " | ".join(CATEGORIES) + " | questions 0 / 1 / 2 / 3+ |"
    sep = "|" + "---|" * (5 + len(CATEGORIES))
    lines = [head, sep]
    for p in ev.policies:
        s = ev.summary(p)
        cats = []
        for c in CATEGORIES:
            b = s["by_category"].get(c)
            cats.append(f"{b['success_rate']:.3f} ({b['cases']})" if b else "-")
        h = s["histogram"]
        lines.append(f"| {p} | {s['cases']} | {s['success_rate']:.3f} | {s['mean_questions']:.2f} | " + " | ".join(cats)
                     + f" | {h['0']} / {h['1']} / {h['2']} / {h['3+']} |")
    if with_paper:
        for name, rate, q in PAPER_ROWS:
            lines.append(f"| {name} | - | {rate:.3f} | {q:.2f} | " + " | ".join("-" for _ in CATEGORIES) + " | - |")
    out = "\n".join(lines)
    detected = [(p, ev.summary(p).get("image_cases")) for p in ev.policies]
    if any(d for _, d in detected):
        out += "\n\nPhoto cases (scene graphs built by the detector):\n\n| policy | photo cases | success | target detected | " \
               "success when detected | mean questions when detected | nothing to find: success |\n|---|---|---|---|---|---|---|"
        for p, d in detected:
            if d:
                out += (f"\n| {p} | {d['cases']} | {d['success_rate']:.3f} | {d['target_detected']} | "
                        f"{d['success_rate_when_detected']:.3f} | {d['mean_questions_when_detected']:.2f} | "
                        f"{d['success_rate_no_target']:.3f} ({d['no_target']}) |")
    splits = []
    for p in ev.policies:
        f = ev.summary(p)["failures"]
        if f:
            splits.append(f"{p}: " + ", ".join(f"{k} {v}" for k, v in sorted(f.items())))
    if splits:
        out += "\n\nFailures by reason: " + "; ".join(splits)
    skipped = ev.skipped()
    if skipped:
        out += f"\n\nSkipped {len(skipped)} case(s): " + "; ".join(sorted({r.skipped_reason for r in skipped}))
    return out


def failures_text(ev: Evaluation, limit: int = 20) -> str:
    lines = []
    bad = [r for r in ev.results if not r.success and r.status != "skipped"]
    for r in bad[:limit]:
        lines.append(f"- [{r.policy}] {r.case_id} ({r.category}, {r.failure}, {r.status}, iou={r.iou}): {r.command!r}")
        for who, text in r.transcript:
            lines.append(f"    {who}: {text}")
    if len(bad) > limit:
        lines.append(f"... and {len(bad) - limit} more in the JSON report")
    return "\n".join(lines)


def write_json(ev: Evaluation, path: str | Path) -> None:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    data = {"settings": ev.settings, "policies": ev.policies, "summary": [ev.summary(x) for x in ev.policies],
            "cases": [r.to_json() for r in ev.results]}
    p.write_text(json.dumps(data, indent=1, default=str))


_COLOURS = [(200, 120, 40), (60, 160, 60), (60, 60, 200), (160, 60, 160), (40, 170, 200)]


def write_histogram(ev: Evaluation, path: str | Path, width_px: int = 720, height_px: int = 420) -> None:
    """Share of commands by number of questions asked (0, 1, 2, 3+), one bar colour per policy."""
    import cv2  # heavy: only when a histogram is drawn

    img = np.full((height_px, width_px, 3), 255, np.uint8)
    left, right, top, bottom = 60, 20, 50, 60
    plot_w, plot_h = width_px - left - right, height_px - top - bottom
    buckets = ["0", "1", "2", "3+"]
    cv2.putText(img, "Questions per command (share of commands)", (left, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.7,
                (0, 0, 0), 2, cv2.LINE_AA)
    for k in range(0, 11, 2):  # y axis: share of commands
        y = top + plot_h - int(plot_h * k / 10)
        cv2.line(img, (left, y), (left + plot_w, y), (225, 225, 225), 1)
        cv2.putText(img, f"{k / 10:.1f}", (15, y + 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (80, 80, 80), 1, cv2.LINE_AA)
    group_w = plot_w / len(buckets)
    n = max(1, len(ev.policies))
    bar_w = group_w * 0.8 / n
    for pi, policy in enumerate(ev.policies):
        s = ev.summary(policy)
        total = max(1, s["cases"])
        colour = _COLOURS[pi % len(_COLOURS)]
        for bi, b in enumerate(buckets):
            share = s["histogram"][b] / total
            x0 = int(left + bi * group_w + group_w * 0.1 + pi * bar_w)
            y0 = int(top + plot_h - share * plot_h)
            cv2.rectangle(img, (x0, y0), (int(x0 + bar_w) - 2, top + plot_h), colour, -1)
        lx = left + 10 + pi * 150
        cv2.rectangle(img, (lx, height_px - 22), (lx + 14, height_px - 8), colour, -1)
        cv2.putText(img, policy, (lx + 20, height_px - 9), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    for bi, b in enumerate(buckets):
        x = int(left + bi * group_w + group_w / 2) - 10
        cv2.putText(img, b, (x, top + plot_h + 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.line(img, (left, top + plot_h), (left + plot_w, top + plot_h), (0, 0, 0), 1)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(p), img):
        raise OSError(f"cannot write the histogram to {p}")
