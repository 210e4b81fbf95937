"""WAV in and out: any WAV (rate, channels, 8/16/24/32-bit, float) -> 16 kHz mono float32.

Everything the recognisers see goes through :func:`load_wav` or :func:`to_mono_16k`; a file
that is not a readable WAV raises :class:`AudioError` with one line naming the file.
"""
from __future__ import annotations

from math import gcd
from pathlib import Path

import numpy as np

__all__ = ["AudioError", "TARGET_RATE_HZ", "load_wav", "to_mono_16k", "write_wav", "pad_silence"]

TARGET_RATE_HZ = 16000


class AudioError(ValueError):
    """A file or buffer that cannot be used as audio; the message is one line naming the file."""


def _first_bytes(path: Path, n: int = 12) -> bytes:
    try:
        with path.open("rb") as fh:
            return fh.read(n)
    except OSError:
        return b""


def _describe(head: bytes, size: int) -> str:
    if size == 0:
        return "an empty file"
    if head[:4] == b"RIFF" and head[8:12] == b"WAVE":
        return "a truncated or damaged WAV"
    if head[:4] in (b"fLaC", b"OggS") or head[:3] == b"ID3":
        return f"another audio format ({head[:4]!r})"
    if all(32 <= b < 127 or b in (9, 10, 13) for b in head):
        return "a text file"
    return f"{size} bytes of something else"


def load_wav(path: str | Path) -> np.ndarray:
    """Read a WAV file as 16 kHz mono float32 in [-1, 1].

    Raises :class:`AudioError` ("expected a WAV file, got ... : <path>") for a missing, empty,
    truncated or non-WAV file, and for one with no samples.
    """
    import soundfile as sf

    p = Path(path)
    if not p.is_file():
        raise AudioError(f"expected a WAV file, got no file at {p}")
    size = p.stat().st_size
    head = _first_bytes(p)
    if size < 44 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
        raise AudioError(f"expected a WAV file, got {_describe(head, size)}: {p}")
    try:
        data, rate = sf.read(str(p), dtype="float32", always_2d=True)
    except Exception as exc:  # soundfile raises LibsndfileError / RuntimeError / TypeError
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise AudioError(f"expected a WAV file, got {_describe(head, size)} ({reason}): {p}") from None
    if data.shape[0] == 0:
        raise AudioError(f"expected a WAV file with samples, got 0 samples: {p}")
    return to_mono_16k(data, int(rate))


def to_mono_16k(samples: np.ndarray, rate_hz: int) -> np.ndarray:
    """Mix down to mono (mean of channels; a 2-D array is frames x channels) and resample to
    16 kHz with a polyphase filter. Integer input is scaled to [-1, 1]."""
    if not isinstance(rate_hz, (int, np.integer)) or rate_hz <= 0:
        raise AudioError(f"expected a positive integer sample rate, got {rate_hz!r}")
    a = np.asarray(samples)
    if a.dtype.kind in "iu":
        info = np.iinfo(a.dtype)
        mid = (int(info.max) + int(info.min) + 1) / 2.0
        a = (a.astype(np.float64) - mid) / (info.max - mid + 1)
    a = a.astype(np.float32, copy=False)
    if a.ndim == 2:
        a = a.mean(axis=1) if a.shape[1] > 1 else a[:, 0]
    elif a.ndim != 1:
        raise AudioError(f"expected 1-D or 2-D samples, got shape {a.shape}")
    if rate_hz != TARGET_RATE_HZ and a.size:
        from scipy.signal import resample_poly

        g = gcd(int(rate_hz), TARGET_RATE_HZ)
        a = resample_poly(a, TARGET_RATE_HZ // g, int(rate_hz) // g).astype(np.float32)
    return np.ascontiguousarray(np.clip(a, -1.0, 1.0), dtype=np.float32)


def pad_silence(samples: np.ndarray, pad_s: float = 0.3, rate_hz: int = TARGET_RATE_HZ) -> np.ndarray:
    """``pad_s`` seconds of silence before and after (whisper and VAD miss tightly cut clips)."""
    n = int(round(pad_s * rate_hz))
    if n <= 0:
        return samples
    z = np.zeros(n, dtype=np.float32)
    return np.concatenate([z, np.asarray(samples, dtype=np.float32), z])


def write_wav(path: str | Path, samples: np.ndarray, rate_hz: int = TARGET_RATE_HZ,
              subtype: str = "PCM_16") -> Path:
    """Write float samples in [-1, 1] (or an integer array) as a WAV file; returns the path."""
    import soundfile as sf

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    sf.write(str(p), np.asarray(samples), int(rate_hz), subtype=subtype, format="WAV")
    return p
