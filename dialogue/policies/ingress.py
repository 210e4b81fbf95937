"""An INGRESS/INVIGORATE-like baseline: the objects of the command's name ranked by how like the
command their caption reads (Sentence-BERT cosine), grounded at once when alone, else offered one
at a time ("Do you mean the red cup?"); a "no" removes one."""
from __future__ import annotations

from perception.language_graph import LanguageGraph
from perception.scene import ObjectId, SceneGraph

from dialogue.asking import Option, describe, validation_question
from dialogue.grounding.candidates import Candidate, MatchResult, merge_duplicates
from dialogue.policy import Move, Progress
from dialogue.grounding.similarity import Similarity
from dialogue.policies.base import BasePolicy

__all__ = ["IngressPolicy", "POLICY", "caption"]


class IngressPolicy(BasePolicy):
    name = "ingress"

    def match(self, graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> MatchResult:
        if graph.is_empty:
            return MatchResult(())
        node = graph.target_node()
        named = [o for o in scene.objects if sim.name(node.name, o.names).ok]
        pool = named or list(scene.objects)
        command = " ".join(w for w in graph.text.lower().split())
        captions = {o.id: caption(o.id, scene) for o in pool}
        sim.warm([command, *captions.values()])  # one batch, not one encode per object
        scored = []
        for o in pool:
            cos = sim.cosine(command, captions[o.id]) if sim.use_embeddings else 0.0
            scored.append(Candidate(o.id, "exact" if named else "none", tier=(0, 0, 0) if named else (0, 1, 0),
                                    score=cos))
        scored.sort(key=lambda c: -c.score)
        merged = merge_duplicates(scored, scene, self.options.duplicate_iou, wordnet=sim.words.wordnet)
        return MatchResult(tuple(merged), missing_name=None if named else node.name, stage="ingress")

    def next_move(self, progress: Progress, scene: SceneGraph) -> Move:
        cands = progress.candidates
        if not cands:
            return self.not_found(progress, scene)
        if len(cands) == 1:
            return Move("ground", object_id=cands[0].object_id)
        top = cands[0]
        opt = Option(top.object_id, describe(scene.object(top.object_id), None))
        return Move("validate", validation_question(opt, then=progress.widened), top.object_id, (opt,))


def caption(oid: ObjectId, scene: SceneGraph) -> str:
    """A short caption of one object: its first attributes, its name and its first relation."""
    obj = scene.object(oid)
    rel = next((r for r in scene.relations_of(oid) if r.subject_id == oid), None)
    text = " ".join((*obj.attributes[:2], obj.name))
    if rel is not None:
        text += f" {rel.predicate} {scene.object(rel.object_id).name}"
    return text


POLICY = IngressPolicy
