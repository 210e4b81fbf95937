"""The project's policy: whole-command scoring (:func:`dialogue.grounding.matching.match_default`),
positional words resolved from boxes, options phrased by Algorithm 3, and many candidates
narrowed by colour or position before a plain choice."""
from __future__ import annotations

from perception.language_graph import LanguageGraph
from perception.scene import SceneGraph

from dialogue.asking import choice_question, group_options, group_question, phrase_options
from dialogue.grounding.candidates import MatchResult
from dialogue.grounding.matching import match_default
from dialogue.options import DialogueOptions
from dialogue.policy import Move, Progress
from dialogue.grounding.similarity import Similarity
from dialogue.policies.base import BasePolicy, cannot_see_lead

__all__ = ["DefaultPolicy", "POLICY"]


class DefaultPolicy(BasePolicy):
    """``resolve_positions``: positional words ("the leftmost cup") choose from boxes without asking."""

    name = "default"
    believes = True

    def __init__(self, options: DialogueOptions, resolve_positions: bool = True) -> None:
        super().__init__(options)
        self.resolve_positions = resolve_positions

    def match(self, graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> MatchResult:
        return match_default(graph, scene, sim, self.options.duplicate_iou, self.resolve_positions)

    def next_move(self, progress: Progress, scene: SceneGraph) -> Move:
        cands, result, n = progress.candidates, progress.match, self.options.max_options
        if not cands:
            return self.not_found(progress, scene)
        if len(cands) == 1:
            return self.one_left(progress, scene)
        lead = cannot_see_lead(result, progress.graph)
        if len(cands) > 2 * n:
            grouped = group_options([c.object_id for c in cands], scene, n)
            if grouped:
                by, groups = grouped
                names = {scene.object(c.object_id).name for c in cands}
                name = names.pop() if len(names) == 1 else ""
                text = group_question(by, groups, len(cands), name, result.missing_name, lead)
                return Move("choice", text, options=tuple(groups))
        batch = cands[:n]
        opts = phrase_options([c.object_id for c in batch], scene, {c.object_id: c.relation for c in batch})
        text = choice_question(opts, len(cands), result.missing_name, lead, then=progress.widened)
        return Move("choice", text, options=tuple(opts))


POLICY = DefaultPolicy
