"""What the built-in policies share: reading descriptions and corrections with the whole-command
scorer, offering the next tier once, and the moves for no candidate and for one candidate."""
from __future__ import annotations

from dataclasses import replace

from perception.language_graph import LanguageGraph
from perception.language.lexicon import is_generic
from perception.scene import ObjectId, SceneGraph

from dialogue.asking import Option, not_found_message, phrase_options, validation_question
from dialogue.grounding.candidates import Candidate, MatchResult, drop, narrow_to
from dialogue.grounding.matching import describe_among, match_default
from dialogue.options import DialogueOptions
from dialogue.policy import Move, Progress
from dialogue.grounding.similarity import Similarity

__all__ = ["BasePolicy", "cannot_see_lead"]


class BasePolicy:
    """A policy with the shared ways of reading answers; subclasses give ``match`` and ``next_move``."""

    name = ""
    believes = False    # a typed command gets a scene-wide belief that offers on after the policy's candidates

    def __init__(self, options: DialogueOptions) -> None:
        self.options = options

    def match(self, graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> MatchResult:
        raise NotImplementedError

    def next_move(self, progress: Progress, scene: SceneGraph) -> Move:
        raise NotImplementedError

    def describe_among(self, graph: LanguageGraph, among: list[ObjectId], scene: SceneGraph,
                       sim: Similarity) -> list[ObjectId]:
        return describe_among(graph, among, scene, sim, self.options.duplicate_iou)

    def correct(self, graph: LanguageGraph, command: LanguageGraph, candidates: tuple[Candidate, ...],
                rejected: frozenset[ObjectId], scene: SceneGraph, sim: Similarity) -> list[Candidate]:
        """Among those left, else over the whole scene under the command's own noun ("no, the red
        one" -> the red cup), never one turned down."""
        left = self.describe_among(graph, [c.object_id for c in candidates], scene, sim)
        if left:
            return narrow_to(list(candidates), left)
        if is_generic(graph.target_node().name) and not command.is_empty:
            noun = command.target_node().name
            graph = replace(graph, nodes=tuple(replace(n, name=noun) if i == graph.target else n
                                               for i, n in enumerate(graph.nodes)))
        found = match_default(graph, scene, sim, self.options.duplicate_iou)
        return [c for c in found.candidates if c.object_id not in rejected and c.tier[0] == 0]

    def widen(self, match: MatchResult, rejected: frozenset[ObjectId]) -> list[Candidate] | None:
        return drop(list(match.fallback), rejected) if match.fallback else None

    # --- shared moves ---------------------------------------------------------------------------
    @staticmethod
    def not_found(progress: Progress, scene: SceneGraph) -> Move:
        graph, result = progress.graph, progress.match
        said = result.missing_name or (" ".join((*graph.target_node().attributes, graph.target_node().name))
                                       if not graph.is_empty else None)
        return Move("not_found", not_found_message(said, scene, progress.rejected_all and not result.missing_name,
                                                   progress.likely))

    @staticmethod
    def one_left(progress: Progress, scene: SceneGraph, option: Option | None = None) -> Move:
        """One candidate: hand it over when everything said was found, else ask to confirm it."""
        c, result = progress.candidates[0], progress.match
        if c.exact and result.missing_name is None and not progress.rejected_some:
            return Move("ground", object_id=c.object_id)
        opt = option or phrase_options([c.object_id], scene, {c.object_id: c.relation})[0]
        text = validation_question(opt, result.missing_name, cannot_see_lead(result, progress.graph),
                                   then=progress.widened)
        return Move("validate", text, c.object_id, (opt,))


def cannot_see_lead(result: MatchResult, graph: LanguageGraph) -> str | None:
    """ "I can't see a yellow cup." when every candidate contradicts what was said."""
    if result.missing_name or not result.candidates:
        return None
    if all(c.tier[0] > 0 for c in result.candidates):
        node = graph.target_node()
        phrase = " ".join((*node.attributes, node.name))
        missing_edges = [e for e in graph.edges if e.subject == graph.target]
        if missing_edges and all("not " not in n for c in result.candidates for n in c.notes):
            e = missing_edges[0]  # the attributes fit: it is the relation that is not there
            other = graph.nodes[e.object]
            phrase += f" {e.predicate} the {' '.join((*other.attributes, other.name))}"
        return f"I can't see {'an' if phrase[:1] in 'aeiou' else 'a'} {phrase}."
    return None
