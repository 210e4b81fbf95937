"""Command line.

``assistant`` runs a session (text mode on the bundled demo scene by default); ``--scene``,
``--image`` or ``--camera`` choose what it looks at; ``--live`` or ``--recorded`` how it hears.
``assistant eval SUITE...`` runs evaluation suites; ``assistant scene --image F`` writes the
scene graph the assistant sees; ``assistant serve`` runs it as a WebSocket/HTTP service.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from dialogue.engine import DialogueEngine
from dialogue.grounding.similarity import Similarity, SimilarityError
from dialogue.lines import LineWriter, one_line, stream_writer
from dialogue.session import Session, SessionLog
from perception.language.words import default_words

from assistant.argtypes import OneLineParser
from assistant.eval_cmd import main as eval_main
from assistant.options import OptionsError, add_session_arguments, check_one_source, dialogue_options
from assistant.paths import default_log_path
from assistant.scene_cmd import main as scene_main
from assistant.serve import main as serve_main
from assistant.signals import Stop, stop_on_signals
from assistant.wiring import AnnotatingChannel, SceneSource, WiringError, make_channel, preload_recognisers

__all__ = ["main", "build_parser"]


class CliError(Exception):
    """A start-up problem: printed as one line, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="assistant", description="Offline assistant that finds the object you mean "
                                "(IGSG scene-graph grounding with clarifying questions). Subcommands: "
                                "'assistant eval SUITE...', 'assistant scene --image FILE', "
                                "'assistant serve [--host H --port P --token T]'.")
    add_session_arguments(p, local=True)
    out = p.add_argument_group("output")
    out.add_argument("--output", help="append result JSON lines to this file instead of standard output")
    out.add_argument("--log", help="session log (JSON lines); default under ~/.local/state/igsg-assistant/")
    out.add_argument("--no-log", action="store_true", help="keep no session log")
    out.add_argument("--quiet", action="store_true", help="no greeting and no start-up lines")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; every way it ends is a line and an exit status, never a traceback:
    2 for a start-up problem, 128 + the signal for SIGINT/SIGTERM/SIGHUP before a session runs
    (during one they end it like Ctrl-C: the open command gets its result line)."""
    if sys.stderr is None:  # 2>&- : say nothing rather than fail on every message
        sys.stderr = open(os.devnull, "w")
    try:
        with stop_on_signals() as stopped:
            code = _main(argv)
            if stopped.signum is not None:
                print(f"assistant: stopped by {Stop(stopped.signum).name}", file=sys.stderr)
            return stopped.exit_status(code)
    except BaseException as exc:  # noqa: BLE001 - a signal may surface wrapped (an import turns it into RuntimeError)
        stop = _stop_in(exc)
        if stop is None:
            raise
        print(f"assistant: {_signal_name(stop)}", file=sys.stderr)
        return 128 + getattr(stop, "signum", 2)


def _stop_in(exc: BaseException | None) -> BaseException | None:
    """The KeyboardInterrupt (or Stop) that caused ``exc``, if one did."""
    seen = 0
    while exc is not None and seen < 20:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return None


def _signal_name(exc: BaseException) -> str:
    return f"stopped by {exc.name}" if hasattr(exc, "name") else "interrupted"


def _main(argv: list[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "eval":
        return eval_main(argv[1:])
    if argv and argv[0] == "serve":
        return serve_main(argv[1:])
    if argv and argv[0] == "scene":
        return scene_main(argv[1:])
    args = build_parser().parse_args(argv)
    preload_recognisers(args)     # a spoken mode's model loads while the rest starts
    try:
        _check_std_streams(args)
        return _run(args)
    except CliError as exc:
        print(f"assistant: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        _silence_stdout()
        return 0


def _check_std_streams(args: argparse.Namespace) -> None:
    """A closed standard input or output (``<&-``, ``>&-``) is a start-up problem where it is needed."""
    if sys.stdout is None:
        if not args.output:
            raise CliError("standard output is closed: give --output FILE for the results (or open it)")
        sys.stdout = open(os.devnull, "w")  # prompts go nowhere; results go to --output
    if sys.stdin is None and not (args.recorded or args.live):
        raise CliError("standard input is closed: there is nothing to read commands from "
                       "(give input, or use --recorded SCRIPT)")


def _silence_stdout() -> None:
    """After the reader of stdout went away, the exit flush must not print a second error."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, AttributeError, ValueError):
        pass


