"""The paper's experiment as a harness (``assistant eval``, :mod:`assistant.eval_cmd`, runs it).

Every case runs through the same dialogue engine and channel interface as text mode, answered by
a :class:`~assistant.simuser.SimulatedUser`; several policies run side by side. Success: the
grounded box has IoU >= 0.5 with the target's (or, for a null target, the assistant says it
cannot find it). Questions: the prompts that asked something.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

from dialogue.channel import Channel
from dialogue.engine import DialogueEngine
from dialogue.grounding.similarity import Similarity
from dialogue.options import DialogueOptions
from dialogue.session import Session
from perception.loaders import load_scene
from perception.scene import BoxXYWH, SceneGraph, iou

from assistant.channels import ScriptedChannel
from assistant.simuser import SimulatedUser
from assistant.suite import CATEGORIES, Case

__all__ = ["CaseResult", "Evaluation", "evaluate", "run_case"]


@dataclass(frozen=True)
class CaseResult:
    case_id: str
    policy: str
    category: str
    command: str
    status: str                      # grounded / not_found / ... / skipped
    success: bool
    questions: int
    grounded_box: BoxXYWH | None = None
    target_box: BoxXYWH | None = None
    iou: float | None = None
    failure: str = ""                # not detected / grounded wrongly / gave up / asked too much / ...
    transcript: tuple[tuple[str, str], ...] = ()
    detection: dict = field(default_factory=dict)
    skipped_reason: str = ""

    def to_json(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass
class Evaluation:
    results: list[CaseResult]
    policies: list[str]
    settings: dict

    def rows(self, policy: str) -> list[CaseResult]:
        return [r for r in self.results if r.policy == policy and r.status != "skipped"]

    def summary(self, policy: str) -> dict:
        rows = self.rows(policy)
        out = {"policy": policy, "cases": len(rows), "success_rate": _rate(rows), "mean_questions": _mean_q(rows),
               "by_category": {}, "histogram": _histogram(rows), "failures": {}}
        for cat in CATEGORIES:
            sub = [r for r in rows if r.category == cat]
            if sub:
                out["by_category"][cat] = {"cases": len(sub), "success_rate": _rate(sub), "mean_questions": _mean_q(sub)}
        for r in rows:
            if not r.success:
                out["failures"][r.failure] = out["failures"].get(r.failure, 0) + 1
        images = [r for r in rows if r.detection]
        if images:  # the paper's batch split: grounding given what the detector found
            seen = [r for r in images if r.detection.get("target_detected") is True]
            absent = [r for r in images if r.detection.get("target_detected") is None]
            out["image_cases"] = {"cases": len(images), "success_rate": _rate(images),
                                  "target_detected": len(seen), "success_rate_when_detected": _rate(seen),
                                  "mean_questions_when_detected": _mean_q(seen),
                                  "no_target": len(absent), "success_rate_no_target": _rate(absent)}
        return out

    def skipped(self) -> list[CaseResult]:
        return [r for r in self.results if r.status == "skipped" and r.policy == self.policies[0]]


def _rate(rows: list[CaseResult]) -> float:
    return round(sum(r.success for r in rows) / len(rows), 4) if rows else 0.0


def _mean_q(rows: list[CaseResult]) -> float:
    return round(sum(r.questions for r in rows) / len(rows), 3) if rows else 0.0


def _histogram(rows: list[CaseResult]) -> dict[str, int]:
    h = {"0": 0, "1": 0, "2": 0, "3+": 0}
    for r in rows:
        h[str(r.questions) if r.questions < 3 else "3+"] += 1
    return h


class _Scenes:
    """Scene graphs per source, built once (photos go through the detector once per image; their
    :class:`~perception.vision.second_look.FrameEvidence` is kept for the second look of every case)."""

    def __init__(self, detector=None, look=None) -> None:
        self._cache: dict[tuple[str, str], SceneGraph | str] = {}
        self.evidence: dict[tuple[str, str], object] = {}
        self.detector = detector
        self.look = look

    def looker(self, case: Case, scene: SceneGraph, on_scene: Callable[[SceneGraph], None]):
        """A fresh second look for one case (each case starts from the photo's first scene)."""
        ev = self.evidence.get((str(case.source), str(case.image_id)))
        if ev is None:
            return None
        from perception.vision.second_look import SecondLook  # heavy (numpy, cv2): photo cases only

        return SecondLook(ev, scene, on_scene=on_scene)

    def get(self, case: Case) -> SceneGraph | str:
        key = (str(case.source), str(case.image_id))
        if key not in self._cache:
            self._cache[key] = self._build(case)
        return self._cache[key]

    def _build(self, case: Case) -> SceneGraph | str:
        if not case.source.exists():
            return f"missing {case.kind} file {case.source}"
        try:
            if case.image is not None:
                from perception.vision.camera import read_image  # heavy (numpy, cv2, torch): photo cases only
                from perception.vision.image_graph import default_detector, scene_from_image
                from perception.vision.second_look import FrameEvidence

                if self.look is None:
                    return scene_from_image(str(case.image), self.detector)
                ev = FrameEvidence([read_image(case.image)], self.detector or default_detector(), options=self.look)
                self.evidence[(str(case.source), str(case.image_id))] = ev
                return replace(ev.scene(), source=str(case.image), image_id=case.image.stem)
            return load_scene(case.source, case.image_id)
        except Exception as exc:  # one line per unusable scene, the run goes on
            return f"cannot build the scene: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"


def run_case(case: Case, scene: SceneGraph, options: DialogueOptions, sim, seed: int = 0,
             channel_factory: Callable[..., Channel] | None = None,
             looker_factory: Callable | None = None) -> CaseResult:
    """One case under one policy. ``channel_factory(scripted, seed=seed)`` wraps the simulated
    user's channel (``--spoken``: the seed picks the voice, so a case is heard the same under every policy)."""
    if case.image is None and case.target is not None and not scene.has(case.target):
        return _skip(case, options.policy, f"target {case.target!r} is not in the scene")
    target_box = case.target_box if case.image is not None else (
        scene.object(case.target).box_xywh if case.target is not None else None)
    user = SimulatedUser(scene, target_box, seed=seed)

    def on_scene(new: SceneGraph) -> None:  # the user sees what the second look added
        user.scene = new

    looker = looker_factory(case, scene, on_scene) if looker_factory else None
    scripted = ScriptedChannel([case.command], replier=user)
    channel = channel_factory(scripted, seed=seed) if channel_factory else scripted
    engine = DialogueEngine(scene, options, sim=sim, looker=looker)
    report = Session(scene, channel, engine=engine).run(max_commands=1)
    scene = engine.scene
    result = report.results[0] if report.results else None
    transcript = tuple(("user" if e.kind == "heard" else "assistant", str(e.data.get("text", "")))
                       for e in report.events if e.kind in ("heard", "said"))
    status = result.status if result else "no_result"
    questions = result.questions if result else 0
    box = result.box_xywh if result and result.grounded else None
    overlap = iou(box, target_box) if box and target_box else None
    if target_box is None:
        success = status == "not_found"
    else:
        success = overlap is not None and overlap >= 0.5
    detection = {}
    if case.image is not None:
        best = max((iou(o.box_xywh, target_box) for o in scene.objects), default=0.0) if target_box else None
        detection = {"objects": len(scene.objects), "relations": len(scene.relations),
                     "target_best_iou": None if best is None else round(best, 3),
                     "target_detected": None if best is None else best >= 0.5,
                     "detections": [[o.name, round(o.score or 0, 2), [round(v) for v in o.box_xywh]] for o in scene.objects]}
    failure = "" if success else _failure(status, target_box, box, detection)
    return CaseResult(case.id, options.policy, case.category, case.command, status, success, questions,
                      box, target_box, None if overlap is None else round(overlap, 3), failure, transcript, detection)


def _failure(status: str, target_box, box, detection: dict) -> str:
    if status == "error":
        return "error (see the transcript)"
    if detection.get("target_detected") is False:
        return "not detected"
    if target_box is None:
        return "grounded something that is not there" if box is not None else "never said it is not there"
    if box is not None:
        return "grounded wrongly"
    if status in ("too_many_questions", "not_understood"):
        return "asked too much"
    return "gave up"


def _skip(case: Case, policy: str, reason: str) -> CaseResult:
    return CaseResult(case.id, policy, case.category, case.command, "skipped", False, 0, skipped_reason=reason)


def evaluate(cases: list[Case], policies: list[str], base: DialogueOptions | None = None, seed: int = 0,
             progress: Callable[[str], None] | None = None,
             channel_factory: Callable[..., Channel] | None = None, detector=None,
             look=None) -> Evaluation:
    """Run every case under every policy. ``detector`` builds photo cases (default: the packaged one);
    ``look`` (:class:`~perception.vision.second_look.LookOptions`) gives photo cases a second look."""
    base = base or DialogueOptions()
    sim = Similarity(base.similarity_threshold, base.sentence_model or None, base.use_embeddings, embeddings=base.embeddings)
    scenes = _Scenes(detector, look)
    results: list[CaseResult] = []
    total = len(cases) * len(policies)
    done = 0
    for policy in policies:
        options = replace(base, policy=policy)
        for i, case in enumerate(cases):
            scene = scenes.get(case)
            if isinstance(scene, str):
                results.append(_skip(case, policy, scene))
            else:
                results.append(run_case(case, scene, options, sim, seed=seed + (i if case.position is None else case.position),
                                        channel_factory=channel_factory,
                                        looker_factory=scenes.looker if look is not None else None))
            done += 1
            if progress:
                r = results[-1]
                mark = "skip" if r.status == "skipped" else ("ok" if r.success else "FAIL")
                progress(f"[{done}/{total}] {policy:8s} {case.id}: {mark}")
    settings = {**base.as_dict(), "seed": seed, "second_look": look.as_dict() if look is not None else None}
    return Evaluation(results, policies, settings)
