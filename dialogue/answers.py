"""Answers to an open question: which option (or options) a reply picks.

A reply that repeats an option's words picks it; a description ("the one on the sofa", "the red
one", "the left one") is matched over the whole scene and kept to the options; a description
naming something none of the options is counts as a new command."""
from __future__ import annotations

from perception.language import LanguageGraph
from perception.lexicon import is_generic
from perception.scene import ObjectId, SceneGraph

from .asking import Option
from .policy import Move, Policy
from .replies import Reply, normalise_utterance
from .similarity import Similarity

__all__ = ["pick", "is_new_command", "quoted_option"]


def quoted_option(text: str, options: tuple[Option, ...]) -> Option | None:
    """An answer that repeats words of exactly one option ("the one on the floor on the left").

    It is taken before matching the words against the scene: the person is pointing back at how
    the assistant itself named the options (and position words such as "on the left" were
    chosen among the options), even where the scene would let the words fit another option too."""
    words = normalise_utterance(text).split()
    while words and words[0] in ("the", "one", "a", "that", "this"):
        words = words[1:]
    if len(words) < 2:
        return None
    phrase = " " + " ".join(words) + " "
    hits = [o for o in options if phrase in " " + normalise_utterance(o.text) + " "]
    return hits[0] if len(hits) == 1 else None


def pick(reply: Reply, move: Move, scene: SceneGraph, sim: Similarity,
         policy: Policy) -> ObjectId | list | str:
    """What an answer picks: an object, a narrowed list of objects, "rejected" or "unknown"."""
    if move.kind == "validate":
        if reply.kind == "yes" or (reply.kind == "choice" and reply.index == 0):
            return move.options[0].object_id
        if reply.kind in ("no", "none"):
            return "rejected"
        if reply.kind == "describe" and reply.graph is not None:
            ids = policy.describe_among(reply.graph, [o.object_id for o in move.options], scene, sim)
            return move.options[0].object_id if ids else "unknown"
        return "unknown"
    if reply.kind == "choice" and reply.index is not None and reply.index < len(move.options):
        chosen = move.options[reply.index]
        return list(chosen.members) if chosen.members else chosen.object_id
    if reply.kind == "none":
        return "rejected"
    if reply.kind == "yes" and len(move.options) == 1:
        return move.options[0].object_id
    if reply.kind == "describe" and reply.graph is not None:
        quoted = quoted_option(reply.text, move.options)
        if quoted is not None:
            return list(quoted.members) if quoted.members else quoted.object_id
        ids = policy.describe_among(reply.graph, [i for o in move.options for i in o.ids], scene, sim)
        return ids if ids else "unknown"
    return "unknown"

def is_new_command(reply: Reply, move: Move, scene: SceneGraph, sim: Similarity) -> bool:
    """A description naming a thing none of the options is ("the laptop") is a new command."""
    if reply.graph is None or reply.graph.is_empty:
        return False
    node = reply.graph.target_node()
    if is_generic(node.name):
        return False
    names_ok = any(sim.name(node.name, scene.object(o.object_id).names).ok for o in move.options)
    return not names_ok and any(sim.name(node.name, o.names).ok for o in scene.objects)
