"""The shared side of ``assistant serve``: one set of models, the current frame and scene graph,
and the sessions that talk about it.

Models are shared by every session (one :class:`~dialogue.grounding.similarity.Similarity`, one pair of
recognisers, one detector); each session has its own :class:`~dialogue.engine.DialogueEngine`
over the view (frame + scene graph) that was current when its command began. Every method here is
blocking and thread-safe: the web layer runs them in worker threads, off the event loop.

Shared heavy work is bounded: frames are read and detected by at most ``frame_workers`` (1 or 2)
with ``WAITING`` more in line, speech is recognised by one decoder with ``WAITING`` in line, and
anything beyond is refused at once with one line (``busy: ...``). Every frame from outside passes
one gate (:func:`perception.vision.camera.decode_gated`): JPEG or PNG by magic bytes, the header's
size checked against ``Limits.max_frame_pixels`` before decoding.
"""
from __future__ import annotations

import os
import secrets
import tempfile
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import cv2

from dialogue.channel import Expectation, Utterance
from dialogue.engine import DialogueEngine
from dialogue.options import DialogueOptions
from dialogue.session import SessionLog
from dialogue.grounding.similarity import Similarity
from perception.language.words import default_words
from perception.scene import ObjectId, SceneGraph

from assistant.protocol import Limits, ProtocolError
from assistant.workers import BoundedWork, Busy, LogKeep, prune_logs

__all__ = ["View", "ServeSession", "Service", "ServiceError", "WAITING"]

WAITING = 4   # frames (or utterances) waiting for a worker before more are refused


class ServiceError(Exception):
    """Something a client asked for that cannot be done; one line, sent back as ``error``."""


@dataclass(frozen=True)
class View:
    """What the assistant sees: a frame (BGR, or None for a scene file) and its scene graph."""

    version: int
    scene: SceneGraph
    image: Any = None
    evidence: Any = None  # the frame's FrameEvidence: each session's second look starts from it (None: no look)


@dataclass
class ServeSession:
    """One WebSocket session: its engine, the view it grounds in, what it asked last, its log."""

    id: str
    view: View
    engine: DialogueEngine
    log: SessionLog
    expect: Expectation
    prompt_audio: bool = False
    option_ids: tuple = ()
    option_numbers: tuple = ()
    grounded_id: ObjectId | None = None
    started: float = field(default_factory=time.monotonic)


