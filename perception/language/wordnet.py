"""WordNet 3.0 for object names: synonyms, kinds ("an armchair is a kind of chair"), closeness,
and ImageNet/WordNet synset ids to lemmas.

Located by :func:`locate_wordnet` (explicit path, ``$ASSISTANT_WORDNET``, then Debian's
``/usr/share/wordnet`` from the packages ``wordnet-base`` and ``wordnet-sense-index``). The
database is read once through nltk's ``WordNetCorpusReader`` from a copy in the project's cache
folder (nltk reads only from folders on ``nltk.data.path``, and wants the ``lexnames`` file that
Debian leaves out; the project writes it from ``lexnames(5WN)``). What the assistant needs (noun
senses, their lemmas, hypernyms, part holonyms and lexicographer files; which words are adjectives
or verbs) is derived once (:mod:`perception.language.wordnet_derive`) and cached as JSON next to it, so a
later start reads one file (about 0.3 s), in a background thread when :func:`preload` is called.
The tables themselves (:class:`WordNet`, re-exported here) are in :mod:`perception.language.wordnet_tables`;
this module locates, derives, caches and loads them and holds the process-wide instance (:func:`get`).

Without WordNet (or nltk) every function answers "don't know" (empty sets, ``False``, ``0.0``)
and one line is logged; nothing raises.
"""
from __future__ import annotations

import gc
import hashlib
import json
import logging
import os
import tempfile
import threading
from pathlib import Path

from perception.language.wordnet_tables import THING_FILES, WordNet  # noqa: F401  (the tables; re-exported)

__all__ = [
    "WordNet", "WordNetError", "locate_wordnet", "cache_dir", "load", "get", "preload", "reset",
    "available", "synonyms", "is_kind_of", "kin", "closeness", "hypernyms", "is_noun", "parts_of_speech",
    "noun_lemma", "lemmas_of", "wholes", "LEXNAMES",
]

log = logging.getLogger("perception.language.wordnet")

DEBIAN_DIR = Path("/usr/share/wordnet")
_FORMAT = "igsg-wordnet/4"
_NEEDED = ("data.noun", "index.noun", "data.verb", "index.verb", "data.adj", "index.adj",
           "data.adv", "index.adv", "noun.exc", "verb.exc", "adj.exc", "adv.exc")
_OPTIONAL = ("index.sense", "cntlist.rev")

# lexnames(5WN): file number, lexicographer file, syntactic category (1 noun, 2 verb, 3 adj, 4 adv)
LEXNAMES: tuple[str, ...] = (
    "adj.all", "adj.pert", "adv.all", "noun.Tops", "noun.act", "noun.animal", "noun.artifact",
    "noun.attribute", "noun.body", "noun.cognition", "noun.communication", "noun.event", "noun.feeling",
    "noun.food", "noun.group", "noun.location", "noun.motive", "noun.object", "noun.person",
    "noun.phenomenon", "noun.plant", "noun.possession", "noun.process", "noun.quantity", "noun.relation",
    "noun.shape", "noun.state", "noun.substance", "noun.time", "verb.body", "verb.change",
    "verb.cognition", "verb.communication", "verb.competition", "verb.consumption", "verb.contact",
    "verb.creation", "verb.emotion", "verb.motion", "verb.perception", "verb.possession", "verb.social",
    "verb.stative", "verb.weather", "adj.ppl",
)
_CATEGORY = {"adj": 3, "adv": 4, "noun": 1, "verb": 2}


class WordNetError(RuntimeError):
    """WordNet cannot be found or read; the message says how to install it."""


def lexnames_text() -> str:
    """The ``lexnames`` file as WordNet 3.0 ships it: number, name, category, tab separated."""
    return "".join(f"{i:02d}\t{name}\t{_CATEGORY[name.split('.')[0]]}\n" for i, name in enumerate(LEXNAMES))


def locate_wordnet(path: str | os.PathLike | None = None) -> Path:
    """Explicit path, then ``$ASSISTANT_WORDNET``, then ``/usr/share/wordnet`` (Debian)."""
    explicit = path or os.environ.get("ASSISTANT_WORDNET")
    where = Path(explicit).expanduser() if explicit else DEBIAN_DIR
    missing = [f for f in _NEEDED if not (where / f).is_file()]
    if missing:
        how = ("expected a WordNet 3.0 database folder" if explicit else
               "WordNet is not installed: install it with 'apt-get install wordnet-base wordnet-sense-index'"
               " (or set ASSISTANT_WORDNET to a WordNet 3.0 dict folder)")
        raise WordNetError(f"{how}; {where} lacks {', '.join(missing[:3])}")
    return where


