"""numpy's BLAS on one thread, for every model the process runs in numpy.

Two models do their arithmetic in numpy: the sentence encoder (dialogue/grounding/encoder.py) and
Whisper's log-mel features (audio/whisper_decode.py). OpenBLAS splits a matrix product
differently with one thread than with two, so the last bits of a result depend on the thread
count; Whisper's int8 encoder turns those bits into another beam now and then ("run bottle"
against "at wine bottle", 0.8 nats apart). When only the sentence model set one thread, what a
clip was heard as depended on whether that model had loaded yet, which the disk embedding cache
decides: a recorded session was not repeatable. Each model calls :func:`one_blas_thread` before
its first product, so every computation runs on one thread. It costs nothing measurable: the
features of a 2 s clip take 1.5 ms on one thread and 2.1 ms on two, of 30 s 14.8 and 13.9 ms, and
the sentence encoder's short phrases ran 3-10x slower with two threads on a busy 2-core machine.

Skipped when ``$OPENBLAS_NUM_THREADS`` or ``$OMP_NUM_THREADS`` says otherwise (then that setting
holds from the start, as repeatable) or the library is not numpy's own.
"""
from __future__ import annotations

import ctypes
import os
import threading
from pathlib import Path

__all__ = ["one_blas_thread"]

_DONE = threading.Event()
_LOCK = threading.Lock()
_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads", "openblas_set_num_threads")


def one_blas_thread() -> bool:
    """Put numpy's OpenBLAS on one thread, once per process; True when it was set (now or before)."""
    if _DONE.is_set():
        return True
    with _LOCK:
        if _DONE.is_set():
            return True
        if os.environ.get("OPENBLAS_NUM_THREADS") or os.environ.get("OMP_NUM_THREADS"):
            return False
        import numpy as np  # heavy: only with a model

        libs = Path(np.__file__).resolve().parent.parent / "numpy.libs"
        for lib in sorted(libs.glob("libscipy_openblas*.so")):
            try:
                blas = ctypes.CDLL(str(lib))
            except OSError:
                continue
            for name in _SETTERS:
                setter = getattr(blas, name, None)
                if setter is not None:
                    setter(1)
                    _DONE.set()
                    return True
        return False
