"""Polyphase resampling in numpy: the windowed-sinc low-pass filter and the up/filter/down of
``scipy.signal.resample_poly`` (Kaiser window, beta 5, ten zero crossings per side at the lower
rate), without importing scipy.

Importing ``scipy.signal`` takes 1.5-3 s on a cold start on this machine: more than the
recogniser itself, paid by the first clip that is not recorded at 16 kHz (espeak-ng writes
22,050 Hz, FSDD is 8 kHz, many microphones give 44.1 or 48 kHz). Each output sample here is a dot
product of one window of the input with one phase of the filter (``ceil(taps / up)`` samples),
whole rows gathered at once, in blocks so memory stays bounded. The output equals scipy's to float32 rounding
(``tests/test_resample.py`` checks it when scipy is installed).
"""
from __future__ import annotations

from functools import lru_cache
from math import gcd

import numpy as np

__all__ = ["lowpass_taps", "resample_poly"]

BLOCK = 1 << 15    # output samples per gather: (BLOCK x taps per phase) float64 at a time


@lru_cache(maxsize=8)
def lowpass_taps(up: int, down: int, beta: float = 5.0) -> np.ndarray:
    """The anti-aliasing filter for ``up``/``down`` (reduced), scaled by ``up``: ``20 max(up, down) + 1``
    taps of a sinc cut at ``1 / max(up, down)`` of Nyquist under a Kaiser window, summing to ``up``
    (read-only: one array per ratio is kept)."""
    rate = max(up, down)
    half = 10 * rate
    m = np.arange(2 * half + 1, dtype=np.float64) - half
    cutoff = 1.0 / rate
    h = cutoff * np.sinc(cutoff * m) * np.kaiser(2 * half + 1, beta)
    h = h / h.sum() * up
    h.setflags(write=False)
    return h


def resample_poly(x: np.ndarray, up: int, down: int) -> np.ndarray:
    """``x`` (1-D) at ``up / down`` times its rate: ``ceil(len(x) up / down)`` samples (float64),
    aligned as scipy's ``resample_poly`` aligns them (the filter's delay removed)."""
    if up < 1 or down < 1:
        raise ValueError(f"resample_poly: expected positive factors, got {up}/{down}")
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"resample_poly: expected 1-D samples, got shape {x.shape}")
    g = gcd(up, down)
    up, down = up // g, down // g
    if up == down == 1:
        return x.copy()
    n_in = x.size
    n_out = -(-n_in * up // down)
    h = lowpass_taps(up, down)
    half = (h.size - 1) // 2
    pre_pad = down - half % down            # the filter is padded in front so the delay is whole outputs
    first = (half + pre_pad) // down        # outputs of the full convolution before the aligned ones
    per_phase = -(-(h.size + pre_pad) // up) + 1
    taps = np.zeros(per_phase * up, dtype=np.float64)
    taps[pre_pad:pre_pad + h.size] = h
    # the full convolution's sample m = n * down sums x[i] taps[m - i up] over i = m // up - j
    # (j = 0 .. per_phase - 1): one row of the filter's phases (m % up) against one window of x
    phases = np.ascontiguousarray(taps.reshape(per_phase, up)[::-1].T)     # [r, q]: taps[(P-1-q) up + r]
    last = ((n_out - 1 + first) * down) // up
    xp = np.concatenate([np.zeros(per_phase - 1), x, np.zeros(max(0, last - n_in + 1))])
    windows = np.lib.stride_tricks.sliding_window_view(xp, per_phase)   # row i0: x[i0 - P + 1 .. i0]
    out = np.empty(n_out, dtype=np.float64)
    for start in range(0, n_out, BLOCK):
        m = (np.arange(start, min(start + BLOCK, n_out)) + first) * down
        out[start:start + m.size] = np.einsum("ij,ij->i", phases[m % up], windows[m // up])
    return out
