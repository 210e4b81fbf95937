"""WAV in and out: any WAV (rate, channels, 8/16/24/32-bit, float) -> 16 kHz mono float32.

Everything the recognisers see goes through :func:`load_wav` or :func:`to_mono_16k`; a file
that is not a readable WAV raises :class:`AudioError` with one line naming the file.
"""
from __future__ import annotations

import stat
from fractions import Fraction
from math import gcd
from pathlib import Path

import numpy as np
import soundfile as sf

from audio.resample import resample_poly

__all__ = ["AudioError", "TARGET_RATE_HZ", "MIN_RATE_HZ", "MAX_RATE_HZ", "MAX_DURATION_S", "load_wav", "to_mono_16k", "write_wav", "pad_silence"]

TARGET_RATE_HZ = 16000
MIN_RATE_HZ = 1000            # below this nothing is speech (and resampling up would explode)
MAX_RATE_HZ = 768000
MAX_DURATION_S = 600.0        # a command or a reply; longer recordings are refused before decoding
MAX_SAMPLES = 30_000_000      # frames x channels (120 MB as float32): 600 s of 48 kHz mono, or 10 min of stereo at 25 kHz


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
    p = Path(path)
    try:
        if "\x00" in str(p):
            raise ValueError("a NUL character in the name")
        is_file = p.is_file()
        size = p.stat().st_size if is_file else 0
    except (OSError, ValueError) as exc:
        raise AudioError(f"expected a WAV file, got an unusable path ({getattr(exc, 'strerror', None) or exc}): "
                         f"{str(p)[:200]!r}") from None
    if not is_file:
        raise AudioError(f"expected a WAV file, got no file at {p}")
    head = _first_bytes(p)
    if size < 44 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
        raise AudioError(f"expected a WAV file, got {_describe(head, size)}: {p}")
    if not p.is_file() or not _regular(p):
        raise AudioError(f"expected a WAV file, got a FIFO or device: {p}")
    try:
        info = sf.info(str(p))
        _check_bounds(int(info.samplerate), int(info.frames), int(info.channels), str(p))
        data, rate = sf.read(str(p), dtype="float32", always_2d=True)
    except AudioError:
        raise
    except Exception as exc:  # soundfile raises LibsndfileError / RuntimeError / TypeError
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise AudioError(f"expected a WAV file, got {_describe(head, size)} ({reason}): {p}") from None
    if data.shape[0] == 0:
        raise AudioError(f"expected a WAV file with samples, got 0 samples: {p}")
    return to_mono_16k(data, int(rate))


MAX_RESAMPLE_FACTOR = 1000   # the polyphase filter grows with the factors: 767999 Hz exactly would need 16000/767999


def resample_factors(rate_hz: int) -> tuple[int, int]:
    """``(up, down)`` for ``rate_hz`` -> 16 kHz: exact when the factors are small (44100 Hz:
    160/441), else the nearest ratio with factors of at most ``MAX_RESAMPLE_FACTOR`` (an odd rate
    such as 44101 Hz is then off by a few parts per million, inaudible to a recogniser) so the
    filter, its time and its memory stay small."""
    g = gcd(rate_hz, TARGET_RATE_HZ)
    up, down = TARGET_RATE_HZ // g, rate_hz // g
    if max(up, down) <= MAX_RESAMPLE_FACTOR:
        return up, down
    ratio = Fraction(TARGET_RATE_HZ, rate_hz).limit_denominator(MAX_RESAMPLE_FACTOR)
    while ratio.numerator > MAX_RESAMPLE_FACTOR:  # an upward ratio: bound the numerator too
        ratio = Fraction(TARGET_RATE_HZ, rate_hz).limit_denominator(max(1, ratio.denominator // 2))
    return max(1, ratio.numerator), max(1, ratio.denominator)


def _regular(p: Path) -> bool:
    try:
        return stat.S_ISREG(p.stat().st_mode)
    except OSError:
        return False


def _check_bounds(rate_hz: int, frames: int, channels: int, where: str) -> None:
    """Sample rate, length and channels within what a spoken command can be, before any decoding
    or resampling allocates for them."""
    if not MIN_RATE_HZ <= rate_hz <= MAX_RATE_HZ:
        raise AudioError(f"expected a sample rate from {MIN_RATE_HZ} to {MAX_RATE_HZ} Hz, got {rate_hz} Hz: {where}")
    if not 1 <= channels <= 64:
        raise AudioError(f"expected 1 to 64 channels, got {channels}: {where}")
    if frames > MAX_DURATION_S * rate_hz:
        raise AudioError(f"expected at most {MAX_DURATION_S:.0f} s of audio, got {frames / rate_hz:.0f} s: {where}")
    if frames * channels > MAX_SAMPLES:
        raise AudioError(f"expected at most {MAX_SAMPLES // 1_000_000} M samples, got {frames * channels / 1e6:.0f} M "
                         f"({frames / rate_hz:.0f} s at {rate_hz} Hz, {channels} channels): {where}")


def to_mono_16k(samples: np.ndarray, rate_hz: int) -> np.ndarray:
    """Mix down to mono (mean of channels; a 2-D array is frames x channels) and resample to
    16 kHz with a polyphase filter. Integer input is scaled to [-1, 1]; NaN and infinities
    become silence and full scale. Rates and lengths out of bounds raise :class:`AudioError`."""
    if isinstance(rate_hz, (bool, np.bool_)) or not isinstance(rate_hz, (int, np.integer)) or rate_hz <= 0:
        raise AudioError(f"expected a positive integer sample rate, got {rate_hz!r}")
    a = np.asarray(samples)
    if a.dtype.kind not in "iufb":
        raise AudioError(f"expected numeric samples, got dtype {a.dtype}")
    if a.ndim in (1, 2):
        _check_bounds(int(rate_hz), int(a.shape[0]), int(a.shape[1]) if a.ndim == 2 else 1, "samples")
    if a.dtype.kind == "b":
        a = a.astype(np.float32)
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
        up, down = resample_factors(int(rate_hz))
        a = resample_poly(a, up, down).astype(np.float32)
    a = np.nan_to_num(a, nan=0.0, posinf=1.0, neginf=-1.0)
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
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    sf.write(str(p), np.asarray(samples), int(rate_hz), subtype=subtype, format="WAV")
    return p
