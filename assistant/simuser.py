"""A simulated user who knows the target and answers only from what was asked.

For a choice question it picks the option whose object's box overlaps the target's (IoU >= 0.5,
since real annotations duplicate objects) or says there is none; for a yes/no question it says
yes or no. Its wording rotates, seeded, over realistic forms, so reply understanding is
exercised too."""
from __future__ import annotations

import random

from dialogue.channel import Expectation, Prompt
from perception.scene import BoxXYWH, SceneGraph, iou
from perception.language.vocabulary import NUMBER_WORDS, ORDINAL_WORDS

__all__ = ["SimulatedUser"]

_ORD = list(ORDINAL_WORDS[:6])
_NUM = list(NUMBER_WORDS[:6])
_YES = ["yes", "yeah", "yes, that's it", "yep", "correct", "sure"]
_NO = ["no", "nope", "not that one", "no, wrong one"]
_NONE = ["none of them", "neither", "no, none of those"]


class SimulatedUser:
    """``target_box`` is None when the person asks for something that is not there."""

    def __init__(self, scene: SceneGraph, target_box: BoxXYWH | None, seed: int = 0, iou_min: float = 0.5) -> None:
        self.scene = scene
        self.target_box = target_box
        self.iou_min = iou_min
        self.rng = random.Random(seed)
        self.answers: list[str] = []

    def _group_hit(self, members) -> float:
        if self.target_box is None:
            return 0.0
        return max((iou(self.scene.object(m).box_xywh, self.target_box) for m in members if self.scene.has(m)),
                   default=0.0)

    def _is_target(self, object_id) -> bool:
        if self.target_box is None or not self.scene.has(object_id):
            return False
        return iou(self.scene.object(object_id).box_xywh, self.target_box) >= self.iou_min

    def __call__(self, prompt: Prompt, expect: Expectation) -> str | None:
        if prompt.kind not in ("question", "validation", "hint") or not prompt.option_ids:
            return None  # nothing was asked: the user has nothing to say
        answer = self.answer(prompt)
        self.answers.append(answer)
        return answer

    def answer(self, prompt: Prompt) -> str:
        if prompt.option_groups:  # "Which colour is it: the gray one, the brown one, ...?"
            scores = [self._group_hit(g) for g in prompt.option_groups]
            best = max(range(len(scores)), key=lambda i: scores[i])
            if scores[best] < self.iou_min:
                return self.rng.choice(_NONE)
            return self.rng.choice([f"the {_ORD[best]} one", _NUM[best], prompt.options[best]])
        ids = list(prompt.option_ids)
        hits = [i for i, oid in enumerate(ids) if self._is_target(oid)]
        if len(ids) == 1:
            return self.rng.choice(_YES if hits else _NO)
        if not hits:
            return self.rng.choice(_NONE)
        target = self.target_box or (0.0, 0.0, 0.0, 0.0)
        best = max(hits, key=lambda i: iou(self.scene.object(ids[i]).box_xywh, target))
        forms = [f"the {_ORD[best]} one", _NUM[best], f"number {_NUM[best]}", prompt.options[best] if prompt.options else ""]
        rest = _relation_part(prompt.options[best]) if prompt.options else ""
        if rest:
            forms.append(f"the one {rest}")
        if best == len(ids) - 1:
            forms.append("the last one")
        return self.rng.choice([f for f in forms if f])


def _relation_part(option: str) -> str:
    """ "the red cup on the sofa" -> "on the sofa" (what follows the first noun phrase)."""
    words = option.split()
    for i, w in enumerate(words[1:], 1):
        if w in ("on", "in", "next", "under", "near", "behind", "above", "below", "beside", "by", "with", "against",
                 "left", "right", "holding", "wearing", "at", "along", "in front"):
            return " ".join(words[i:])
    return ""
