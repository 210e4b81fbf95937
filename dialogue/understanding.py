"""The one understanding step: what the person said means, against the open question and the scene.

:func:`understand` takes an utterance's text (and, for speech, its other readings), normalises it
once, parses each text at most once, takes its form (:mod:`dialogue.reply_forms`) and returns one
:class:`Reading`: a row of the reply table (:mod:`dialogue.replies`: a new command with its
parse, a choice of options or a yes with the objects picked, a no or "none of them", a
correction ("no, the red one"), an exclusion ("not the green one": the options left), a phrase
kind such as repeat, cancel or quit, nothing said, an answer with no question open, or not
understood) with every reading of speech, its probability and its parse.

Reading is pure: it reads, the policy decides. A reply that repeats an option's words picks it; a
description ("the one on the sofa", "the red one") is returned as a :data:`~dialogue.replies.DESCRIPTION`
with the objects it is to be placed among, and :func:`placed` finishes the reading once the
policy has said which of them it fits; a description naming something none of the options is
counts as a new command.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Literal

from perception.language_graph import LanguageGraph
from perception.language.lexicon import is_generic
from perception.language.vocabulary import normalise_utterance
from perception.scene import ObjectId, SceneGraph

from dialogue.asking import Option
from dialogue.grounding.similarity import Similarity
from dialogue.policy import Move
from dialogue.replies import (CHOICE, COMMAND, CORRECTION, DESCRIPTION, EMPTY, EXCLUDE, NO, NONE, NOT_UNDERSTOOD,
                              REPLY_KINDS, STRAY_ANSWER, YES, ReplyKind)
from dialogue.reply_forms import ReplyForm, reply_form

__all__ = ["Reading", "Alternative", "Pick", "understand", "placed", "pick", "is_new_command", "quoted_option"]

Parse = Callable[[str], LanguageGraph]
_ANSWER_FORMS = ("yes", "no", "choice", "none", "exclude")


@dataclass(frozen=True)
class Alternative:
    """Another reading of a spoken utterance: its text, its probability among the utterance's
    readings, its parse (commands) and, for an answer, what it reads as against the question."""

    text: str
    probability: float
    graph: LanguageGraph | None = None
    reading: Reading | None = None


@dataclass(frozen=True)
class Reading:
    """What an utterance means. ``reply``: its row of the reply table (``kind`` its name);
    ``picked``: the objects a choice or a yes points at, or for an exclusion the options left;
    ``excluded``: the objects an exclusion names; ``graph``: the parse of a new command, what a
    correction says instead, or the description to place; ``form``: the words' form, for the log;
    ``among``: for a :data:`~dialogue.replies.DESCRIPTION`, the objects it is to be placed among.

    ``spoken``: the text came from a recogniser; ``alternatives``: the readings of speech, most
    probable first (a command's: two or more, each with its parse; an answer's: each read
    against the question); ``confidence``: the recogniser's, of ``text``."""

    reply: ReplyKind
    text: str
    form: ReplyForm | None = None
    picked: tuple[ObjectId, ...] = ()
    excluded: tuple[ObjectId, ...] = ()
    graph: LanguageGraph | None = None
    among: tuple[ObjectId, ...] = ()
    spoken: bool = False
    alternatives: tuple[Alternative, ...] = ()
    confidence: float | None = None

    @property
    def kind(self) -> str:
        return self.reply.name


@dataclass(frozen=True)
class Pick:
    """What an answer picks among the options: ``objects`` (``ids``, one or a narrowed set), the
    options ``rejected`` ("no", "none of them"), ``unknown``, or a description to be ``placed``
    among ``ids``."""

    kind: Literal["objects", "rejected", "unknown", "placed"]
    ids: tuple[ObjectId, ...] = ()


class _Parses:
    """The parses of one utterance: each text (the utterance, its readings, the words after a lead
    such as "take") parsed at most once."""

    def __init__(self, parse: Parse) -> None:
        self._parse = parse
        self._done: dict[str, LanguageGraph] = {}

    def __call__(self, text: str) -> LanguageGraph:
        if text not in self._done:
            self._done[text] = self._parse(text)
        return self._done[text]


def understand(text: str, question: Move | None, scene: SceneGraph, *, parse: Parse, sim: Similarity,
               spoken: bool = False, alternatives: tuple[tuple[str, float], ...] = (),
               confidence: float | None = None, kinds: tuple[ReplyKind, ...] = REPLY_KINDS) -> Reading:
    """Read ``text`` against ``question`` (the move that asked, or ``None`` when none is open).
    ``spoken``: the text came from a recogniser (homophones count; nothing heard is not a blank
    line); ``alternatives``: its readings ``(text, probability)``, most probable first;
    ``confidence``: the recogniser's; ``kinds``: the reply table."""
    parses = _Parses(parse)
    reading = _read(text, question, scene, parses, sim, spoken, kinds)
    if reading.reply is COMMAND:
        readings = [(" ".join(t.split()), float(p)) for t, p in alternatives if t.strip()] \
            if len(alternatives) >= 2 else []
        alts = tuple(Alternative(t, p, parses(t)) for t, p in readings)
    elif question is not None:  # each reading of an answer read once (the top one is usually the text itself)
        alts = tuple(Alternative(t, float(p), reading=reading if spoken and t == text else
                                 _read(t, question, scene, parses, sim, True, kinds)) for t, p in alternatives)
    else:
        alts = ()
    return replace(reading, spoken=spoken, alternatives=alts, confidence=confidence)


