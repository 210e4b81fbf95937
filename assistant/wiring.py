"""Wiring: where scenes come from (scene file, photo, camera) and which channel the dialogue
talks through (text, live voice, recorded audio), plus annotated pictures."""
from __future__ import annotations

import sys
import threading
from dataclasses import replace
from pathlib import Path
from typing import Any

from dialogue.channel import Channel, Expectation, Prompt, Utterance
from perception.loaders import SceneError, load_scene, parse_image_id
from perception.scene import SceneGraph

from assistant.argtypes import look_options
from assistant.channels import TextChannel
from assistant.paths import demo_scene_path

__all__ = ["WiringError", "SceneSource", "AnnotatingChannel", "make_channel", "speech_options"]


class WiringError(Exception):
    """A start-up problem, one line."""


class SceneSource:
    """A scene file or a photo gives one scene; a camera (or video file) a fresh one per command,
    voted over ``--frames`` consecutive frames. For photos and cameras :attr:`looker` is the
    second look of the latest frame (None for scene files or ``--second-look off``);
    :attr:`on_scene` (scene, image) hears of every scene it adds to."""

    def __init__(self, args: Any) -> None:
        self.args = args
        self.camera = None
        self.image = None
        self.looker = None
        self.evidence = None  # the latest frame's FrameEvidence (its detections say which detector found what)
        self.on_scene = None
        self.live = args.camera is not None
        frames = getattr(args, "frames", 1)
        if not isinstance(frames, int) or frames < 1:
            raise WiringError(f"--frames: expected at least 1, got {frames}")
        try:
            pixels = args.image is not None or self.live  # a scene file has no use for them (nor for cv2's import)
            self.look = look_options(args) if pixels and hasattr(args, "second_look") else None
            if self.look is not None and (self.look.classifier or self.look.verify):  # a missing model is a start-up line, not a fault later
                # heavy (torch): only when the classifier is asked for
                from perception.vision.classifier import ClassifierError, imagenet_wnids, locate_classifier_weights

                try:
                    locate_classifier_weights()
                    imagenet_wnids()
                except ClassifierError as exc:
                    if self.look.classifier:  # asked for by name: an error
                        raise
                    print(f"assistant: weak peaks go unconfirmed ({exc})", file=sys.stderr)
                    self.look = replace(self.look, verify=False)
        except ValueError as exc:
            raise WiringError(str(exc)) from None
        except RuntimeError as exc:  # ClassifierError
            raise WiringError(str(exc)) from None
        if self.live:
            from perception.vision.camera import CameraError, ImageError, open_camera  # heavy (cv2): cameras only

            try:
                self.camera = open_camera(args.camera)
            except (CameraError, ImageError) as exc:
                raise WiringError(str(exc)) from None

    def close(self) -> None:
        if self.camera is not None:
            self.camera.close()
            self.camera = None

    def next(self) -> tuple[SceneGraph, Any]:
        args = self.args
        if args.image is not None or self.camera is not None:
            return self._from_pixels()
        if getattr(args, "sgb", None):
            from perception.importers import SGBImportError, load_sgb  # heavy (numpy, cv2): SGB files only

            try:
                image_id = parse_image_id(args.image_id)
            except SceneError as exc:
                raise WiringError(str(exc)) from None
            try:
                return load_sgb(args.sgb[0], args.sgb[1], image_id if image_id is not None else 0,
                                box_score_min=args.sgb_box_min, rel_score_min=args.sgb_rel_min,
                                top_k_rels=args.sgb_top_k), None
            except SGBImportError as exc:
                raise WiringError(str(exc)) from None
        try:
            image_id = parse_image_id(args.image_id)
            return load_scene(args.scene if args.scene is not None else demo_scene_path(), image_id), None
        except SceneError as exc:
            raise WiringError(str(exc)) from None

    def _from_pixels(self) -> tuple[SceneGraph, Any]:
        # heavy (numpy, cv2, torch): photos and cameras only
        from perception.vision.camera import CameraError, ImageError, read_image
        from perception.vision.classifier import ClassifierError
        from perception.vision.detector import DetectorError
        from perception.vision.second_look import FrameEvidence, LookOptions, SecondLook

        try:
            detector = self._detector
        except AttributeError:
            detector = None
        try:
            if detector is None:
                from perception.vision.fusion import detector_from_args

                detector = self._detector = detector_from_args(self.args)
            if self.camera is not None:
                frames = self.camera.read_frames(getattr(self.args, "frames", 1))
                source, image_id = f"camera {self.args.camera}", None
            else:
                frames = [read_image(self.args.image)]
                source, image_id = str(self.args.image), Path(self.args.image).stem
            evidence = self.evidence = FrameEvidence(frames, detector, options=self.look or LookOptions(enabled=False))
            if not getattr(self, "_said_detector", False):  # once, and only after a frame was read (errors stay one line)
                from perception.vision.fusion import detector_summary

                self._said_detector = True
                line = detector_summary(detector, getattr(self.args, "detector", None))
                if "alone" in line:
                    print(f"assistant: {line}", file=sys.stderr)
            scene = replace(evidence.scene(), source=source, image_id=image_id)
            image = evidence.image
            self.looker = None
            if self.look is not None:
                self.looker = SecondLook(evidence, scene, on_scene=lambda s: self._changed(s, image))
            return scene, image
        except (CameraError, ImageError, DetectorError, ClassifierError, ValueError) as exc:
            raise WiringError(str(exc).splitlines()[0]) from None

    def _changed(self, scene: SceneGraph, image) -> None:
        if self.on_scene is not None:
            self.on_scene(scene, image, self.outlines())

    def outlines(self) -> dict | None:
        """{object id: mask contours} of the latest scene's objects (``--yolo-model yolo11n-seg``),
        from the detections behind it (with what the second look added); None without masks."""
        dets = self.looker.detections if self.looker is not None else \
            (self.evidence.detections if self.evidence is not None else [])
        if not any(getattr(d, "mask", None) is not None for d in dets):
            return None
        from perception.vision.annotate import outlines_by_object  # heavy (cv2): photos and cameras only

        return outlines_by_object(dets)


