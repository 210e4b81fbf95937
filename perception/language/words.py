"""The words the parser and the matcher read, in one object (:class:`Words`): WordNet's tables
beside the lexicon (:mod:`perception.language.lexicon`) and the parser's word lists
(:mod:`perception.language.word_lists`, data read once from ``data/*.tsv``).

A :class:`Words` is built once and handed to whoever reads words: :func:`perception.language.parser.parse`,
the tagger, chunker and spelling under it, the matcher's ``Similarity`` and the second look. The
lexicon and the word lists are constants of the package, the same for every :class:`Words`; what
differs is WordNet: loaded from a database folder, or absent (then every WordNet question answers
"don't know" and one line is logged). :meth:`Words.load` does not read anything until the tables
are first wanted, or :meth:`Words.preload` starts reading them in a background thread (start-up
does not wait for them); the first reader waits.

:func:`default_words` is the one place that builds the default :class:`Words` (WordNet located as
:func:`perception.language.wordnet_source.locate_wordnet` says); entry points that are not handed
one use it.
"""
from __future__ import annotations

import functools
import os
import threading
from typing import Callable

from perception.language import lexicon, word_lists
from perception.language import wordnet as wordnet_cache
from perception.language.wordnet_tables import WordNet

__all__ = ["Words", "default_words"]


class Words:
    """The lexicon, the word lists and WordNet's tables (``wordnet``: None without WordNet).

    ``Words(tables)`` holds tables already loaded (or ``Words(None)``: none); :meth:`load` reads
    them on first use."""

    lexicon = lexicon          # the project's names, synonyms, colours and predicates
    lists = word_lists         # the parser's word lists

    def __init__(self, wordnet: WordNet | None = None) -> None:
        self._tables = wordnet
        self._load: Callable[[], WordNet | None] | None = None
        self._lock = threading.Lock()

    @classmethod
    def load(cls, wordnet_path: str | os.PathLike | None = None) -> "Words":
        """Words whose WordNet is read from ``wordnet_path`` (else located as usual) when first
        wanted; a missing or unreadable database gives no tables and one line logged."""
        words = cls(None)
        words._load = functools.partial(wordnet_cache.load_or_none, wordnet_path)
        return words

    @property
    def wordnet(self) -> WordNet | None:
        """WordNet's tables, or None without WordNet; waits while they are being read."""
        if self._load is None:
            return self._tables
        with self._lock:
            if self._load is not None:
                self._tables, self._load = self._load(), None
        return self._tables

    def preload(self) -> None:
        """Read WordNet's tables in a background thread (nothing to do when they are read)."""
        if self._load is not None:
            threading.Thread(target=lambda: self.wordnet, name="wordnet", daemon=True).start()


@functools.lru_cache(maxsize=1)
def default_words() -> Words:
    """The default :class:`Words` of this process, built on first call (WordNet read on first use)."""
    return Words.load()
