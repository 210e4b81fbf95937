"""Where the belief meets the dialogue: which reading of a spoken command to go on with, and
which question a shaky hearing calls for. The engine calls these at three points (a command
arrives, a move would hand an object over, an answer picked an option). A typed command has one
reading: its belief is the scene-wide prior (:func:`typed_belief`); the policy's own first
moves stand, and the belief chooses what to offer when the policy has nothing (left) to offer,
and how short the last-resort "I can see: ..." list is and what comes first in it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, ClassVar, Sequence

from perception.language_graph import LanguageGraph
from perception.scene import ObjectId, SceneGraph

from dialogue.asking import Option, choice_question, phrase_options, validation_question
from dialogue.grounding.belief import Belief, BeliefOptions, command_belief, left_over
from dialogue.grounding.prior import scene_prior
from dialogue.grounding.similarity import Similarity
from dialogue.grounding.candidates import Candidate, MatchResult
from dialogue.events import Event
from dialogue.policy import Move
from dialogue.replies import DESCRIPTION, NOT_UNDERSTOOD
from dialogue.reply_forms import says_nothing
from dialogue.understanding import Alternative

__all__ = ["Believed", "choose_reading", "belief_move", "checked_answer", "answer_likelihoods", "still_believed",
           "likely_first", "typed_belief", "separate_nouns"]


@dataclass(frozen=True)
class Believed(Event):
    """The belief over what was heard and meant: ``step`` is "reading" (a spoken command's readings
    were grounded; ``text`` the one the dialogue goes on with), "validate" / "choice" (a shaky
    hearing asks instead of handing over) or "confirm" (a shakily heard answer is confirmed);
    ``belief`` the distribution (objects, misheard mass, readings with their fit)."""

    kind: ClassVar[str] = "belief"
    step: str
    text: str
    belief: dict

    @property
    def data(self) -> dict[str, Any]:
        return {"step": self.step, "text": self.text, **self.belief}


SWITCH_FIT = 0.3   # another reading replaces the top one only when the scene fits it at least this well


def choose_reading(alternatives: Sequence[Alternative], text: str, match: Callable[[LanguageGraph], MatchResult]):
    """(belief, text to go on with, its graph, its match result; both None when it is ``text``
    and ``text`` is none of the readings) for a spoken command, from its readings as understood
    (each with its parse: none is parsed again)."""
    readings = [(a.text, a.probability) for a in alternatives]
    graphs = {a.text: a.graph for a in alternatives}

    def parsed_graph(t: str) -> LanguageGraph:
        graph = graphs[t]
        if graph is None:
            raise ValueError(f"expected the parse of the reading {t!r}, got none")
        return graph

    belief, best, parsed = command_belief(readings, parsed_graph, match)
    chosen = readings[best][0]
    if belief.readings[best].fit < SWITCH_FIT or chosen == text:   # a reading whose noun is absent is no better
        graph, result = next(((g, r) for (t, _), (g, r) in zip(readings, parsed) if t == text), (None, None))
        return belief, text, graph, result
    graph, result = parsed[best]
    return belief, chosen, graph, result


def _confirm(oid: ObjectId, scene: SceneGraph) -> Move:
    opt = phrase_options([oid], scene)[0]
    return Move("validate", validation_question(opt), oid, (opt,))


def belief_move(move: Move, belief: Belief | None, scene: SceneGraph,
                options: BeliefOptions = BeliefOptions()) -> tuple[Move, list[Candidate] | None]:
    """The move to make instead of handing ``move.object_id`` over, and the candidates to keep
    (None: keep the policy's). Hand over when the belief is sure; else confirm or ask a choice."""
    if belief is None or move.kind != "ground" or move.object_id is None:
        return move, None
    kind, ids = belief.next_move(options)
    if kind == "hand_over":
        return move, None
    ranked = [o for o, _ in belief.probs]
    if kind == "choice" and len(ids) >= 2:
        opts: list[Option] = phrase_options(list(ids), scene)
        return Move("choice", choice_question(opts, len(opts)), options=tuple(opts)), [Candidate(o) for o in ids]
    top = ids[0] if ids else move.object_id
    return _confirm(top, scene), [Candidate(o) for o in ranked] or [Candidate(top)]


ANSWER_FLOOR = 0.02   # likelihood left to an option no reading of the answer picks


def answer_likelihoods(alternatives: Sequence[Alternative], confidence: float | None, picked: ObjectId, ids,
                       read: Callable[[Alternative], object]):
    """How strongly the hearing of an answer supports each option: the probability of the readings
    (``alternatives``, each with a ``probability``) that ``read(alternative)`` takes to it ("the one
    on the sofa" and "the red cup on the sofa" count together), among the readings that say
    something; from the recogniser's ``confidence`` when there is one reading; None for typed text.

    A reading that picks nothing but says something (an out-of-range "four", "no", "what", "yes"
    to a choice, a description no option fits) counts against every option. One that is no reply
    at all (:func:`~dialogue.reply_forms.says_nothing`: "today", "thank you", "mm" where the
    recogniser's open transcription misheard a short answer) says nothing for or against any
    option and is left out: what decides is how the answers themselves, and the ones the
    question does not offer, were scored against the clip."""
    if not alternatives and confidence is None:
        return None
    ids = list(dict.fromkeys(ids))
    if not alternatives:
        c = float(confidence)
        return {o: (c if o == picked else (1.0 - c) / max(len(ids) - 1, 1)) + ANSWER_FLOOR for o in ids}
    mass = {o: 0.0 for o in ids}
    said = 0.0                           # the probability of the readings that say something
    for alternative in alternatives:
        p = alternative.probability
        got = read(alternative)
        if isinstance(got, list):        # a description that fits several options picks none of them
            got = got[0] if len(got) == 1 else None
        if got is not None and got in mass:
            mass[got] += p
            said += p
        elif not _no_reply(alternative):
            said += p
    # absolute among the readings that say something, not relative among those that pick an
    # option: "four" to a three-way choice heard as "for" 98% of the time must not make its 1.5%
    # "three" reading a sure pick
    scale = 1.0 / said if said > 0.0 else 1.0
    return {o: m * scale + ANSWER_FLOOR for o, m in mass.items()}


def _no_reply(alternative: Alternative) -> bool:
    """A reading of a spoken answer that is no reply at all (it picks nothing and says nothing)."""
    r = alternative.reading
    return r is not None and r.reply in (NOT_UNDERSTOOD, DESCRIPTION) and r.form is not None and says_nothing(r.form)


def checked_answer(picked: ObjectId, move: Move, belief: Belief | None, likelihoods: dict | None,
                   options: BeliefOptions = BeliefOptions()):
    """After a spoken choice answer picked ``picked``: (the belief updated by the answer's
    ``likelihoods`` per option, a confirmation of that option, as it was asked, when the belief is
    still unsure, else None)."""
    ids = [i for o in move.options for i in o.ids]
    if likelihoods is None or move.kind != "choice" or len(ids) < 2 or picked not in ids:
        return belief, None
    # the prior over the options: what several readings of the command made likely; a typed or
    # once-heard command's scene prior was for choosing what to ask, not between the options asked
    heard_belief = belief if belief is not None and belief.heard else None
    prior = (heard_belief or Belief(tuple((i, 1.0) for i in ids))).restricted(ids)
    post = prior.weighed(likelihoods)
    heard = min(1.0, sum(likelihoods.values()) - ANSWER_FLOOR * len(likelihoods))  # mass that picks any option
    if post.p(picked) * heard >= options.sure:   # the absolute probability must clear the bar
        return post, None
    opt = next(o for o in move.options if picked in o.ids)
    return post, Move("validate", validation_question(Option(picked, opt.text)), picked, (Option(picked, opt.text),))


def still_believed(belief: Belief | None, rejected, questions_left: int = 1,
                   options: BeliefOptions = BeliefOptions()) -> list[Candidate]:
    """When the policy has nothing (left) to offer: what the belief still makes likely once
    ``rejected`` is gone ("take area" turned down, "take chair" was heard too; "the pail" turned
    down as the box, the bucket fits next), chosen by expected information gain: the next most
    likely object alone, or a choice among the likely ones; for several readings of speech, every
    object they make likely (best first, at most ``max_options``). [] when "asking for something
    absent" outweighs the likeliest object left (typed), or no question is left in the budget.
    A typed belief's candidates are never exact, so one left is confirmed, never handed over."""
    if belief is None or questions_left <= 0:
        return []
    if belief.heard:   # other readings of speech: every object they make likely, best first
        gone = set(rejected)
        return [Candidate(o) for o, p in belief.probs if o not in gone and p >= options.min_option_p][:options.max_options]
    left = belief.without(rejected)
    top, p_top = left.top
    if top is None or p_top < left.misheard:
        return []
    kind, ids = left.next_move(options)
    ids = ids if kind == "choice" and len(ids) >= 2 else (top,)
    return [Candidate(o, "belief", tier=(1, 0, 0)) for o in ids]


def likely_first(belief: Belief | None, rejected=()) -> tuple[ObjectId, ...]:
    """The objects the belief makes likely (best first, those turned down left out), for the last
    resort "I can see: ..." list."""
    if belief is None:
        return ()
    gone = set(rejected)
    return tuple(o for o, _ in belief.probs if o not in gone)


def typed_belief(graph: LanguageGraph, scene: SceneGraph, sim: Similarity, result: MatchResult | None) -> Belief:
    """The belief of a typed command: every object weighed by how well it fits what was said."""
    return scene_prior(graph, scene, sim, result)


_JOINING = frozenset({"the", "a", "an", "this", "that", "these", "those", "some", "my", "your", "and", ","})


def _side_by_side(graph: LanguageGraph, other: str) -> bool:
    """Nothing but articles and the nouns' own words between the target's noun and ``other`` in
    what was said ("plant the remote", "the cup the bowl"): a word the parser did not read as a
    relation ("the car further down the road") ties them, so they are not two separate things."""
    words = graph.text.lower().replace(",", " , ").split()
    head = graph.target_node().name.split()[-1]
    last = other.split()[-1]
    if head not in words or last not in words:
        return False
    i, j = words.index(head), words.index(last)
    own = {w for n in graph.nodes for part in (n.name, *n.attributes, *n.modifiers) for w in part.split()}
    return all(w in _JOINING or w in own for w in words[min(i, j) + 1:max(i, j)])


def separate_nouns(move: Move, graph: LanguageGraph, scene: SceneGraph,
                   sim: Similarity) -> tuple[Move, list[Candidate] | None]:
    """A command naming two things the scene has with nothing tying them together ("plant the
    remote": a misheard verb read as a noun; "cup bowl") says no more for the first than for the
    second: instead of handing the first over, ask which. (None: keep the policy's move.)"""
    if move.kind != "ground" or move.object_id is None:
        return move, None
    others = [n for n in left_over(graph) if _side_by_side(graph, n)]
    if not others:
        return move, None
    ids = [move.object_id]
    for name in others:
        named = [o.id for o in scene.objects if sim.name(name, o.names).how in ("exact", "alias", "synonym")]
        if len(named) == 1 and named[0] not in ids:
            ids.append(named[0])
    if len(ids) < 2:
        return move, None
    opts = phrase_options(ids, scene)
    return Move("choice", choice_question(opts, len(opts)), options=tuple(opts)), [Candidate(o) for o in ids]
