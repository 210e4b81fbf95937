"""The derived WordNet tables on disk as one SQLite file, read lazily: a start-up opens it in
about a millisecond, and each word or synset is read when first asked for (then kept).

The tables (:mod:`perception.language.wordnet_derive`: 82,115 noun synsets, 117,798 nouns and
their sense counts, 36,442 words' parts of speech, 2,050 plural exceptions) were cached as one
JSON file; reading it took 0.3 s of the interpreter (and held it while the first command was
being answered), although a command asks about a few dozen words. Here every table is a
key -> JSON value table of SQLite (the standard library's), and :func:`open_tables` gives
mappings with the same lookups the in-memory tables have (``in``, ``[]``, ``get``, ``len``), for
:class:`perception.language.wordnet_tables.WordNet`. The file is written whole to a temporary
name and moved into place, and opened read-only; reads from several threads take one lock.
"""
from __future__ import annotations

import json
import os
import sqlite3
import threading
from pathlib import Path
from typing import Any, Iterator

__all__ = ["write_tables", "open_tables", "StoreError"]

_MAPS = ("nouns", "counts", "pos", "noun_exc")     # word -> value
_META = ("format", "source", "lexnames")


class StoreError(ValueError):
    """A table file that cannot be read as one (damaged, truncated, another format)."""


def write_tables(data: dict, path: str | os.PathLike) -> Path:
    """Write the derived tables ``data`` to ``path`` (atomically: a temporary file moved into place)."""
    path = Path(path)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    tmp.unlink(missing_ok=True)
    try:
        con = sqlite3.connect(tmp)
        try:
            con.execute("CREATE TABLE meta (k TEXT PRIMARY KEY, v TEXT NOT NULL)")
            con.executemany("INSERT INTO meta VALUES (?, ?)",
                            [(k, json.dumps(data.get(k, {} if k == "source" else None))) for k in _META])
            con.execute("CREATE TABLE synsets (k INTEGER PRIMARY KEY, v TEXT NOT NULL)")
            con.executemany("INSERT INTO synsets VALUES (?, ?)",
                            ((i, json.dumps(row, separators=(",", ":"))) for i, row in enumerate(data["synsets"])))
            con.execute("CREATE TABLE offsets (k INTEGER PRIMARY KEY, v INTEGER NOT NULL)")
            con.executemany("INSERT OR IGNORE INTO offsets VALUES (?, ?)",
                            ((row[0], i) for i, row in enumerate(data["synsets"])))
            for name in _MAPS:
                con.execute(f"CREATE TABLE {name} (k TEXT PRIMARY KEY, v TEXT NOT NULL) WITHOUT ROWID")
                con.executemany(f"INSERT INTO {name} VALUES (?, ?)",
                                ((k, json.dumps(v, separators=(",", ":"))) for k, v in data.get(name, {}).items()))
            con.commit()
        finally:
            con.close()
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


class _Db:
    """One read-only connection shared by the tables of a file, behind one lock."""

    def __init__(self, path: Path) -> None:
        uri = path.resolve().as_uri() + "?mode=ro&immutable=1"
        self._con = sqlite3.connect(uri, uri=True, check_same_thread=False)
        self._lock = threading.Lock()

    def one(self, sql: str, args: tuple = ()) -> Any:
        with self._lock:
            row = self._con.execute(sql, args).fetchone()
        return None if row is None else row[0]

    def all(self, sql: str) -> list:
        with self._lock:
            return [r[0] for r in self._con.execute(sql).fetchall()]


class _Table(dict):
    """A key -> value table of the file: a dict of the values read so far, which reads (and
    decodes) a value the first time it is asked for; a key once found missing is not asked again.
    Hits are plain dict lookups (a command on a photo makes hundreds of thousands)."""

    def __init__(self, db: _Db, name: str) -> None:
        super().__init__()
        self._db, self._name = db, name
        self._get = f"SELECT v FROM {name} WHERE k = ?"
        self._missing: set = set()
        self._len: int | None = None

    def __missing__(self, key):
        if key in self._missing or not isinstance(key, (str, int)):
            raise KeyError(key)
        raw = self._db.one(self._get, (key,))
        if raw is None:
            self._missing.add(key)
            raise KeyError(key)
        value = raw if self._name == "offsets" else json.loads(raw)
        dict.__setitem__(self, key, value)
        return value

    def __contains__(self, key) -> bool:
        if dict.__contains__(self, key):
            return True
        try:
            self[key]
        except KeyError:
            return False
        return True

    def get(self, key, default=None):
        try:
            return self[key]
        except KeyError:
            return default

    def __len__(self) -> int:
        if self._len is None:
            self._len = int(self._db.one(f"SELECT count(*) FROM {self._name}"))
        return self._len

    def __bool__(self) -> bool:
        return len(self) > 0

    def __iter__(self) -> Iterator:
        return iter(self._db.all(f"SELECT k FROM {self._name} ORDER BY k"))


class _Rows(_Table):
    """The synset rows by row number, as the in-memory list is indexed."""

    def __missing__(self, index):
        if isinstance(index, int) and index < 0:
            return self[index + len(self)]
        return super().__missing__(index)

    def __iter__(self) -> Iterator:
        return (self[i] for i in range(len(self)))


def open_tables(path: str | os.PathLike, expected_format: str) -> dict:
    """The tables of the file at ``path`` as the mappings :class:`WordNet` reads (``offsets``:
    synset offset -> row); :class:`StoreError` when it is not such a file of ``expected_format``."""
    path = Path(path)
    try:
        db = _Db(path)
        meta = {k: json.loads(v) for k, v in
                ((k, db.one("SELECT v FROM meta WHERE k = ?", (k,))) for k in _META) if v is not None}
        if meta.get("format") != expected_format:
            raise StoreError(f"expected WordNet tables of format {expected_format}, got {meta.get('format')!r}: {path}")
        data: dict = {**meta, "synsets": _Rows(db, "synsets"), "offsets": _Table(db, "offsets")}
        for name in _MAPS:
            data[name] = _Table(db, name)
        len(data["synsets"])       # a file missing a table fails here, not at the first lookup
    except sqlite3.Error as exc:
        raise StoreError(f"expected a WordNet table file, got {exc}: {path}") from None
    return data