def cache_dir() -> Path:
    """``$ASSISTANT_CACHE_DIR``, else ``$XDG_CACHE_HOME/igsg-assistant``, else ``~/.cache/igsg-assistant``."""
    explicit = os.environ.get("ASSISTANT_CACHE_DIR")
    if explicit:
        return Path(explicit).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "igsg-assistant"


# --- loading and deriving ------------------------------------------------------------------------------
def _source_key(root: Path) -> dict:
    st = (root / "data.noun").stat()
    return {"path": str(root), "size": st.st_size, "mtime": int(st.st_mtime)}


def _derived_path(root: Path, where: Path) -> Path:
    key = json.dumps(_source_key(root), sort_keys=True) + _FORMAT
    return where / f"wordnet-{hashlib.sha1(key.encode()).hexdigest()[:12]}.json"


def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load(path: str | os.PathLike | None = None, where: str | os.PathLike | None = None) -> WordNet:
    """The derived tables, from the cache when it is current, else derived and cached (atomic write).
    Raises :class:`WordNetError` when WordNet or nltk is missing."""
    root = locate_wordnet(path)
    folder = Path(where) if where else cache_dir()
    derived = _derived_path(root, folder)
    if derived.is_file():
        try:
            data = _read_json(derived)
            if data.get("format") == _FORMAT:
                return WordNet(data)
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache is derived again
    folder.mkdir(parents=True, exist_ok=True)
    from perception.language.wordnet_derive import derive    # nltk and the database: only when there is no cache

    data = derive(root, folder)
    _atomic_write(derived, json.dumps(data, separators=(",", ":")))
    return WordNet(data)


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


# --- the process-wide instance ---------------------------------------------------------------------------
_STATE: dict[str, object] = {}
_LOCK = threading.Lock()


def get() -> WordNet | None:
    """The process-wide WordNet (loaded on first use), or None without WordNet (logged once)."""
    if "wn" in _STATE:
        return _STATE["wn"]  # type: ignore[return-value]
    with _LOCK:
        if "wn" not in _STATE:
            try:
                _STATE["wn"] = load()
            except WordNetError as exc:
                log.warning("WordNet unavailable, names use the lexicon and embeddings only: %s", exc)
                _STATE["wn"] = None
            except Exception as exc:  # an unreadable database must not take the assistant down
                log.warning("WordNet unreadable, names use the lexicon and embeddings only: %s", exc)
                _STATE["wn"] = None
    return _STATE["wn"]  # type: ignore[return-value]


def preload() -> None:
    """Load the process-wide WordNet in a background thread (start-up does not wait for it)."""
    if "wn" not in _STATE:
        threading.Thread(target=get, name="wordnet", daemon=True).start()


def reset() -> None:
    """Forget the process-wide instance (tests; after changing ``$ASSISTANT_WORDNET``)."""
    with _LOCK:
        _STATE.clear()


def available() -> bool:
    return get() is not None


def synonyms(noun: str) -> frozenset[str]:
    wn = get()
    return wn.synonyms(noun) if wn else frozenset()


def is_kind_of(noun: str, other: str) -> bool:
    wn = get()
    return wn.is_kind_of(noun, other) if wn else False


def kin(a: str, b: str) -> bool:
    wn = get()
    return wn.kin(a, b) if wn else False


def closeness(a: str, b: str) -> float:
    wn = get()
    return wn.closeness(a, b) if wn else 0.0


def hypernyms(noun: str) -> tuple[str, ...]:
    wn = get()
    return wn.hypernyms(noun) if wn else ()


def is_noun(word: str) -> bool:
    wn = get()
    return wn.is_noun(word) if wn else False


def parts_of_speech(word: str) -> str:
    wn = get()
    return wn.parts_of_speech(word) if wn else ""


def noun_lemma(word: str) -> str | None:
    wn = get()
    return wn.noun_lemma(word) if wn else None


def wholes(noun: str) -> tuple[str, ...]:
    wn = get()
    return wn.wholes(noun) if wn else ()


def lemmas_of(synset_id: str | int) -> tuple[str, ...]:
    wn = get()
    return wn.lemmas_of(synset_id) if wn else ()
