"""The persistent embedding cache: a known command is answered from it without the sentence model;
the file is written atomically, bounded, keyed by model, and a damaged one is an empty cache."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dialogue.grounding.embedding_cache import FORMAT, DiskEmbeddingCache

ROOT = Path(__file__).resolve().parents[1]


def vec(i: int, dim: int = 8) -> np.ndarray:
    v = np.zeros(dim, np.float32)
    v[i % dim] = 1.0
    return v


@pytest.fixture()
def model_dir(tmp_path):
    d = tmp_path / "model"
    d.mkdir()
    (d / "config.json").write_text("{}")
    return d


def test_vectors_survive_a_restart_and_no_temporary_file_is_left(tmp_path, model_dir):
    c = DiskEmbeddingCache(str(model_dir), folder=tmp_path / "cache", save_every_s=0)
    c.put(["cup", "sofa"], [vec(1), vec(2)])
    again = DiskEmbeddingCache(str(model_dir), folder=tmp_path / "cache")
    got = again.get(["cup", "sofa", "lamp"])
    assert set(got) == {"cup", "sofa"} and np.array_equal(got["sofa"], vec(2))
    assert [p.name for p in (tmp_path / "cache").iterdir()] == [f"embeddings-{c.key}.npz"]


def test_cache_is_bounded_oldest_out(tmp_path, model_dir):
    c = DiskEmbeddingCache(str(model_dir), folder=tmp_path, max_entries=5, save_every_s=0)
    for i in range(12):
        c.put([f"w{i}"], [vec(i)])
    again = DiskEmbeddingCache(str(model_dir), folder=tmp_path, max_entries=5)
    assert len(again) == 5 and set(again.get([f"w{i}" for i in range(12)])) == {f"w{i}" for i in range(7, 12)}


def test_another_model_never_reads_these_vectors(tmp_path, model_dir):
    DiskEmbeddingCache(str(model_dir), folder=tmp_path, save_every_s=0).put(["cup"], [vec(1)])
    other = tmp_path / "other"
    other.mkdir()
    (other / "config.json").write_text('{"x": 1}')
    assert DiskEmbeddingCache(str(other), folder=tmp_path).get(["cup"]) == {}
    (model_dir / "config.json").write_text('{"changed": true}')  # the model itself changed: a new key
    assert DiskEmbeddingCache(str(model_dir), folder=tmp_path).get(["cup"]) == {}


def test_a_damaged_cache_file_is_an_empty_cache_and_is_replaced(tmp_path, model_dir):
    c = DiskEmbeddingCache(str(model_dir), folder=tmp_path, save_every_s=0)
    c.put(["cup"], [vec(1)])
    c.path.write_bytes(c.path.read_bytes()[:50])
    broken = DiskEmbeddingCache(str(model_dir), folder=tmp_path, save_every_s=0)
    assert broken.get(["cup"]) == {} and broken.load_error
    broken.put(["mug"], [vec(3)])
    assert set(DiskEmbeddingCache(str(model_dir), folder=tmp_path).get(["cup", "mug"])) == {"mug"}


def test_an_unwritable_cache_turns_itself_off_silently(tmp_path, model_dir, capsys):
    c = DiskEmbeddingCache(str(model_dir), folder=Path("/dev/null/cache"), save_every_s=0)
    c.put(["cup"], [vec(1)])
    assert not c.enabled and "cannot write" in c.load_error
    assert capsys.readouterr().err == ""


def test_texts_that_are_not_words_are_not_stored(tmp_path, model_dir):
    c = DiskEmbeddingCache(str(model_dir), folder=tmp_path, save_every_s=0)
    c.put(["x" * 500, "a\x00b", "gr\udc00een", "ok"], [vec(0), vec(1), vec(2), vec(3)])
    assert set(DiskEmbeddingCache(str(model_dir), folder=tmp_path).get(["ok", "a\x00b"])) == {"ok"}
    assert FORMAT.startswith("igsg-embeddings/")


PROBE = r"""
import sys
from assistant.paths import demo_scene_path
from dialogue.channel import Utterance
from dialogue.engine import DialogueEngine
from dialogue.grounding.similarity import Similarity
from perception.loaders import load_scene
engine = DialogueEngine(load_scene(demo_scene_path()), sim=Similarity(), warm_now=False)
turn = engine.handle(Utterance(sys.argv[1]))
print(turn.prompts[0].text)
print("MODEL" if "dialogue.grounding.encoder" in sys.modules else "NO MODEL")  # the encoder loads on first need
print("TORCH" if "torch" in sys.modules else "NO TORCH")
"""


def probe(cache: Path, command: str) -> list[str]:
    r = subprocess.run([sys.executable, "-c", PROBE, command], capture_output=True, text=True, cwd=ROOT, timeout=300,
                       env={**os.environ, "ASSISTANT_EMBEDDING_CACHE": str(cache), "HF_HUB_OFFLINE": "1"})
    assert r.returncode == 0, r.stderr
    return r.stdout.splitlines()


def test_a_known_command_is_answered_from_the_disk_cache_without_the_model(tmp_path):
    cache = tmp_path / "cache"
    first = probe(cache, "the cup")  # a cold cache: the model embeds the scene's labels and saves them
    assert first[1:] == ["MODEL", "NO TORCH"] and "Do you mean the green cup" in first[0]
    again = probe(cache, "the cup")
    assert again == [first[0], "NO MODEL", "NO TORCH"]  # the same answer, and the encoder never loaded
    new = probe(cache, "the zorbleflax")  # a word never seen: waits for the model (numpy: no torch)
    assert new[1:] == ["MODEL", "NO TORCH"]
