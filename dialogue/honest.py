"""Honest words for a noun the assistant cannot recognise at all (no detector class, no classifier
class, nothing in the lexicon): say so instead of "I can't see a heater", which would suggest it
looked for one. Kept apart from the question wording so the dialogue can change around it."""
from __future__ import annotations

from perception.language.vocabulary import with_article as _a

__all__ = ["unknown_noun_text"]


def unknown_noun_text(text: str, noun: str) -> str:
    """ "I can't see a heater. I can see: ..." -> "I don't know what a heater looks like yet; I can
    see: ..."; "I can't see a heater. Do you mean ...?" -> "I don't know what a heater looks like
    yet. Do you mean ...?"; any other text is returned as it is."""
    said = f"I can't see {_a(noun)}."
    if not text.startswith(said):
        return text
    rest = text[len(said):].lstrip()
    honest = f"I don't know what {_a(noun)} looks like yet"
    if not rest:
        return honest + "."
    return f"{honest}; {rest}" if rest.startswith("I can see:") else f"{honest}. {rest}"
