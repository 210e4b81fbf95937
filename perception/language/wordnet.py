"""WordNet 3.0's tables for object names, derived once and cached: synonyms, kinds ("an armchair
is a kind of chair"), closeness, and ImageNet/WordNet synset ids to lemmas.

The database is located by :func:`perception.language.wordnet_source.locate_wordnet`. What the
assistant needs (noun senses, their lemmas, hypernyms, part holonyms and lexicographer files;
which words are adjectives or verbs) is derived once through nltk
(:mod:`perception.language.wordnet_derive`) and cached as JSON in the project's cache folder, so a
later start reads one file (about 0.3 s). :func:`load` gives the tables (:class:`WordNet`, from
:mod:`perception.language.wordnet_tables`) or raises; :func:`load_or_none` gives None without
WordNet (or nltk) and logs one line, so that every caller can degrade to "don't know". Who holds
the loaded tables is :class:`perception.language.words.Words`; nothing here is process-wide.
"""
from __future__ import annotations

import gc
import hashlib
import json
import logging
import os
from pathlib import Path

from perception.language import wordnet_derive
from perception.language.wordnet_source import FORMAT, WordNetError, atomic_write, locate_wordnet, source_key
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
    return where / f"wordnet-{hashlib.sha1(key.encode()).hexdigest()[:12]}.json"


def load(path: str | os.PathLike | None = None, where: str | os.PathLike | None = None) -> WordNet:
    """The derived tables, from the cache when it is current, else derived and cached (atomic write).
    Raises :class:`WordNetError` when WordNet or nltk is missing."""
    root = locate_wordnet(path)
    folder = Path(where) if where else cache_dir()
    derived = derived_path(root, folder)
    if derived.is_file():
        try:
            data = _read_json(derived)
            if data.get("format") == FORMAT:
                return WordNet(data)
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache is derived again
    folder.mkdir(parents=True, exist_ok=True)
    data = wordnet_derive.derive(root, folder)
    atomic_write(derived, json.dumps(data, separators=(",", ":")))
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


def _read_json(path: Path) -> dict:
    """The cached tables; the cyclic garbage collector is paused meanwhile (it would walk the
    hundreds of thousands of new lists again and again: 2-3x the time of the parse)."""
    text = path.read_text(encoding="utf-8")
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        return json.loads(text)
    finally:
        if was_enabled:
            gc.enable()
