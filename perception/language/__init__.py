"""The language wing: words to a language scene graph.

Owns the tokeniser and tagger (``tagger``, its context rules ``tag_context``, tokens ``tokens``),
the noun-phrase chunker (``chunker``), the graph builder and :func:`parse` (``parser``), the
words they read as one object (``words``: :class:`Words`, :func:`default_words`), the lexicon and
predicate groups (``lexicon``, ``predicates``), WordNet (``wordnet_source`` locates the database,
``wordnet_derive`` derives its tables through nltk, ``wordnet`` caches and loads them,
``wordnet_tables`` reads them), spelling repair (``spelling``), the word lists (``word_lists``,
data in ``data/*.tsv``) and closed-class vocabulary (``vocabulary``).

It may import :mod:`perception.language_graph` and the standard library (nltk only to derive
WordNet's tables); never the vision wing, the dialogue or the assistant.
"""
from perception.language.parser import parse
from perception.language.words import Words, default_words

__all__ = ["parse", "Words", "default_words"]