def _run(args: argparse.Namespace) -> int:
    if args.live and args.recorded:
        raise CliError("expected --live or --recorded, not both")
    if args.annotate and not (args.image or args.camera):
        raise CliError("expected --image or --camera with --annotate (pictures are drawn on the photo)")
    try:
        check_one_source(args)
        options = dialogue_options(args)
    except OptionsError as exc:
        raise CliError(str(exc)) from None
    try:
        source = SceneSource(args)
    except WiringError as exc:
        raise CliError(str(exc)) from None
    try:
        return _run_with(args, source, options)
    finally:
        source.close()  # the camera is released however the session ends


def _run_with(args: argparse.Namespace, source, options) -> int:
    try:
        # the channel first: a spoken mode starts loading its recogniser in the background now, while
        # the scene is read (and a photo's detectors run) and the engine is built
        channel = make_channel(args)
    except WiringError as exc:
        raise CliError(str(exc)) from None
    try:
        scene, image = source.next()
        words = default_words()
        sim = Similarity(options.similarity_threshold, options.sentence_model or None, options.use_embeddings,
                         words=words, embeddings=options.embeddings)
        engine = DialogueEngine(scene, options, sim=sim, warm_now=False, looker=source.looker)
    except (WiringError, SimilarityError) as exc:
        channel.close()
        raise CliError(str(exc)) from None
    except BaseException:
        channel.close()
        raise
    annotate = None
    if args.annotate:
        try:
            annotate = AnnotatingChannel(channel, args.annotate)
        except WiringError as exc:
            channel.close()
            raise CliError(str(exc)) from None
        annotate.show(scene, image, source.outlines())
        source.on_scene = annotate.show
        channel = annotate
    log_path = None if args.no_log else Path(args.log) if args.log else default_log_path()
    try:
        log = SessionLog(log_path)
    except OSError as exc:
        channel.close()
        raise CliError(f"cannot write the session log {log_path}: {exc.strerror or exc}") from None
    result_file: LineWriter | None = None
    if args.output:
        try:
            result_file = LineWriter(args.output, name=f"results to {args.output}")
        except OSError as exc:
            channel.close()
            log.close()
            raise CliError(f"cannot write results to {args.output}: {exc.strerror or exc}") from None
    out = stream_writer(sys.stdout)
    if not args.quiet:
        print(f"scene: {scene.source} ({len(scene.objects)} objects, {len(scene.relations)} relations); "
              f"policy {options.policy}; log: {log_path or 'none'}", file=sys.stderr)

    def on_result(result) -> None:
        if annotate is not None and result.grounded:
            annotate.result(result.object_id)
        if result.grounded:
            out.write_line(result.readable())
        (result_file or out).write_line(json.dumps(result.to_json()))

    greeting = None if args.quiet else "What should I get? (say or type a command; 'quit' to stop)"
    # Loaded in the background from here, so that they do not slow the steps above: the greeting
    # waits for none of the sentence model, the disk embedding cache (numpy) or the WordNet tables;
    # the first command waits for what it needs.
    sim.preload()
    words.preload()
    try:
        return _sessions(source, scene, image, engine, channel, annotate, log, options, sim, on_result, greeting)
    except SimilarityError as exc:  # the model failed to load in the background
        raise CliError(str(exc)) from None
    finally:
        channel.close()
        log.close()
        if result_file is not None:
            result_file.close()


def _sessions(source, scene, image, engine, channel, annotate, log, options, sim, on_result, greeting) -> int:
    """One session over a fixed scene; with a camera, one session per command, each on a new frame."""
    if not source.live:
        Session(scene, channel, engine=engine, log=log, on_result=on_result, greeting=greeting).run()
        return 0
    while True:
        report = Session(scene, channel, engine=engine, log=log, on_result=on_result, greeting=greeting,
                         close=False).run(max_commands=1)
        if report.input_ended:
            return 0
        greeting = None
        try:
            scene, image = source.next()
        except WiringError as exc:
            print(f"assistant: {exc}", file=sys.stderr)
            return 0
        engine = DialogueEngine(scene, options, sim=sim, looker=source.looker)
        if annotate is not None:
            annotate.show(scene, image, source.outlines())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
