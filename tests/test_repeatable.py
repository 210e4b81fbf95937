"""A recorded clip is heard the same whatever loaded first (perception/blas.py): the sentence model
set numpy's BLAS to one thread when it loaded, and Whisper's log-mel features, numpy products,
then came out a few bits apart, which its int8 encoder turned into another beam. Real models, in
fresh interpreters, on espeak-ng speech made at test time and a scene the project ships."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from audio_fixtures import synth, whisper  # noqa: F401

ROOT = Path(__file__).resolve().parents[1]

HEAR = r"""
import json, sys
from pathlib import Path
from perception.loaders import load_scene
from dialogue.flow import expectation
scene = load_scene(Path("suites/scenes/human_kitchen.json"))
if sys.argv[2] == "sentence model first":
    from dialogue.grounding.similarity import Similarity
    Similarity().warm(["a label no cache holds 7f3a", "another new label 9c1e"])
from audio.recognition import make_recogniser
from audio.wav import load_wav
tr = make_recogniser("whisper").transcribe(load_wav(Path(sys.argv[1])), expectation(scene, None))
print(json.dumps([[h.text, round(h.logprob, 6)] for h in tr.alternatives]))
"""


def _heard(wav: Path, order: str, tmp: Path) -> list:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    env.update(PYTHONPATH=str(ROOT), ASSISTANT_EMBEDDING_CACHE=str(tmp))   # a cache that never holds the labels
    r = subprocess.run([sys.executable, "-c", HEAR, str(wav), order], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("said, voice", [("a wine bottle", "en-gb"), ("the tea kettle on the counter", "en-us")])
def test_a_clip_is_heard_the_same_whether_or_not_the_sentence_model_loaded_first(whisper, synth, tmp_path, said, voice):
    wav = synth(said, voice)
    alone = _heard(wav, "recogniser alone", tmp_path / "a")
    after = _heard(wav, "sentence model first", tmp_path / "b")
    assert alone and alone == after


def test_one_blas_thread_is_set_once_and_an_explicit_setting_is_left_alone():
    code = "from perception.blas import one_blas_thread as f; print(f(), f())"
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env={**env, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, timeout=60)
    assert r.stdout.split() == ["True", "True"], r.stderr
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60,
                       env={**env, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "2"})
    assert r.stdout.split() == ["False", "False"], r.stderr