class AnnotatingChannel:
    """Passes everything through and writes a PNG for every question (options numbered as
    named) and for every result (the grounded box highlighted); objects with a seg mask are
    outlined (:meth:`show` is given the outlines)."""

    def __init__(self, inner: Channel, out_dir: str | Path) -> None:
        self.inner = inner
        self.out_dir = Path(out_dir)
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise WiringError(f"cannot write pictures to {self.out_dir}: {exc.strerror or exc}") from None
        self.broken = False
        self.scene: SceneGraph | None = None
        self.image = None
        self.outlines: dict | None = None
        self.count = 0
        self.written: list[Path] = []

    def show(self, scene: SceneGraph, image, outlines: dict | None = None) -> None:
        """The scene and picture to draw on, with ``outlines`` ({object id: mask contours}) when there are masks."""
        self.scene, self.image, self.outlines = scene, image, outlines

    def hear(self, expect: Expectation) -> Utterance | None:
        return self.inner.hear(expect)

    def say(self, prompt: Prompt) -> None:
        if self.image is not None and self.scene is not None and prompt.option_ids and not self.broken:
            from perception.vision.annotate import draw_options  # heavy (cv2): with --annotate only

            self.count += 1
            if prompt.option_groups:  # every member of a group option carries that option's number
                ids = [m for g in prompt.option_groups for m in g]
                numbers = [k + 1 for k, g in enumerate(prompt.option_groups) for _ in g]
                picture = draw_options(self.image, self.scene, ids, numbers=numbers, outlines=self.outlines)
            else:
                picture = draw_options(self.image, self.scene, list(prompt.option_ids), outlines=self.outlines)
            self._write(f"question_{self.count:03d}.png", picture)
        self.inner.say(prompt)

    def result(self, object_id) -> None:
        if self.image is None or self.scene is None or self.broken:
            return
        from perception.vision.annotate import draw_result  # heavy (cv2): with --annotate only

        self.count += 1
        self._write(f"result_{self.count:03d}.png", draw_result(self.image, self.scene, object_id, outlines=self.outlines))

    def _write(self, name: str, picture) -> None:
        from perception.vision.annotate import AnnotateError, write_png  # heavy (cv2): with --annotate only

        try:
            self.written.append(write_png(self.out_dir / name, picture))
        except AnnotateError as exc:  # a full disk must not end the session: say so once, stop drawing
            self.broken = True
            print(f"assistant: no more pictures: {exc}", file=sys.stderr)

    def close(self) -> None:
        self.inner.close()


