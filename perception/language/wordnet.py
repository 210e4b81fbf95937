"""WordNet 3.0's tables for object names, derived once and cached: synonyms, kinds ("an armchair
is a kind of chair"), closeness, and ImageNet/WordNet synset ids to lemmas.

The database is located by :func:`perception.language.wordnet_source.locate_wordnet`. What the
assistant needs (noun senses, their lemmas, hypernyms, part holonyms and lexicographer files;
which words are adjectives or verbs) is derived once through nltk
(:mod:`perception.language.wordnet_derive`) and cached in the project's cache folder as one SQLite
file (:mod:`perception.language.wordnet_store`), so a later start opens it in a millisecond and
reads each word when it is first asked about. :func:`load` gives the tables (:class:`WordNet`, from
:mod:`perception.language.wordnet_tables`) or raises; :func:`load_or_none` gives None without
WordNet (or nltk) and logs one line, so that every caller can degrade to "don't know". Who holds
the loaded tables is :class:`perception.language.words.Words`; nothing here is process-wide.
"""
from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path

from perception.language import wordnet_derive
from perception.language.wordnet_source import FORMAT, WordNetError, locate_wordnet, source_key
from perception.language.wordnet_store import StoreError, open_tables, write_tables
from perception.language.wordnet_tables import WordNet

__all__ = ["cache_dir", "derived_path", "load", "load_or_none"]

log = logging.getLogger("perception.language.wordnet")


def cache_dir() -> Path:
    """``$ASSISTANT_CACHE_DIR``, else ``$XDG_CACHE_HOME/igsg-assistant``, else ``~/.cache/igsg-assistant``."""
    explicit = os.environ.get("ASSISTANT_CACHE_DIR")
    if explicit:
        return Path(explicit).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "igsg-assistant"


def derived_path(root: Path, where: Path) -> Path:
    """The cache file of the tables derived from the database at ``root``."""
    key = json.dumps(source_key(root), sort_keys=True) + FORMAT
    return where / f"wordnet-{hashlib.sha1(key.encode()).hexdigest()[:12]}.sqlite"


def load(path: str | os.PathLike | None = None, where: str | os.PathLike | None = None) -> WordNet:
    """The derived tables, from the cache when it is current, else derived and cached (atomic write).
    Raises :class:`WordNetError` when WordNet or nltk is missing."""
    root = locate_wordnet(path)
    folder = Path(where) if where else cache_dir()
    derived = derived_path(root, folder)
    if derived.is_file():
        try:
            return WordNet(open_tables(derived, FORMAT))
        except (OSError, StoreError):
            pass  # a damaged cache is derived again
    folder.mkdir(parents=True, exist_ok=True)
    data = wordnet_derive.derive(root, folder)
    write_tables(data, derived)
    return WordNet(data)


def load_or_none(path: str | os.PathLike | None = None) -> WordNet | None:
    """:func:`load`, or None with one line logged when WordNet is missing or unreadable."""
    try:
        return load(path)
    except WordNetError as exc:
        log.warning("WordNet unavailable, names use the lexicon and embeddings only: %s", exc)
    except Exception as exc:  # an unreadable database must not take the assistant down
        log.warning("WordNet unreadable, names use the lexicon and embeddings only: %s", exc)
    return None
