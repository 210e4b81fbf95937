"""The command-line options that ``assistant`` and ``assistant serve`` share, and what they build.

What the assistant looks at (scene file, photo, camera, SGB output), how it grounds (policy,
threshold, questions) and how it hears and speaks (recogniser, voice) are the same options in
both commands; :func:`add_session_arguments` adds them to a parser, :func:`dialogue_options` and
:func:`check_one_source` read them. Each command adds its own options (the CLI's session and
output, the service's network and bounds) in its own module. Bad values are :class:`OptionsError`,
one line.
"""
from __future__ import annotations

import argparse

from dialogue.options import POLICIES, DialogueOptions

from perception.vision.choice import add_detector_arguments

from assistant.argtypes import add_look_arguments, finite_float, nonneg_int, positive_float, positive_int, unit_float

__all__ = ["OptionsError", "add_session_arguments", "dialogue_options", "check_one_source", "SOURCE_OPTIONS"]

SOURCE_OPTIONS = ("scene", "image", "camera", "sgb")


class OptionsError(ValueError):
    """An option value or combination that cannot be used: one line."""


def add_session_arguments(p: argparse.ArgumentParser, *, local: bool) -> None:
    """The scene, second-look, grounding and speech options. ``local``: the options of a session
    run in this terminal as well (``--annotate``, ``--live``, ``--recorded``, ``--audio-out``, the
    live end-pointer's timings); the service has no use for them."""
    src = p.add_argument_group("what it looks at (default: the bundled demo scene)")
    src.add_argument("--scene", help="scene file (project JSON or Visual Genome)")
    src.add_argument("--image-id", help="image id in a scene file holding several images")
    src.add_argument("--image", help="a photo: objects from the detector, relations from geometry")
    src.add_argument("--camera", help="camera index (OpenCV) or a video file: a fresh frame per command")
    src.add_argument("--sgb", nargs=2, metavar=("PREDICTION", "INFO"),
                     help="Scene-Graph-Benchmark output: custom_prediction.json custom_data_info.json "
                          "(image index from --image-id, default 0)")
    src.add_argument("--sgb-box-min", type=unit_float, default=0.2, help="SGB: keep boxes scoring at least this")
    src.add_argument("--sgb-rel-min", type=unit_float, default=0.05, help="SGB: keep relations scoring at least this")
    src.add_argument("--sgb-top-k", type=nonneg_int, default=30, help="SGB: at most this many relations")
    src.add_argument("--score-min", type=unit_float, default=0.3, help="detector score threshold (default 0.3)")
    src.add_argument("--class-score-min", action="append", default=[], metavar="CLASS=SCORE",
                     help="per-class detector threshold, e.g. 'dining table=0.2' (repeatable)")
    add_detector_arguments(src)
    if local:
        src.add_argument("--annotate", help="folder for pictures: each question's options numbered, each result highlighted")
    src.add_argument("--frames", type=int, default=3,
                     help="--camera: detections voted over this many consecutive frames per command (default 3)")
    add_look_arguments(p)
    g = p.add_argument_group("grounding")
    g.add_argument("--policy", default="default", choices=POLICIES, help="grounding and asking policy")
    g.add_argument("--threshold", type=finite_float, default=0.8, help="Sentence-BERT cosine for a match (default 0.8)")
    g.add_argument("--max-questions", type=positive_int, default=5, help="questions per command before giving up")
    g.add_argument("--sentence-model", default="", help="sentence-transformers model directory (default: packaged MiniLM)")
    g.add_argument("--lexical", action="store_true", help="match by the lexicon only, without sentence embeddings")
    g.add_argument("--embeddings", default="fast", choices=("fast", "reference"),
                   help="sentence embeddings: fast (the model in numpy, no torch; default) or reference "
                        "(sentence-transformers, the same cosines within 1e-4, seconds more at start)")
    io = p.add_argument_group("hearing and speaking" + (" (default: text over stdin/stdout)" if local else ""))
    if local:
        io.add_argument("--live", action="store_true", help="microphone in, questions spoken; falls back to text")
        io.add_argument("--recorded", metavar="SCRIPT", help="a session script: a folder of WAVs or a JSON/YAML list "
                        "(the command, then each reply)")
        io.add_argument("--audio-out", help="folder for spoken prompts (WAV) and the transcript in recorded mode")
    io.add_argument("--asr", default="whisper", help="recogniser: whisper (default), pocketsphinx, vosk")
    io.add_argument("--reply-asr", help="recogniser for answers (default: the same)")
    io.add_argument("--asr-model", help="model directory for the recogniser, or 'base' for Whisper base "
                    "(set up with ASSISTANT_ASR_MODELS=base scripts/setup.sh; default: Whisper tiny.en)")
    io.add_argument("--vosk-model", help="Vosk model directory (or $ASSISTANT_VOSK_MODEL)")
    if local:
        io.add_argument("--silence-s", type=positive_float, default=0.6, help="live: silence that ends an utterance")
        io.add_argument("--no-speech-timeout-s", type=positive_float, default=8.0,
                        help="live: re-ask after this long with no speech")
    io.add_argument("--tts-voice", help="espeak-ng voice for prompts (e.g. en-us, en-gb)")
    io.add_argument("--tts-rate", type=positive_int, help="speaking rate, words per minute")
    io.add_argument("--no-repair", action="store_true", help="do not map misheard words to scene words")


def check_one_source(args: argparse.Namespace) -> None:
    """At most one of --scene, --image, --camera, --sgb."""
    chosen = [x for x in SOURCE_OPTIONS if getattr(args, x, None) is not None]
    if len(chosen) > 1:
        raise OptionsError(f"expected one of --scene, --image, --camera, --sgb, got {', '.join('--' + c for c in chosen)}")


def dialogue_options(args: argparse.Namespace):
    """The :class:`~dialogue.options.DialogueOptions` the grounding options say."""
    try:
        return DialogueOptions(policy=args.policy, similarity_threshold=args.threshold, max_questions=args.max_questions,
                               sentence_model=args.sentence_model, use_embeddings=not args.lexical,
                               embeddings=args.embeddings)
    except ValueError as exc:
        raise OptionsError(str(exc)) from None
