"""The language wing: words to a language scene graph.

Owns the tokeniser and tagger (``tagger``), the noun-phrase chunker (``chunker``), the graph
builder and :func:`parse` (``parser``), the lexicon and predicate groups (``lexicon``,
``predicates``), WordNet's tables (``wordnet``, ``wordnet_tables``, ``wordnet_derive``), spelling
repair (``spelling``), the word lists (``word_lists``) and closed-class vocabulary (``vocabulary``).

It may import :mod:`perception.language_graph` and the standard library (nltk only to derive
WordNet's tables); never the vision wing, the dialogue or the assistant.
"""
from perception.language.parser import parse

__all__ = ["parse"]
