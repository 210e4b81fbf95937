"""The one understanding step: what the person said means, against the open question and the scene.

:func:`understand` parses the text once, takes its form (:mod:`dialogue.reply_forms`) and returns
one typed :class:`Reading`: a new command (with its parse), a choice of options or a yes (with the
objects picked), a no or "none of them", a correction ("no, the red one"), an exclusion ("not the
green one": the options left), repeat, cancel, quit, nothing typed, an answer with no question
open, or not understood. A reply that repeats an option's words picks it; a description ("the one
on the sofa", "the red one", "the left one") is read by the policy against the options; a
description naming something none of the options is counts as a new command.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Callable, Literal

from perception.language_graph import LanguageGraph
from perception.language.lexicon import is_generic
from perception.scene import ObjectId, SceneGraph
from perception.language.vocabulary import normalise_utterance

from dialogue.asking import Option
from dialogue.policy import Move, Policy
from dialogue.reply_forms import ReplyForm, is_quit, reply_form
from dialogue.grounding.similarity import Similarity

__all__ = ["Reading", "ReadingKind", "Pick", "understand", "pick", "is_new_command", "quoted_option"]

ReadingKind = Literal["command", "choice", "yes", "no", "none", "exclude", "correction", "repeat", "cancel", "quit",
                      "empty", "stray_answer", "not_understood"]
Parse = Callable[[str], LanguageGraph]


@dataclass(frozen=True)
class Reading:
    """What an utterance means. ``picked``: the objects a choice or a yes points at, or for an
    exclusion the options left; ``excluded``: the objects an exclusion names; ``graph``: the parse
    of a new command, or what a correction says instead; ``form``: the words' form, for the log."""

    kind: ReadingKind
    text: str
    form: ReplyForm | None = None
    picked: tuple[ObjectId, ...] = ()
    excluded: tuple[ObjectId, ...] = ()
    graph: LanguageGraph | None = None


@dataclass(frozen=True)
class Pick:
    """What an answer picks among the options: ``objects`` (``ids``, one or a narrowed set), the
    options ``rejected`` ("no", "none of them"), or ``unknown``."""

    kind: Literal["objects", "rejected", "unknown"]
    ids: tuple[ObjectId, ...] = ()


def understand(text: str, question: Move | None, scene: SceneGraph, *, parse: Parse, sim: Similarity,
               policy: Policy, spoken: bool = False) -> Reading:
    """Read ``text`` against ``question`` (the move that asked, or ``None`` when none is open).
    ``spoken``: the text came from a recogniser (homophones count; nothing heard is not a blank line)."""
    parse = lru_cache(maxsize=16)(parse)  # the command is parsed once, however many readings try it
    if question is None:
        return _without_question(text, parse, spoken)
    asked = "choice" if question.kind == "choice" else "validation"
    form = reply_form(text, asked, len(question.options), parse, _option_nouns(question, scene), spoken=spoken)
    if form.kind == "empty" and not spoken:
        return Reading("empty", text, form)
    if form.kind in ("quit", "cancel", "repeat"):
        return Reading(form.kind, text, form)
    if form.kind == "new_command" or (form.kind == "describe" and is_new_command(form, question, scene, sim)):
        return Reading("command", text, form, graph=parse(text))
    offered = tuple(i for o in question.options for i in o.ids)
    if form.kind == "exclude":  # "not the green one": every offered option but that
        gone = pick(replace(form, kind="choice" if form.index is not None else "describe"), question, scene, sim,
                    policy)
        rest = tuple(i for i in offered if i not in gone.ids)
        if gone.kind != "objects" or not rest:
            return Reading("not_understood", text, form)
        return Reading("exclude", text, form, picked=rest, excluded=gone.ids)
    chosen = pick(form, question, scene, sim, policy)
    if chosen.kind == "unknown" or (len(question.options) > 1 and set(chosen.ids) >= set(offered)):
        return Reading("not_understood", text, form)  # nothing chosen, or every option fits the answer
    if chosen.kind == "rejected":
        if form.graph is not None:  # "no, the red one": the correction says what they mean
            return Reading("correction", text, form, graph=form.graph)
        return Reading("no" if question.kind == "validate" else "none", text, form)
    return Reading("yes" if form.kind == "yes" else "choice", text, form, picked=chosen.ids)


def _without_question(text: str, parse: Parse, spoken: bool) -> Reading:
    """No question is open: a command, unless it is quit, nothing, or an answer's words alone."""
    if is_quit(text):
        return Reading("quit", text)
    if not text:
        return Reading("empty", text)
    form = reply_form(text, "choice", 6, parse, spoken=spoken)
    if form.kind in ("yes", "no", "choice", "none", "exclude", "repeat", "cancel"):
        return Reading("stray_answer", text, form)
    graph = parse(text)  # "the one on the left": an answer's words, no object named
    if not graph.is_empty and graph.target_node().name in ("one", "ones") and not _describes(graph):
        return Reading("stray_answer", text, form)
    return Reading("command", text, form, graph=graph)


def _describes(graph: LanguageGraph) -> bool:
    """ "the silver one on the table": with no question open, a thing described by what it looks
    like and what it stands by is a command; "the one on the left" (only where) stays an answer."""
    node = graph.target_node()
    return bool(node.attributes) and any(graph.target in (e.subject, e.object) for e in graph.edges)


def _option_nouns(question: Move, scene: SceneGraph) -> frozenset[str]:
    return frozenset(w for o in question.options for i in o.ids for n in scene.object(i).names for w in n.split())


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


def pick(form: ReplyForm, question: Move, scene: SceneGraph, sim: Similarity, policy: Policy) -> Pick:
    """What an answer of this form picks among the options of ``question``."""
    options = question.options
    if question.kind == "validate":
        if form.kind == "yes" or (form.kind == "choice" and form.index == 0):
            return Pick("objects", (options[0].object_id,))
        if form.kind in ("no", "none"):
            return Pick("rejected")
        if form.kind == "describe" and form.graph is not None:
            fits = policy.describe_among(form.graph, [o.object_id for o in options], scene, sim)
            return Pick("objects", (options[0].object_id,)) if fits else Pick("unknown")
        return Pick("unknown")
    if form.kind == "choice" and form.index is not None and form.index < len(options):
        return Pick("objects", options[form.index].ids)
    if form.kind == "none":
        return Pick("rejected")
    if form.kind == "yes" and len(options) == 1:
        return Pick("objects", (options[0].object_id,))
    if form.kind == "describe" and form.graph is not None:
        quoted = quoted_option(form.text, options)
        if quoted is not None:
            return Pick("objects", quoted.ids)
        fits = policy.describe_among(form.graph, [i for o in options for i in o.ids], scene, sim)
        return Pick("objects", tuple(fits)) if fits else Pick("unknown")
    return Pick("unknown")


def is_new_command(form: ReplyForm, question: Move, scene: SceneGraph, sim: Similarity) -> bool:
    """A description naming a thing none of the options is ("the laptop") is a new command."""
    if form.graph is None or form.graph.is_empty:
        return False
    node = form.graph.target_node()
    if is_generic(node.name):
        return False
    names_ok = any(sim.name(node.name, scene.object(o.object_id).names).ok for o in question.options)
    return not names_ok and any(sim.name(node.name, o.names).ok for o in scene.objects)