def speech_options(args: Any):
    from audio import RecogniserError, SpeechOptions  # heavy (numpy): speech modes only; text mode never imports audio

    # the live end-pointer's timings are options of a terminal session only (not of ``assistant serve``)
    live = {k: getattr(args, k) for k in ("silence_s", "no_speech_timeout_s") if getattr(args, k, None) is not None}
    model_path = args.asr_model
    if model_path == "base" and args.asr == "whisper":  # Whisper base, set up on request (audio/whisper_base.py)
        from audio.whisper_base import locate_whisper_base

        try:
            model_path = str(locate_whisper_base())
        except RecogniserError as exc:
            raise WiringError(str(exc)) from None
    try:
        return SpeechOptions(backend=args.asr, reply_backend=args.reply_asr, model_path=model_path,
                             vosk_model=args.vosk_model, voice=args.tts_voice, rate_wpm=args.tts_rate,
                             repair=not args.no_repair, **live)
    except ValueError as exc:
        raise WiringError(str(exc)) from None


def preload_recognisers(args: Any) -> threading.Thread | None:
    """In a spoken mode, start loading the recognisers' models in a background thread at once, as
    the arguments name them, before the rest of start-up imports and builds anything: importing
    the audio wing and faster-whisper and reading the model take most of a second, and the model
    file's reading leaves the interpreter to the main thread meanwhile. :func:`make_channel` later
    gets the same models from the per-process cache (or waits for them); any problem is left for
    it to say in one line. None in text mode."""
    if not (getattr(args, "recorded", None) or getattr(args, "live", False)):
        return None

    def load() -> None:
        try:
            from audio import make_recognisers  # heavy (numpy, faster-whisper): in this thread

            for rec in dict.fromkeys(make_recognisers(speech_options(args))):
                load_model = getattr(rec, "load", None)
                if load_model is not None:
                    load_model()
        except Exception:  # noqa: BLE001 - make_channel raises it again, as one line
            pass

    thread = threading.Thread(target=load, name="recogniser-preload", daemon=True)
    thread.start()
    return thread


def make_channel(args: Any) -> Channel:
    if args.recorded:  # heavy (numpy, and recognisers): speech modes only
        from audio import RecogniserError, RecordedChannel, ScriptError, make_recognisers

        opts = speech_options(args)
        out_dir = Path(args.audio_out) if args.audio_out else Path(args.recorded).with_suffix("").parent / "recorded-out"
        try:
            recognisers = make_recognisers(opts)
            from audio.warm import warm_in_background

            warm_in_background(recognisers)
            return RecordedChannel(args.recorded, options=opts, out_dir=out_dir, recognisers=recognisers)
        except (RecogniserError, ScriptError) as exc:
            raise WiringError(str(exc)) from None
        except OSError as exc:
            raise WiringError(f"cannot write to {out_dir}: {exc.strerror or exc}") from None
    if args.live:
        from audio import open_live_channel  # heavy (numpy): speech modes only

        channel = open_live_channel(speech_options(args), TextChannel(), out=sys.stderr)
        if getattr(channel, "recognisers", None) is not None:
            from audio.warm import warm_in_background

            warm_in_background(channel.recognisers)
        return channel
    return TextChannel()