class Service:
    """Models, the current view and the session registry.

    ``source`` is a :class:`assistant.wiring.SceneSource` (scene file, photo, camera);
    ``log_dir`` None keeps no session logs."""

    def __init__(self, source, options: DialogueOptions, speech, limits: Limits, *, log_dir: Path | None = None,
                 detector_options=None, max_sessions: int = 64, log_keep: LogKeep = LogKeep(),
                 frame_workers: int | None = None) -> None:
        self.source = source
        self.options = options
        self.speech = speech
        self.limits = limits
        self.log_dir = log_dir
        self.detector_options = detector_options
        self.max_sessions = max_sessions
        self.started = time.monotonic()
        self.sessions: dict[str, ServeSession] = {}
        self.last_active: str | None = None
        self._lock = threading.Lock()
        self._opening = 0  # sessions being opened (their slot is taken)
        self.log_keep = log_keep
        self._detect_lock = threading.Lock()
        workers = frame_workers or (2 if (os.cpu_count() or 1) > 2 else 1)
        self.frame_work = BoundedWork(workers, WAITING, "frames")
        self.speech_work = BoundedWork(1, WAITING, "speech recognition")
        self.prune_logs()
        self._detector = None
        self.recognisers = None
        self.recogniser_error: str | None = None
        scene, image = source.next()
        if image is not None and getattr(source, "live", False):
            from perception.vision.camera import ImageError, check_pixels

            try:
                check_pixels(image.shape[1], image.shape[0], limits.max_frame_pixels, "camera frame")
            except ImageError as exc:
                raise ServiceError(f"camera: {exc}") from None
        self._view = View(1, scene, image, self._source_evidence())
        self.words = default_words()   # the parser's and the matcher's words (WordNet read in _warm)
        self.sim = Similarity(options.similarity_threshold, options.sentence_model or None, options.use_embeddings,
                              words=self.words, embeddings=options.embeddings)
        self.sentence_ready = threading.Event()
        threading.Thread(target=self._warm, args=(scene,), name="serve-warm", daemon=True).start()
        try:
            from audio import RecogniserError, make_recognisers

            self.recognisers = make_recognisers(speech)
            from audio.warm import warm_in_background

            warm_in_background(self.recognisers)  # the first audio message pays no model load
        except RecogniserError as exc:  # text still works; audio messages get this line
            self.recogniser_error = str(exc)

    def _warm(self, scene: SceneGraph) -> None:
        """Load the sentence model and the WordNet tables and embed the first scene's labels in the background."""
        try:
            self.words.wordnet    # read here, in the background
            DialogueEngine(scene, self.options, sim=self.sim, warm_now=True)
        except Exception:  # noqa: BLE001 - the first command raises it again, in its session
            pass
        self.sentence_ready.set()

    # --- the view ------------------------------------------------------------------------------------
    @property
    def view(self) -> View:
        return self._view

    def _set_view(self, scene: SceneGraph, image, evidence=None) -> View:
        with self._lock:
            self._view = View(self._view.version + 1, scene, image, evidence)
            return self._view

    def _source_evidence(self):
        """The source's latest frame evidence when it has a second look (photo, camera), else None."""
        return getattr(self.source, "evidence", None) if getattr(self.source, "look", None) is not None else None

    def _look_options(self):
        """The second look for client frames: the source's, else the default (None with --second-look off)."""
        args = getattr(self.source, "args", None)
        if args is not None and getattr(args, "second_look", "on") == "off":
            return None
        if getattr(self.source, "look", None) is not None:
            return self.source.look
        from perception.vision.classifier import ClassifierError, locate_classifier_weights
        from perception.vision.second_look import LookOptions

        try:
            locate_classifier_weights()
            return LookOptions()
        except ClassifierError:  # weak peaks go unconfirmed, as in the CLI
            return LookOptions(verify=False)

    def _engine(self, view: View) -> DialogueEngine:
        """A session's engine over ``view``, with its own second look of the view's frame."""
        looker = None
        if view.evidence is not None:
            from perception.vision.second_look import SecondLook

            looker = _Locked(SecondLook(view.evidence, view.scene), self._detect_lock)
        return DialogueEngine(view.scene, self.options, sim=self.sim, warm_now=False, looker=looker)

    def _follow_looks(self, sess: ServeSession) -> None:
        """What a session's second look adds joins that session's view (same version), so that its
        questions, boxes and pictures name the added objects."""
        looker = getattr(sess.engine, "looker", None)
        if isinstance(looker, _Locked):
            looker.inner.on_scene = lambda scene: setattr(sess, "view", replace(sess.view, scene=scene))

    def refresh(self) -> View:
        """With a camera, a fresh frame per command (as in the CLI); otherwise the current view."""
        if not getattr(self.source, "live", False):
            return self._view
        from assistant.wiring import WiringError

        with self._detect_lock:
            try:
                scene, image = self.source.next()
            except WiringError as exc:
                raise ServiceError(f"camera: {exc}") from None
        return self._set_view(scene, image, self._source_evidence())

    def detector(self):
        if self._detector is None:
            from perception.vision.detector import DetectorOptions
            from perception.vision.fusion import make_detector

            args = getattr(self.source, "args", None)
            self._detector = make_detector(getattr(args, "detector", None), self.detector_options or DetectorOptions(),
                                           getattr(args, "yolo_model", None) or "yolo11n")
        return self._detector

    def set_frame(self, data: bytes, source: str = "client frame") -> View:
        """JPEG/PNG bytes through the image gate, decoded, detected (with the frame's second look)
        and made into the current view."""
        from perception.vision.camera import ImageError, decode_gated
        from perception.vision.detector import DetectorError
        from perception.vision.second_look import FrameEvidence, LookOptions

        look = self._look_options()
        try:
            self.limits.check_bytes("frame", len(data))
            with self.frame_work.slot():
                image = decode_gated(data, self.limits.max_frame_pixels)
                with self._detect_lock:
                    evidence = FrameEvidence([image], self.detector(), options=look or LookOptions(enabled=False),
                                             words=self.words)
        except (ProtocolError, ImageError, Busy) as exc:
            raise ServiceError(str(exc)) from None
        except DetectorError as exc:
            raise ServiceError(str(exc).splitlines()[0]) from None
        scene = evidence.scene(source=source, image_id=f"frame-{self._view.version + 1}")
        return self._set_view(scene, image, evidence if look is not None else None)

    # --- sessions ------------------------------------------------------------------------------------
    def open_session(self, prompt_audio: bool = False) -> ServeSession:
        with self._lock:  # the slot is reserved here, so that sessions opened at once cannot pass the limit
            if len(self.sessions) + self._opening >= self.max_sessions:
                raise ServiceError(f"too many sessions: expected at most {self.max_sessions} at once")
            self._opening += 1
        try:
            sess = self._new_session(prompt_audio)
            with self._lock:
                self.sessions[sess.id] = sess
        finally:
            with self._lock:
                self._opening -= 1
        self.prune_logs()
        return sess

    def prune_logs(self) -> int:
        """Session logs beyond ``log_keep`` deleted (never a live session's); how many."""
        if self.log_dir is None:
            return 0
        with self._lock:
            live = frozenset(s.log.path for s in self.sessions.values() if s.log.path is not None)
        return prune_logs(self.log_dir, self.log_keep, live)

    def _new_session(self, prompt_audio: bool) -> ServeSession:
        sid = secrets.token_hex(4)
        path = self.log_dir / f"serve-{time.strftime('%Y%m%d-%H%M%S')}-{sid}.jsonl" if self.log_dir else None
        try:
            log = SessionLog(path)
        except OSError as exc:
            raise ServiceError(f"cannot write the session log {path}: {exc.strerror or exc}") from None
        view = self._view
        engine = self._engine(view)
        sess = ServeSession(sid, view, engine, log, engine.expect_command(), prompt_audio=prompt_audio)
        self._follow_looks(sess)
        log.write("session", {"policy": self.options.policy, "scene": view.scene.source, "session": sid,
                              "image_id": view.scene.image_id, "objects": len(view.scene.objects),
                              "settings": self.options.as_dict(), "service": True})
        return sess

    def renew_engine(self, sess: ServeSession) -> None:
        """Before a command: ground in the newest view (a new engine when the view changed)."""
        view = self.refresh() if getattr(self.source, "live", False) else self._view
        if view.version != sess.view.version:
            sess.view = view
            sess.engine = self._engine(view)
            self._follow_looks(sess)
            sess.expect = sess.engine.expect_command()
            sess.option_ids, sess.option_numbers, sess.grounded_id = (), (), None
            sess.log.write("scene", {"version": view.version, "scene": view.scene.source,
                                     "objects": len(view.scene.objects)})

    def close_session(self, sess: ServeSession) -> None:
        with self._lock:
            self.sessions.pop(sess.id, None)
            if self.last_active == sess.id:
                self.last_active = None
        sess.log.close()

    # --- speech --------------------------------------------------------------------------------------
    def recognise(self, wav: bytes, expect: Expectation) -> Utterance:
        """WAV bytes -> an utterance, with the same recognisers, biasing and repair as ``--live``."""
        from audio import AudioError, RecogniserError, load_wav
        from audio.channels import transcript_utterance

        if self.recognisers is None:
            raise ServiceError(f"no recogniser: {self.recogniser_error}")
        try:
            self.limits.check_bytes("audio", len(wav))
        except ProtocolError as exc:
            raise ServiceError(str(exc)) from None
        with tempfile.TemporaryDirectory(prefix="assistant-serve-") as tmp:
            path = Path(tmp) / "utterance.wav"
            path.write_bytes(wav)
            try:
                samples = load_wav(path)
            except AudioError as exc:
                raise ServiceError(str(exc).replace(f": {path}", "")) from None
        rec = self.recognisers[1] if expect.kind == "reply" else self.recognisers[0]
        try:
            with self.speech_work.slot():   # one decoder at a time; text sessions never wait for it
                tr = rec.transcribe(samples, expect)
        except (RecogniserError, Busy) as exc:
            raise ServiceError(str(exc)) from None
        return transcript_utterance(tr, expect, self.speech.repair, None)

    def speak(self, text: str) -> bytes | None:
        """A prompt as WAV bytes (espeak-ng), or None when it cannot be synthesised."""
        from audio import TTSError, synthesise

        with tempfile.TemporaryDirectory(prefix="assistant-tts-") as tmp:
            try:
                path = synthesise(text, Path(tmp) / "prompt.wav", voice=self.speech.voice or "en-us",
                                  rate_wpm=self.speech.rate_wpm or 160)
            except TTSError:
                return None
            return path.read_bytes()

    # --- pictures and status ---------------------------------------------------------------------------
    def session_for_picture(self, sid: str | None) -> tuple[View, ServeSession | None]:
        if sid:
            sess = self.sessions.get(sid)
            if sess is None:
                raise ServiceError("no session with that id (a session's id is in its own ready message)")
            return sess.view, sess
        sess = self.sessions.get(self.last_active) if self.last_active else None
        view = self._view
        if sess is not None and sess.view.version == view.version:
            return sess.view, sess  # with what its second look added
        return view, None

    def frame_png(self, sid: str | None = None) -> bytes:
        """The frame annotated: every detection, the open question's numbered options, or the
        grounded box highlighted (a plain canvas of the image size for a scene file)."""
        from assistant.pictures import annotated_frame

        view, sess = self.session_for_picture(sid)
        picture = annotated_frame(view.scene, view.image, sess.option_ids if sess else (),
                                  sess.option_numbers if sess else (), sess.grounded_id if sess else None,
                                  outlines=self._outlines(view, sess))
        ok, buf = cv2.imencode(".png", picture)
        if not ok:
            raise ServiceError("cannot encode the frame as PNG")
        return buf.tobytes()

    @staticmethod
    def _outlines(view: View, sess: ServeSession | None) -> dict | None:
        """Mask outlines of the picture's objects (YOLO11n-seg), from the detections behind its scene."""
        looker = getattr(sess.engine, "looker", None) if sess is not None else None
        dets = looker.inner.detections if isinstance(looker, _Locked) else \
            (view.evidence.detections if view.evidence is not None else [])
        if not any(getattr(d, "mask", None) is not None for d in dets):
            return None
        from perception.vision.annotate import outlines_by_object

        return outlines_by_object(dets)

    def health(self) -> dict:
        models: dict = {"sentence": "lexicon only" if not self.options.use_embeddings else
                        ("loaded" if self.sentence_ready.is_set() else "loading")}
        if self.recognisers is None:
            models["recogniser"] = f"unavailable: {self.recogniser_error}"
        else:
            models["recogniser"] = self.speech.backend + ("" if self.speech.replies_with == self.speech.backend
                                                          else f" + {self.speech.replies_with} for replies")
        models["detector"] = "loaded" if self._detector is not None else "not loaded (loads with the first frame)"
        view = self._view
        return {"ok": True, "v": 1, "uptime_s": round(time.monotonic() - self.started, 1),
                "sessions": len(self.sessions), "models": models, "pid": os.getpid(),
                "scene": {"version": view.version, "source": view.scene.source, "objects": len(view.scene.objects),
                          "frame": view.image is not None}}


class _Locked:
    """A session's second look run under the service's detector lock (OpenCV nets are not thread-safe)."""

    def __init__(self, inner, lock) -> None:
        self.inner, self.lock = inner, lock

    def look_again(self, graph, scene=None):
        with self.lock:
            return self.inner.look_again(graph, scene)
