"""The language scene graph: what a command says, as nodes, edges and positional words.

Produced by :func:`perception.language.parser.parse`; consumed by the matcher.
"""
from __future__ import annotations

from dataclasses import dataclass

# Kinds of positional words (kept in their own slot, resolved from boxes, never dropped).
POSITIONAL_KINDS = (
    "leftmost", "rightmost", "top", "bottom", "middle",   # image position among candidates
    "biggest", "smallest",                                 # box area among candidates
    "closest", "farthest",                                 # distance to a reference node (or camera)
)


@dataclass(frozen=True)
class Node:
    """An object mentioned in the command: its head noun, its attributes ("green", "wooden"), and
    the modifiers before the head that are not attributes ("tv" in "the tv remote", "apple brand"
    in "an apple brand laptop"): they may match an attribute or a name, and never veto the head."""

    name: str
    attributes: tuple[str, ...] = ()
    modifiers: tuple[str, ...] = ()


@dataclass(frozen=True)
class Edge:
    """``nodes[subject] --predicate--> nodes[object]``; indices into ``LanguageGraph.nodes``."""

    subject: int
    predicate: str
    object: int


@dataclass(frozen=True)
class Positional:
    """A positional constraint on a node: "second from the left" is ``Positional("leftmost", 2)``.

    ``kind`` is one of :data:`POSITIONAL_KINDS`; ``rank`` counts from 1; ``reference`` is the index
    of a node for "closest to the lamp", else ``None``.
    """

    node: int
    kind: str
    rank: int = 1
    reference: int | None = None


@dataclass(frozen=True)
class LanguageGraph:
    """The parse of one command. ``target`` indexes the node the person wants (the head noun)."""

    text: str
    nodes: tuple[Node, ...]
    edges: tuple[Edge, ...] = ()
    positionals: tuple[Positional, ...] = ()
    target: int = 0

    @property
    def is_empty(self) -> bool:
        return not self.nodes

    def target_node(self) -> Node:
        return self.nodes[self.target]

    def triplets(self) -> list[tuple[str, str, str]]:
        """(subject, predicate, object) names of every edge, plus (node, "is", attribute)."""
        out = [(self.nodes[e.subject].name, e.predicate, self.nodes[e.object].name) for e in self.edges]
        for n in self.nodes:
            out.extend((n.name, "is", a) for a in n.attributes)
        return out

    def describe(self) -> str:
        """A readable form: "green cup -on-> table"."""
        def label(i: int) -> str:
            n = self.nodes[i]
            return " ".join((*n.attributes, *(f"({m})" for m in n.modifiers), n.name))
        parts = [f"{label(e.subject)} -{e.predicate}-> {label(e.object)}" for e in self.edges]
        if not parts and self.nodes:
            parts.append(label(self.target))
        for p in self.positionals:
            ref = f" to {label(p.reference)}" if p.reference is not None else ""
            parts.append(f"[{p.kind}#{p.rank}{ref} of {label(p.node)}]")
        return "; ".join(parts)
