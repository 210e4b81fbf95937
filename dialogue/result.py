"""The grounded object handed to the robot, and its JSON form (with a ROS vision_msgs
Detection2D-like box: centre + size)."""
from __future__ import annotations

from dataclasses import dataclass, field

from perception.scene import ObjectId, SceneGraph

__all__ = ["GroundingResult"]


@dataclass(frozen=True)
class GroundingResult:
    """How one command ended. ``status``: grounded, not_found, cancelled, not_understood,
    too_many_questions, no_reply, replaced (a new command came instead of an answer). Every
    command the person gives gets exactly one. ``object_id`` is set only when grounded."""

    status: str
    command: str
    questions: int
    policy: str
    object_id: ObjectId | None = None
    name: str = ""
    attributes: tuple[str, ...] = ()
    box_xywh: tuple[float, float, float, float] | None = None
    score: float | None = None
    options_asked: tuple[tuple[str, ...], ...] = ()
    image_size_wh: tuple[int, int] | None = None
    image_id: ObjectId | None = None
    settings: dict = field(default_factory=dict, compare=False)

    @property
    def grounded(self) -> bool:
        return self.status == "grounded"

    def readable(self) -> str:
        if not self.grounded or self.box_xywh is None:
            return f"Not grounded ({self.status.replace('_', ' ')}): {self.command!r}"
        x, y, w, h = self.box_xywh
        attrs = " ".join(self.attributes[:3])
        return (f"Grounded: {attrs + ' ' if attrs else ''}{self.name} (id {self.object_id}) at "
                f"x={x:.0f} y={y:.0f} w={w:.0f} h={h:.0f} after {self.questions} question(s)")

    def to_json(self) -> dict:
        out: dict = {"status": self.status, "command": self.command, "questions": self.questions,
                     "policy": self.policy, "options_asked": [list(o) for o in self.options_asked]}
        if self.grounded and self.box_xywh is not None:
            x, y, w, h = self.box_xywh
            out.update({
                "object_id": self.object_id, "name": self.name, "attributes": list(self.attributes),
                "box_xywh": [round(v, 2) for v in self.box_xywh],
                "detection2d": {"bbox": {"center": {"position": {"x": round(x + w / 2, 2), "y": round(y + h / 2, 2)},
                                                    "theta": 0.0},
                                         "size_x": round(w, 2), "size_y": round(h, 2)},
                                "results": [{"hypothesis": {"class_id": self.name,
                                                            "score": 1.0 if self.score is None else self.score}}],
                                "id": str(self.object_id)},
            })
        out["image_size_wh"] = list(self.image_size_wh) if self.image_size_wh else None
        out["image_id"] = self.image_id
        out["settings"] = self.settings
        return out

    @classmethod
    def for_object(cls, scene: SceneGraph, object_id: ObjectId, **kw) -> "GroundingResult":
        o = scene.object(object_id)
        return cls(status="grounded", object_id=o.id, name=o.name, attributes=o.attributes, box_xywh=o.box_xywh,
                   score=o.score, image_size_wh=scene.image_size_wh, image_id=scene.image_id, **kw)
