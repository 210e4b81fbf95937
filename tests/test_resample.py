"""The numpy polyphase resampler (audio.resample): scipy's output where scipy is installed, and
what a resampler must do whatever the reference: keep a tone in band, remove one above the new
Nyquist frequency, give the right length."""
from __future__ import annotations

import numpy as np
import pytest

from audio.resample import lowpass_taps, resample_poly
from audio.wav import resample_factors, to_mono_16k



def _tone(freq_hz: float, rate_hz: int, seconds: float = 1.0) -> np.ndarray:
    t = np.arange(int(rate_hz * seconds)) / rate_hz
    return np.sin(2 * np.pi * freq_hz * t)


@pytest.mark.parametrize("up,down", [(320, 441), (2, 1), (160, 441), (1, 3), (3, 2), (7, 3)])
@pytest.mark.parametrize("n", [1, 5, 101, 22050])
def test_equals_scipy(up, down, n):
    signal = pytest.importorskip("scipy.signal", reason="scipy is the reference; without it the other tests stand")
    x = np.random.default_rng(n + up).normal(size=n)
    ours, ref = resample_poly(x, up, down), signal.resample_poly(x, up, down)
    assert ours.shape == ref.shape
    assert np.abs(ours - ref).max() < 1e-9


@pytest.mark.parametrize("rate_hz", [8000, 11025, 22050, 44100, 48000])
def test_a_tone_in_band_keeps_its_frequency_and_level(rate_hz):
    y = to_mono_16k(_tone(440.0, rate_hz).astype(np.float32), rate_hz)
    assert y.size == 16000
    mid = y[2000:-2000]                     # away from the edges the filter ramps over
    spectrum = np.abs(np.fft.rfft(mid * np.hanning(mid.size)))
    peak_hz = np.argmax(spectrum) * 16000 / mid.size
    assert abs(peak_hz - 440.0) < 2.0
    assert abs(np.sqrt(np.mean(mid ** 2)) - np.sqrt(0.5)) < 0.01


def test_a_tone_above_the_new_nyquist_is_removed():
    y = to_mono_16k(_tone(11000.0, 44100).astype(np.float32), 44100)   # above 8 kHz: would alias to 5 kHz
    assert np.sqrt(np.mean(y[2000:-2000] ** 2)) < 0.01


def test_the_filter_sums_to_the_up_factor_and_is_shared():
    h = lowpass_taps(160, 441)
    assert h.size == 20 * 441 + 1 and abs(h.sum() - 160) < 1e-9
    assert lowpass_taps(160, 441) is h and not h.flags.writeable


def test_odd_rates_use_bounded_factors_and_give_the_right_length():
    up, down = resample_factors(44_101)
    y = to_mono_16k(np.zeros(44_101, np.float32), 44_101)
    assert max(up, down) <= 1000 and abs(y.size - 16000) <= 1


def test_bad_factors_and_shapes_are_refused():
    with pytest.raises(ValueError, match="positive factors"):
        resample_poly(np.zeros(4), 0, 1)
    with pytest.raises(ValueError, match="1-D"):
        resample_poly(np.zeros((4, 2)), 2, 1)
