"""A belief over which object the person means, from what may have been heard.

Speech gives several readings of one utterance, each with a probability (the recogniser's
hypotheses, each repaired). Every reading is parsed and matched against the scene; how well the
scene fits it (all it says found, something contradicted, its noun absent, nothing named) weighs
its probability. The belief is one distribution over the scene's objects plus the mass of
"misheard / none of these":

    P(object) = sum over readings r of  P(r) * fit(r) * share of the object among r's candidates
    P(misheard) = sum over readings r of  P(r) * (1 - fit(r)) * P(asking for something absent)

Answers update it with their own recognition confidence (Bayes: an answer picking X with
confidence c multiplies X by c and every other option by (1 - c) / (k - 1)). The next move
weighs what a question would teach (expected information gain, in bits) against its cost: hand
over when the top object is likely enough that a wrong hand-over (``wrong_cost`` questions)
costs less than asking; otherwise confirm the top object ("Do you mean the laptop?") or, when the
belief is split, ask a choice among the likely objects. Typed text has one reading with
probability 1: its belief is the scene-wide prior of :mod:`dialogue.grounding.prior`, which
chooses what to offer once the policy's own candidates are turned down (or there are none).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Literal

from perception.language_graph import LanguageGraph
from perception.scene import ObjectId

from dialogue.grounding.candidates import MatchResult

__all__ = ["Belief", "BeliefOptions", "ReadingFit", "command_belief", "reading_fit", "left_over"]


@dataclass(frozen=True)
class BeliefOptions:
    """``wrong_cost``: a wrong hand-over costs as much as this many questions (so hand over when
    P(top) >= 1 - 1 / wrong_cost); ``option_cost_bits``: the cost of each option a choice
    question adds beyond the first, in bits of expected information gain; ``question_bits``: what
    one more question costs in bits (a confirmation answered "no" needs another while likely
    objects remain); ``absent_prior``: how likely a person asks for something the scene does not
    have (a reading that fits nothing counts with this weight against the ones that fit);
    ``min_option_p``:
    objects below this probability are not offered."""

    wrong_cost: float = 3.0
    absent_prior: float = 0.25
    option_cost_bits: float = 0.15
    question_bits: float = 1.0
    min_option_p: float = 0.05
    max_options: int = 4

    @property
    def sure(self) -> float:
        return 1.0 - 1.0 / self.wrong_cost


@dataclass(frozen=True)
class ReadingFit:
    """One reading: its text and probability, the scene's fit (0..1) and the objects it names."""

    text: str
    probability: float
    fit: float
    object_ids: tuple[ObjectId, ...]
    why: str

    def to_json(self) -> dict:
        return {"text": self.text, "p": round(self.probability, 4), "fit": self.fit,
                "objects": list(self.object_ids), "why": self.why}


def left_over(graph: LanguageGraph) -> list[str]:
    """Nouns of the reading that no edge ties to its target ("plant the remote": remote)."""
    linked = {graph.target}
    for pos in graph.positionals:     # "the car closest to the camera": the camera is the reference
        if pos.reference is not None and pos.node in linked:
            linked.add(pos.reference)
    changed = True
    while changed:
        changed = False
        for e in graph.edges:
            if (e.subject in linked) != (e.object in linked):
                linked |= {e.subject, e.object}
                changed = True
    return [n.name for i, n in enumerate(graph.nodes) if i not in linked]


def reading_fit(graph: LanguageGraph, result: MatchResult | None) -> tuple[float, str]:
    """How well the scene fits one reading: 1 all it says is found, 0.3 something it says is not
    there (attributes or a relation) or a noun left over that nothing ties to the target, 0.05
    its noun is absent, 0 nothing named or no candidate."""
    if graph.is_empty:
        return 0.0, "no object named"
    if result is None or not result.candidates:
        return 0.0, "nothing fits"
    if result.missing_name:
        return 0.05, f"no {result.missing_name} in the scene"
    if all(c.tier[0] > 0 for c in result.candidates):
        return 0.3, "contradicted"
    extra = left_over(graph)
    if extra:
        return 0.3, f"left over: {', '.join(extra)}"
    return 1.0, "fits"


def _entropy(ps) -> float:
    return -sum(p * math.log2(p) for p in ps if p > 0)


