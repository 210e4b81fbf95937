"""Command line: ``assistant`` runs text mode on the demo scene (or ``--scene FILE``)."""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import TextIO

from dialogue.options import POLICIES, DialogueOptions

__all__ = ["main", "build_parser"]


class CliError(Exception):
    """A start-up problem: printed as one line, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="assistant", description="Offline assistant that finds the object you mean "
                                "(IGSG scene-graph grounding with clarifying questions).")
    p.add_argument("--scene", help="scene file (project JSON or Visual Genome); default: the bundled demo scene")
    p.add_argument("--image-id", help="image id in a scene file holding several images")
    p.add_argument("--policy", default="default", choices=POLICIES, help="grounding and asking policy")
    p.add_argument("--threshold", type=float, default=0.8, help="Sentence-BERT cosine for a match (default 0.8)")
    p.add_argument("--max-questions", type=int, default=5, help="questions per command before giving up")
    p.add_argument("--sentence-model", default="", help="sentence-transformers model directory (default: packaged MiniLM)")
    p.add_argument("--lexical", action="store_true", help="match by the lexicon only, without sentence embeddings")
    p.add_argument("--output", help="append result JSON lines to this file instead of standard output")
    p.add_argument("--log", help="session log (JSON lines); default under ~/.local/state/igsg-assistant/")
    p.add_argument("--no-log", action="store_true", help="keep no session log")
    p.add_argument("--quiet", action="store_true", help="no greeting and no start-up lines")
    return p


def _fail(message: str) -> int:
    print(f"assistant: {message}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "eval":
        from .evaluate import main as eval_main
        return eval_main(argv[1:])
    args = build_parser().parse_args(argv)
    try:
        return _run_text(args)
    except CliError as exc:
        return _fail(str(exc))
    except BrokenPipeError:
        return 0


def _load_scene(args: argparse.Namespace):
    from perception.loaders import SceneError, load_scene

    from .options import demo_scene_path

    path = Path(args.scene) if args.scene else demo_scene_path()
    image_id = args.image_id
    if image_id is not None and image_id.isdigit():
        image_id = int(image_id)
    try:
        return load_scene(path, image_id)
    except SceneError as exc:
        raise CliError(str(exc)) from None


def _options(args: argparse.Namespace) -> DialogueOptions:
    try:
        return DialogueOptions(policy=args.policy, similarity_threshold=args.threshold, max_questions=args.max_questions,
                               sentence_model=args.sentence_model, use_embeddings=not args.lexical)
    except ValueError as exc:
        raise CliError(str(exc)) from None


def _run_text(args: argparse.Namespace) -> int:
    scene = _load_scene(args)
    options = _options(args)
    from dialogue.engine import DialogueEngine
    from dialogue.session import Session, SessionLog
    from dialogue.similarity import SimilarityError

    from .channels import TextChannel
    from .options import default_log_path

    try:
        engine = DialogueEngine(scene, options)
    except SimilarityError as exc:
        raise CliError(str(exc)) from None
    log_path = None if args.no_log else Path(args.log) if args.log else default_log_path()
    try:
        log = SessionLog(log_path)
    except OSError as exc:
        raise CliError(f"cannot write the session log {log_path}: {exc}") from None
    out: TextIO = sys.stdout
    result_file: TextIO | None = None
    if args.output:
        try:
            result_file = open(args.output, "a", encoding="utf-8")
        except OSError as exc:
            raise CliError(f"cannot write results to {args.output}: {exc}") from None
    if not args.quiet:
        print(f"scene: {scene.source} ({len(scene.objects)} objects, {len(scene.relations)} relations); "
              f"policy {options.policy}; log: {log_path or 'none'}", file=sys.stderr)

    def on_result(result) -> None:
        if result.grounded:
            print(result.readable(), file=out)
        target = result_file or out
        target.write(json.dumps(result.to_json()) + "\n")
        target.flush()

    greeting = None if args.quiet else "What should I get? (type a command; 'quit' to stop)"
    session = Session(scene, TextChannel(), engine=engine, log=log, on_result=on_result, greeting=greeting)
    try:
        session.run()
    finally:
        if result_file is not None:
            result_file.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
