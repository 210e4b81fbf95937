"""A persistent embedding cache on disk, so a command whose words were seen before is answered
while the sentence model is still loading (importing sentence-transformers takes seconds).

One file per model, ``$XDG_CACHE_HOME/igsg-assistant/embeddings-<model key>.npz`` (``~/.cache``
by default; ``$ASSISTANT_EMBEDDING_CACHE`` names another folder, or ``off``). The key hashes the
model's directory and the size and time of its weight and config files, and the file records it
again, so another model never reads these vectors. Texts and their float32 vectors are written
together to a temporary file that replaces the old one (atomic); at most ``max_entries`` are
kept, the most recently added last. A missing, foreign or damaged file is an empty cache; a
failed write leaves the old file and turns the cache off for the process, silently (a cache).
"""
from __future__ import annotations

import hashlib
import os
import tempfile
import threading
import time
from pathlib import Path
from typing import Iterable

import numpy as np

__all__ = ["DiskEmbeddingCache", "cache_folder", "model_key", "FORMAT"]

FORMAT = "igsg-embeddings/1"
DEFAULT_MAX_ENTRIES = 20_000          # 384-d float32: about 31 MB on disk at the bound


def cache_folder() -> Path | None:
    """Where caches live, or None when ``$ASSISTANT_EMBEDDING_CACHE`` is ``off``/``0``/empty."""
    explicit = os.environ.get("ASSISTANT_EMBEDDING_CACHE")
    if explicit is not None:
        if explicit.strip().lower() in ("", "0", "off", "no", "false"):
            return None
        return Path(explicit).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "igsg-assistant"


def model_key(model_path: str) -> str:
    """A short hash naming one model: its resolved folder and its files' sizes and times."""
    p = Path(model_path)
    parts = [str(p.resolve()) if p.exists() else model_path, FORMAT]
    for name in ("config.json", "modules.json", "model.safetensors", "pytorch_model.bin", "tokenizer.json"):
        f = p / name
        try:
            st = f.stat()
            parts.append(f"{name}:{st.st_size}:{st.st_mtime_ns}")
        except OSError:
            continue
    return hashlib.sha1("\n".join(parts).encode("utf-8", "replace")).hexdigest()[:16]


class DiskEmbeddingCache:
    """``get(texts)`` returns the vectors it holds; ``put(texts, vectors)`` adds and saves
    (at most every ``save_every_s`` seconds, and at :meth:`flush`)."""

    def __init__(self, model_path: str, folder: Path | None = None, max_entries: int = DEFAULT_MAX_ENTRIES,
                 save_every_s: float = 2.0) -> None:
        self.key = model_key(model_path)
        folder = cache_folder() if folder is None else folder
        self.path = folder / f"embeddings-{self.key}.npz" if folder is not None else None
        self.max_entries = max_entries
        self.save_every_s = save_every_s
        self._rows: dict[str, int] = {}
        self._matrix = np.zeros((0, 0), np.float32)
        self._new: dict[str, np.ndarray] = {}
        self._loaded_mtime: int | None = None
        self._last_save = 0.0
        self._lock = threading.Lock()
        self.enabled = self.path is not None
        self.load_error: str | None = None
        self._load()

    def __len__(self) -> int:
        return len(self._rows) + sum(1 for t in self._new if t not in self._rows)

    # --- reading ------------------------------------------------------------------------------
    def _read(self) -> tuple[list[str], np.ndarray, int] | None:
        if self.path is None:
            return None
        try:
            mtime = self.path.stat().st_mtime_ns
            with np.load(self.path, allow_pickle=False) as z:
                if str(z["format"]) != FORMAT or str(z["key"]) != self.key:
                    return None
                texts = [str(t) for t in z["texts"]]
                vectors = np.asarray(z["vectors"], dtype=np.float32)
        except FileNotFoundError:
            return None
        except Exception as exc:  # damaged, truncated, foreign: an empty cache
            self.load_error = f"{type(exc).__name__}: {exc}"
            return None
        if vectors.ndim != 2 or vectors.shape[0] != len(texts) or not np.isfinite(vectors).all():
            self.load_error = "inconsistent file"
            return None
        return texts, vectors, mtime

    def _load(self) -> None:
        got = self._read()
        if got is None:
            return
        texts, vectors, mtime = got
        self._rows = {t: i for i, t in enumerate(texts)}
        self._matrix = vectors
        self._loaded_mtime = mtime

    def get(self, texts: Iterable[str]) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        for t in texts:
            v = self._new.get(t)
            if v is None:
                i = self._rows.get(t)
                if i is None:
                    continue
                v = self._matrix[i].copy()
            out[t] = v
        return out

    # --- writing ------------------------------------------------------------------------------
    def put(self, texts: Iterable[str], vectors: Iterable[np.ndarray]) -> None:
        if not self.enabled:
            return
        for t, v in zip(texts, vectors):
            v = np.asarray(v, dtype=np.float32)
            if np.isfinite(v).all() and _storable(t):
                self._new[t] = v
        if self._new and time.monotonic() - self._last_save >= self.save_every_s:
            self.flush()

    def flush(self) -> bool:
        """Write what is new (merged with what another process saved meanwhile); True if written."""
        with self._lock:
            if not self.enabled or not self._new or self.path is None:
                return False
            texts = list(self._rows)
            matrix = self._matrix
            try:
                mtime = self.path.stat().st_mtime_ns
            except OSError:
                mtime = None
            if mtime is not None and mtime != self._loaded_mtime:  # another process wrote it
                got = self._read()
                if got is not None:
                    texts, matrix, _ = got
            keep = [t for t in texts if t not in self._new]
            rows = {t: i for i, t in enumerate(texts)}
            new_texts = list(self._new)
            dim = next(iter(self._new.values())).shape[0]
            old = matrix[[rows[t] for t in keep]] if keep and matrix.ndim == 2 and matrix.shape[1] == dim \
                else np.zeros((0, dim), np.float32)
            if old.shape[0] != len(keep):
                keep = []
            all_texts = keep + new_texts
            all_vectors = np.vstack([old, np.stack([self._new[t] for t in new_texts])]) if keep else \
                np.stack([self._new[t] for t in new_texts])
            if len(all_texts) > self.max_entries:  # the oldest go first
                all_texts = all_texts[-self.max_entries:]
                all_vectors = all_vectors[-self.max_entries:]
            try:
                self._write(all_texts, all_vectors)
            except (OSError, ValueError) as exc:
                self.enabled = False  # read-only or full: keep the old file, stop trying
                self.load_error = f"cannot write {self.path}: {getattr(exc, 'strerror', None) or exc}"
                return False
            self._rows = {t: i for i, t in enumerate(all_texts)}
            self._matrix = all_vectors.astype(np.float32, copy=False)
            self._new.clear()
            self._last_save = time.monotonic()
            try:
                self._loaded_mtime = self.path.stat().st_mtime_ns
            except OSError:
                self._loaded_mtime = None
            return True

    def _write(self, texts: list[str], vectors: np.ndarray) -> None:
        assert self.path is not None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".embeddings-", suffix=".npz.tmp", dir=str(self.path.parent))
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, format=np.array(FORMAT), key=np.array(self.key), texts=np.array(texts, dtype=str),
                         vectors=np.asarray(vectors, dtype=np.float32))
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise


def _storable(text: str) -> bool:
    """Short valid-Unicode text only (a cache of words and labels, not of whole paragraphs)."""
    if not text or len(text) > 200 or "\x00" in text:
        return False
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True
