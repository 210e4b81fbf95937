"""``assistant eval SUITE...``: run the evaluation suites (:mod:`assistant.evaluate`) with a
simulated user, print the side-by-side table and write the report (:mod:`assistant.report`)."""
from __future__ import annotations

import argparse
import sys
import time

from dialogue.grounding.similarity import SimilarityError
from dialogue.options import POLICIES, DialogueOptions

from assistant.argtypes import add_look_arguments, look_options
from assistant.evaluate import evaluate
from assistant.spoken import spoken_channel_factory
from assistant.suite import SuiteError, load_suite
from perception.vision.choice import add_detector_arguments

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="assistant eval", description="Run evaluation suites with a simulated user.")
    p.add_argument("suites", nargs="+", help="suite files (JSON lines)")
    p.add_argument("--policy", default="default,paper,ingress",
                   help=f"comma-separated policies among {', '.join(POLICIES)} (default: all three)")
    p.add_argument("--scenes", help="base folder for relative scene/image paths (default: each suite's folder)")
    p.add_argument("--report", default="eval-out/report.json", help="JSON report with every case's transcript")
    p.add_argument("--plot", default="eval-out/questions_histogram.png", help="histogram PNG of questions per command")
    p.add_argument("--threshold", type=float, default=0.8)
    p.add_argument("--max-questions", type=int, default=5)
    p.add_argument("--embeddings", default="fast", choices=("fast", "reference"),
                   help="sentence embeddings: fast (numpy, default) or reference (sentence-transformers)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--category", action="append", help="only cases of this category (repeatable)")
    p.add_argument("--limit", type=int, help="only the first N cases")
    p.add_argument("--failures", type=int, default=15, help="failures listed with transcripts on the terminal")
    p.add_argument("--spoken", action="store_true", help="speak every command and reply with espeak-ng and recognise it")
    p.add_argument("--score-min", type=float, default=None, help="detector score threshold for photo cases")
    p.add_argument("--class-score-min", action="append", default=[], metavar="CLASS=SCORE",
                   help="per-class detector threshold, e.g. 'dining table=0.2' (repeatable)")
    add_detector_arguments(p)
    add_look_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    return p


def main(argv: list[str] | None = None) -> int:
    # the report draws its histogram with numpy and cv2: imported once a run is to be reported
    from assistant.report import failures_text, markdown_table, write_histogram, write_json

    args = build_parser().parse_args(argv)
    policies = [p.strip() for p in args.policy.split(",") if p.strip()]
    bad = [p for p in policies if p not in POLICIES]
    if bad or not policies:
        print(f"assistant eval: expected policies among {', '.join(POLICIES)}, got {args.policy!r}", file=sys.stderr)
        return 2
    try:
        cases = [c for s in args.suites for c in load_suite(s, args.scenes)]
        base = DialogueOptions(similarity_threshold=args.threshold, max_questions=args.max_questions,
                               embeddings=args.embeddings)
    except (SuiteError, ValueError) as exc:
        print(f"assistant eval: {exc}", file=sys.stderr)
        return 2
    if args.category:
        cases = [c for c in cases if c.category in args.category]
    if args.limit:
        cases = cases[: args.limit]
    factory = None
    if args.spoken:
        try:
            factory = spoken_channel_factory()
        except Exception as exc:
            print(f"assistant eval: --spoken is unavailable: {str(exc).splitlines()[0]}", file=sys.stderr)
            return 2
    try:
        detector = _detector(args)
        look_options(args)
    except (ValueError, RuntimeError) as exc:
        print(f"assistant eval: {exc}", file=sys.stderr)
        return 2
    t0 = time.monotonic()
    progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    try:
        ev = evaluate(cases, policies, base, seed=args.seed, progress=progress, channel_factory=factory,
                      detector=detector, look=look_options(args))
    except SimilarityError as exc:
        print(f"assistant eval: {exc}", file=sys.stderr)
        return 2
    ev.settings["spoken"] = bool(args.spoken)
    ev.settings["detector"] = {"score_min": args.score_min, "class_score_min": args.class_score_min,
                               "detector": args.detector or "default", "yolo_model": args.yolo_model}
    print(markdown_table(ev))
    text = failures_text(ev, args.failures)
    if text:
        print("\nFailures:\n" + text)
    try:
        write_json(ev, args.report)
        write_histogram(ev, args.plot)
    except OSError as exc:
        print(f"assistant eval: {exc}", file=sys.stderr)
        return 2
    print(f"\n{len(cases)} case(s) x {len(policies)} polic{'y' if len(policies) == 1 else 'ies'} in "
          f"{time.monotonic() - t0:.1f} s; report: {args.report}; histogram: {args.plot}")
    return 0


def _detector(args):
    """The detector ``--detector`` / ``--yolo-model`` / the thresholds name (None: the default one,
    loaded with the first photo)."""
    if not (args.detector or args.score_min is not None or args.class_score_min or args.yolo_model != "yolo11n"):
        return None
    # heavy (torch, cv2): only with detector settings given
    from perception.vision.fusion import detector_from_args

    return detector_from_args(args)
