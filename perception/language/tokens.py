"""The tagged token (:class:`Tok`) the tagger gives, the context rules re-tag, and the chunker
and graph builder read. Imports nothing of the project."""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Tok"]


@dataclass(frozen=True)
class Tok:
    """One tagged token; ``kind`` is NOUN, ADJ, DET, NUM, ORD, POSW, PREP, POS, DIR, REF, VERB, AUX, REL, CONJ,
    NEG, PRON, ME, POSS or ADV (and, before the context rules, THAT, ONE, SIDE, ING, ED, VERBS or VERBC)."""

    kind: str
    text: str
    extra: str = ""      # positional kind, or predicate text of a preposition
    rank: int = 1