def _read(text: str, question: Move | None, scene: SceneGraph, parse: Parse, sim: Similarity, spoken: bool,
          kinds: tuple[ReplyKind, ...]) -> Reading:
    t = normalise_utterance(text)
    if question is None:
        return _without_question(text, t, parse, spoken, kinds)
    asked = "choice" if question.kind == "choice" else "validation"
    form = reply_form(text, asked, len(question.options), parse, _option_nouns(question, scene), spoken=spoken,
                      normalised=t, kinds=kinds)
    if form.kind == "empty" and not spoken:
        return Reading(EMPTY, text, form)
    phrase = next((k for k in kinds if k.said is not None and k.name == form.kind), None)
    if phrase is not None:
        return Reading(phrase, text, form)
    if form.kind == "new_command" or (form.kind == "describe" and is_new_command(form, question, scene, sim)):
        return Reading(COMMAND, text, form, graph=parse(text))
    return _answer(text, form, question, None)


def placed(reading: Reading, question: Move, fits: list[ObjectId]) -> Reading:
    """A :data:`~dialogue.replies.DESCRIPTION` finished: ``fits`` are the objects among
    ``reading.among`` that the policy found the description fits."""
    if reading.reply is not DESCRIPTION or reading.form is None:
        return reading
    done = _answer(reading.text, reading.form, question, tuple(fits))
    return replace(done, spoken=reading.spoken, alternatives=reading.alternatives, confidence=reading.confidence)


def _answer(text: str, form: ReplyForm, question: Move, fits: tuple[ObjectId, ...] | None) -> Reading:
    """What an answer of this form means among the options (``fits``: where a description was placed)."""
    offered = tuple(i for o in question.options for i in o.ids)
    if form.kind == "exclude":  # "not the green one": every offered option but that
        gone = pick(replace(form, kind="choice" if form.index is not None else "describe"), question, fits)
        if gone.kind == "placed":
            return Reading(DESCRIPTION, text, form, graph=form.graph, among=gone.ids)
        rest = tuple(i for i in offered if i not in gone.ids)
        if gone.kind != "objects" or not rest:
            return Reading(NOT_UNDERSTOOD, text, form)
        return Reading(EXCLUDE, text, form, picked=rest, excluded=gone.ids)
    chosen = pick(form, question, fits)
    if chosen.kind == "placed":
        return Reading(DESCRIPTION, text, form, graph=form.graph, among=chosen.ids)
    if chosen.kind == "unknown" or (len(question.options) > 1 and set(chosen.ids) >= set(offered)):
        return Reading(NOT_UNDERSTOOD, text, form)  # nothing chosen, or every option fits the answer
    if chosen.kind == "rejected":
        if form.graph is not None:  # "no, the red one": the correction says what they mean
            return Reading(CORRECTION, text, form, graph=form.graph)
        return Reading(NO if question.kind == "validate" else NONE, text, form)
    return Reading(YES if form.kind == "yes" else CHOICE, text, form, picked=chosen.ids)


def _without_question(text: str, normalised: str, parse: Parse, spoken: bool,
                      kinds: tuple[ReplyKind, ...]) -> Reading:
    """No question is open: a command, unless it is a phrase kind read with none open (quit),
    nothing, or an answer's words alone."""
    if not text:
        return Reading(EMPTY, text)
    form = reply_form(text, "choice", 6, parse, spoken=spoken, normalised=normalised, kinds=kinds)
    phrase = next((k for k in kinds if k.said is not None and k.name == form.kind), None)
    if phrase is not None:
        return Reading(phrase if phrase.unasked is not None else STRAY_ANSWER, text, form)
    if form.kind in _ANSWER_FORMS:
        return Reading(STRAY_ANSWER, text, form)
    graph = parse(text)  # "the one on the left": an answer's words, no object named
    if not graph.is_empty and graph.target_node().name in ("one", "ones") and not _describes(graph):
        return Reading(STRAY_ANSWER, text, form)
    return Reading(COMMAND, text, form, graph=graph)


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


def pick(form: ReplyForm, question: Move, fits: tuple[ObjectId, ...] | None = None) -> Pick:
    """What an answer of this form picks among the options of ``question``; a description is
    ``placed`` among the objects it may fit until ``fits`` (where the policy placed it) is given."""
    options = question.options
    if question.kind == "validate":
        if form.kind == "yes" or (form.kind == "choice" and form.index == 0):
            return Pick("objects", (options[0].object_id,))
        if form.kind in ("no", "none"):
            return Pick("rejected")
        if form.kind == "describe" and form.graph is not None:
            if fits is None:
                return Pick("placed", tuple(o.object_id for o in options))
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
        if fits is None:
            return Pick("placed", tuple(i for o in options for i in o.ids))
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
