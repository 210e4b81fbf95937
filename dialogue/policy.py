"""The policy interface: how a command is matched, what to do next, how answers are read.

A policy is one class behind :class:`Policy` (``dialogue/policies/<name>.py``); which policies
exist by name, and how one is built from the options, is :mod:`dialogue.options` (the options
name the policy, so they own the list of names). This module imports no options.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

from perception.language_graph import LanguageGraph
from perception.scene import ObjectId, SceneGraph

from dialogue.asking import Option
from dialogue.grounding.candidates import Candidate, MatchResult
from dialogue.grounding.similarity import Similarity

__all__ = ["Move", "Progress", "Policy"]


@dataclass(frozen=True)
class Move:
    """``kind``: ground, choice, validate, not_found. ``options`` for questions; ``text`` to say."""

    kind: Literal["ground", "choice", "validate", "not_found"]
    text: str = ""
    object_id: ObjectId | None = None
    options: tuple[Option, ...] = ()


@dataclass(frozen=True)
class Progress:
    """What a policy sees of the command in progress: the parse, what the matcher found, the
    candidates still open (best first), and what the person has turned down so far.

    ``rejected_all``: every candidate the matcher found was turned down; ``rejected_some``: some
    were, so a last one left is confirmed before it is handed over; ``widened``: the candidates
    are the next tier, offered once after the best ones were all turned down."""

    graph: LanguageGraph
    match: MatchResult
    candidates: tuple[Candidate, ...]
    rejected_all: bool = False
    rejected_some: bool = False
    widened: bool = False
    likely: tuple = ()      # the objects a belief makes likely, best first (for the "I can see" list)


@runtime_checkable
class Policy(Protocol):
    """Match a command, choose the next move, read a description or a correction against the options."""

    name: str

    def match(self, graph: LanguageGraph, scene: SceneGraph, sim: Similarity) -> MatchResult:
        """The candidates a command may mean, best first (``fallback``: the next tier)."""
        ...

    def next_move(self, progress: Progress, scene: SceneGraph) -> Move:
        """Ground, ask a choice, validate one candidate, or say it is not there."""
        ...

    def describe_among(self, graph: LanguageGraph, among: list[ObjectId], scene: SceneGraph,
                       sim: Similarity) -> list[ObjectId]:
        """The objects among ``among`` (the options asked) that a description fits ("the red one")."""
        ...

    def correct(self, graph: LanguageGraph, command: LanguageGraph, candidates: tuple[Candidate, ...],
                rejected: frozenset[ObjectId], scene: SceneGraph, sim: Similarity) -> list[Candidate]:
        """The candidates a correction ("no, the red one") describes; never one turned down."""
        ...

    def widen(self, match: MatchResult, rejected: frozenset[ObjectId]) -> list[Candidate] | None:
        """The next tier to offer once every candidate was turned down; None when there is none."""
        ...
