"""Commands in a short encoder window spliced with the encoding of silence (audio/whisper_decode.py),
on the real Whisper model and espeak-ng speech made at test time: the same words as the 30 s
window, no repeating, the silence encoding kept once per model, and forced scores that rank what
was said first."""
from __future__ import annotations

import numpy as np
import pytest

from audio import load_wav
from audio.wav import pad_silence
from audio.whisper_decode import silence_cache_path
from dialogue.channel import Expectation

from audio_fixtures import synth, whisper  # noqa: F401

COMMANDS = ("bring me the red cup on the table", "the book next to the lamp", "point at the black chair")


def _words(text: str) -> str:
    return " ".join("".join(c for c in text.lower() if c.isalnum() or c in " '").split())


def _word_errors(ref: str, hyp: str) -> int:
    from audio.repair import edit_distance
    r, h = ref.split(), hyp.split()
    ids = {w: chr(0x100 + i) for i, w in enumerate(dict.fromkeys(r + h))}
    return edit_distance("".join(ids[w] for w in r), "".join(ids[w] for w in h))


def test_a_spliced_short_window_hears_commands_as_well_as_the_whole_window(whisper, synth):
    """Over a few commands in two voices: no more word errors than the 30 s window (one spare), and
    the decoder stops where the command stops (no "... on the table on the table")."""
    dec = whisper.decoder()
    errors = {"short": 0, "full": 0}
    for said in COMMANDS:
        for voice in ("en-us", "en-gb"):
            clip = pad_silence(load_wav(synth(said, voice)), 0.3)
            short = dec.encode(clip, None, window_s=5.0, spliced=True)
            full = dec.encode(clip, None)
            assert np.asarray(short.output).shape == np.asarray(full.output).shape     # the decoder sees 30 s
            assert np.asarray(short.scoring).shape[1] < np.asarray(full.output).shape[1] // 4   # the encoder did not
            for name, enc in (("short", short), ("full", full)):
                heard = _words(dec.nbest(enc, beam_size=5, n=1)[0][0][0])
                errors[name] += _word_errors(said, heard)
                assert len(heard.split()) <= len(said.split()) + 2, (name, heard)
    assert errors["short"] <= errors["full"] + 1, errors


def test_the_silence_encoding_is_kept_in_the_cache_folder_and_read_back(whisper, tmp_path):
    dec = whisper.decoder()
    from audio.whisper_decode import WhisperDecoder

    fresh = WhisperDecoder(dec.model, whisper.model_path)
    made = fresh.silence(tmp_path)
    path = silence_cache_path(whisper.model_path, tmp_path)
    assert path.is_file() and made.shape[1] == 1500 and made.dtype == np.float32
    again = WhisperDecoder(dec.model, whisper.model_path)
    np.testing.assert_array_equal(again.silence(tmp_path), made)
    path.write_bytes(b"damaged")
    third = WhisperDecoder(dec.model, whisper.model_path)
    np.testing.assert_allclose(third.silence(tmp_path), made, atol=1e-4)   # made again, not read
    assert [p.name for p in tmp_path.iterdir()] == [path.name]             # no temporary file left


def test_forced_scores_rank_what_was_said_first(whisper, synth):
    dec = whisper.decoder()
    enc = dec.encode(pad_silence(load_wav(synth("the red cup")), 0.3), "cup, table", window_s=5.0, spliced=True)
    texts = [" The red cup.", " The bed cup.", "", " The red cap."]
    scores = dec.score_many(enc, texts)
    assert scores[2] == float("-inf") and scores[0] == pytest.approx(dec.score(enc, texts[0]))
    assert scores[0] > scores[1] and scores[0] > scores[3]


def test_a_command_goes_through_the_short_window_and_a_reply_does_not(whisper, synth, monkeypatch):
    dec = whisper.decoder()
    windows = []
    real = type(dec).encode

    def spy(self, samples, prompt, window_s=None, spliced=False):
        windows.append((window_s, spliced))
        return real(self, samples, prompt, window_s=window_s, spliced=spliced)

    monkeypatch.setattr(type(dec), "encode", spy)
    tr = whisper.transcribe(load_wav(synth("the book next to the lamp")),
                            Expectation("command", vocabulary=("book", "lamp", "table", "cup", "next to")))
    assert {"book", "lamp"} <= set(_words(tr.text).split()) and windows[0] == (5.0, True)
    windows.clear()
    whisper.quick = False
    try:
        whisper.transcribe(load_wav(synth("the book next to the lamp")), Expectation("reply", replies=("yes", "no")))
    finally:
        whisper.quick = True
    assert windows[0] == (None, False)
