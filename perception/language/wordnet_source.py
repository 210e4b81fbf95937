"""Where WordNet 3.0 lives and what its database folder holds: :func:`locate_wordnet` (explicit
path, ``$ASSISTANT_WORDNET``, then Debian's ``/usr/share/wordnet`` from the packages
``wordnet-base`` and ``wordnet-sense-index``), the files the project reads, the ``lexnames`` file
Debian leaves out (written from ``lexnames(5WN)``), the key of one database and the format of the
tables derived from it. Read by the deriving (:mod:`perception.language.wordnet_derive`) and the
caching (:mod:`perception.language.wordnet`); imports nothing of the project.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["WordNetError", "locate_wordnet", "lexnames_text", "source_key", "atomic_write", "LEXNAMES",
           "NEEDED", "OPTIONAL", "FORMAT", "DEBIAN_DIR"]

DEBIAN_DIR = Path("/usr/share/wordnet")
FORMAT = "igsg-wordnet/4"          # the derived tables' format: a cache of another format is derived again
NEEDED = ("data.noun", "index.noun", "data.verb", "index.verb", "data.adj", "index.adj",
          "data.adv", "index.adv", "noun.exc", "verb.exc", "adj.exc", "adv.exc")
OPTIONAL = ("index.sense", "cntlist.rev")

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
    missing = [f for f in NEEDED if not (where / f).is_file()]
    if missing:
        how = ("expected a WordNet 3.0 database folder" if explicit else
               "WordNet is not installed: install it with 'apt-get install wordnet-base wordnet-sense-index'"
               " (or set ASSISTANT_WORDNET to a WordNet 3.0 dict folder)")
        raise WordNetError(f"{how}; {where} lacks {', '.join(missing[:3])}")
    return where


def source_key(root: Path) -> dict:
    """What identifies one database folder: its path, and the size and time of ``data.noun``."""
    st = (root / "data.noun").stat()
    return {"path": str(root), "size": st.st_size, "mtime": int(st.st_mtime)}


def atomic_write(path: Path, text: str) -> None:
    """Writes ``text`` to a temporary file beside ``path``, then renames it over ``path``."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