@dataclass(frozen=True)
class Belief:
    """A distribution over objects (``probs``, best first) and the ``misheard`` mass."""

    probs: tuple[tuple[ObjectId, float], ...]
    misheard: float = 0.0
    readings: tuple[ReadingFit, ...] = ()

    @classmethod
    def from_readings(cls, fits: list[ReadingFit], absent_prior: float = BeliefOptions.absent_prior) -> "Belief":
        acc: dict[ObjectId, float] = {}
        mis = 0.0
        for r in fits:
            ids = r.object_ids
            if ids and r.fit > 0:
                for oid in ids:
                    acc[oid] = acc.get(oid, 0.0) + r.probability * r.fit / len(ids)
            mis += r.probability * (1.0 - (r.fit if ids else 0.0)) * absent_prior
        return cls._normalised(acc, mis, tuple(fits))

    @classmethod
    def from_weights(cls, weights: dict, absent: float, readings=()) -> "Belief":
        """The belief from unnormalised weights per object and of "something absent"."""
        return cls._normalised(dict(weights), float(absent), tuple(readings))

    @classmethod
    def _normalised(cls, acc: dict, mis: float, readings=()) -> "Belief":
        z = sum(acc.values()) + mis
        if z <= 0:
            return cls((), 1.0, readings)
        probs = tuple(sorted(((o, p / z) for o, p in acc.items()), key=lambda kv: -kv[1]))
        return cls(probs, mis / z, readings)

    @property
    def heard(self) -> bool:
        """Several readings of speech (a typed command has one)."""
        return len(self.readings) >= 2

    @property
    def top(self) -> tuple[ObjectId | None, float]:
        return self.probs[0] if self.probs else (None, 0.0)

    def p(self, oid: ObjectId) -> float:
        return dict(self.probs).get(oid, 0.0)

    def restricted(self, ids) -> "Belief":
        """The belief over ``ids`` only (uniform when it gives them no mass)."""
        ids = list(ids)
        acc = {o: self.p(o) for o in ids}
        if sum(acc.values()) <= 0:
            acc = {o: 1.0 for o in ids}
        return Belief._normalised(acc, 0.0, self.readings)

    def answered(self, picked: ObjectId, options, confidence: float) -> "Belief":
        """After an answer that picked ``picked`` among ``options`` with recognition ``confidence``."""
        opts = list(dict.fromkeys(options))
        c = min(max(float(confidence), 0.0), 1.0)
        other = (1.0 - c) / max(len(opts) - 1, 1)
        return self.weighed({o: c if o == picked else other for o in opts})

    def weighed(self, likelihoods: dict) -> "Belief":
        """Bayes over the objects in ``likelihoods`` (object -> P(what was heard | that object))."""
        acc = {o: self.p(o) * float(l) for o, l in likelihoods.items()}
        return Belief._normalised(acc, 0.0, self.readings)

    def without(self, ids) -> "Belief":
        """After a "no" to ``ids``: their mass goes, the rest renormalises."""
        gone = set(ids)
        return Belief._normalised({o: p for o, p in self.probs if o not in gone}, self.misheard, self.readings)

    def next_move(self, options: BeliefOptions = BeliefOptions()) -> tuple[Literal["hand_over", "confirm", "choice"],
                                                                           tuple[ObjectId, ...]]:
        """Hand over the top object when sure; else the question with the most information gain
        net of its cost: confirm the top object, or a choice among the likely ones."""
        top, p1 = self.top
        if top is None:
            return "choice", ()
        if p1 >= options.sure:
            return "hand_over", (top,)
        likely = [o for o, p in self.probs if p >= options.min_option_p][:options.max_options]
        gain_confirm = _entropy((p1, 1.0 - p1))
        if len(likely) >= 2:   # after a "no", the likely objects left need one more question
            gain_confirm -= (1.0 - p1) * options.question_bits
            ps = [self.p(o) for o in likely]
            gain_choice = _entropy([*ps, max(0.0, 1.0 - sum(ps))]) - options.option_cost_bits * (len(likely) - 1)
            if gain_choice > gain_confirm:
                return "choice", tuple(likely)
        return "confirm", (top,)

    def to_json(self) -> dict:
        return {"objects": [[o, round(p, 4)] for o, p in self.probs[:8]], "misheard": round(self.misheard, 4),
                "readings": [r.to_json() for r in self.readings]}


def command_belief(readings, parse: Callable[[str], LanguageGraph],
                   match: Callable[[LanguageGraph], MatchResult]) -> tuple[Belief, int, list]:
    """The belief over objects from a command's readings ``[(text, probability), ...]``.

    Returns (belief, index of the reading to go on with: the one with the most probable fitting
    objects, ties to the earlier, and per reading (graph, match result))."""
    fits: list[ReadingFit] = []
    parsed: list = []
    for text, prob in readings:
        graph = parse(text)
        result = None if graph.is_empty else match(graph)
        fit, why = reading_fit(graph, result)
        ids = tuple(c.object_id for c in result.candidates) if result is not None else ()
        fits.append(ReadingFit(text, float(prob), fit, ids, why))
        parsed.append((graph, result))
    best = max(range(len(fits)), key=lambda i: (fits[i].probability * fits[i].fit, -i)) if fits else 0
    return Belief.from_readings(fits), best, parsed
