"""The word lists' files: ``perception/language/data/*.tsv``, shipped with the package.

Each row is ``list, entry, value, source``: the list it belongs to, the word or phrase, what it
stands for where a list maps (a preposition's predicate, a positional kind; else empty), and
where it comes from (``general``: general knowledge of English; ``grammar``: a grammar rule;
``issue N``: added for issue N). Lines starting with ``#`` are comments; the first other line
names the columns. Read by :mod:`perception.language.word_lists` and
:mod:`perception.language.vocabulary`; imports nothing of the project.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["DATA_DIR", "SOURCES", "read_rows"]

DATA_DIR = Path(__file__).resolve().parent / "data"
SOURCES = ("general", "grammar")     # or "issue N"


def read_rows(name: str, folder: Path = DATA_DIR) -> dict[str, list[tuple[str, str, str]]]:
    """The rows of ``folder/name.tsv`` by list: ``{list: [(entry, value, source), ...]}`` in file
    order. A row without four tab-separated fields or with another source is refused, with its line."""
    out: dict[str, list[tuple[str, str, str]]] = {}
    path = folder / f"{name}.tsv"
    lines = path.read_text(encoding="utf-8").splitlines()
    for n, line in enumerate(lines, 1):
        if not line or line.startswith("#") or line.startswith("list\t"):
            continue
        fields = line.split("\t")
        if len(fields) != 4 or not fields[1] or not (fields[3] in SOURCES or fields[3].startswith("issue ")):
            raise ValueError(f"{path}:{n}: expected list, entry, value, source (general, grammar or issue N), "
                             f"got {line!r}")
        out.setdefault(fields[0], []).append((fields[1], fields[2], fields[3]))
    return out
