"""The fast sentence encoder (numpy) against the reference (sentence-transformers): the same
cosines within 1e-4 on a few hundred phrase pairs, no torch imported on the fast path, and a
model directory it cannot run is one clear line."""
from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dialogue.grounding.encoder import EncoderError, ReferenceEncoder, SentenceEncoder, load_encoder
from dialogue.grounding.similarity import Similarity, SimilarityError, locate_sentence_model

ROOT = Path(__file__).resolve().parents[1]

# Phrases of the kinds the assistant embeds: object names, attributes, predicates, whole
# commands and replies, odd spellings and long text (truncation), written for this test.
WORDS = ["cup", "mug", "tumbler", "glass", "armchair", "chair", "sofa", "couch", "lamp", "light",
         "remote", "controller", "laptop", "notebook", "book", "urn", "vase", "bottle", "flask",
         "television", "monitor", "plant", "fern", "pillow", "cushion", "table", "desk", "shelf",
         "red", "crimson", "small", "tiny", "wooden", "shiny", "on", "under", "next to", "behind",
         "left of", "holding", "zorbag", "fnord", "Ünïcödé café", "X-ray", "3 apples", "",
         "the big blue ceramic pot beside the window", "bring me the thing that is on the sofa",
         "yes", "no", "the second one", "neither of them", "grab the remote please",
         " ".join(["very long phrase"] * 120)]


@pytest.fixture(scope="module")
def encoders():
    path = locate_sentence_model()
    return SentenceEncoder(path), ReferenceEncoder(path)


def test_cosines_agree_with_sentence_transformers_within_1e_4(encoders):
    fast, ref = encoders
    a, b = fast.encode(WORDS), ref.encode(WORDS)
    assert a.shape == b.shape == (len(WORDS), 384) and a.dtype == np.float32
    assert np.allclose(np.linalg.norm(a, axis=1), 1.0, atol=1e-5)
    pairs = list(itertools.combinations(range(len(WORDS)), 2))
    assert len(pairs) >= 300
    fast_cos = np.array([a[i] @ a[j] for i, j in pairs])
    ref_cos = np.array([b[i] @ b[j] for i, j in pairs])
    assert np.abs(fast_cos - ref_cos).max() < 1e-4
    assert fast_cos.std() > 0.1  # the pairs differ: a constant encoder would fail above too


def test_batches_and_order_do_not_change_a_vector(encoders):
    fast, _ = encoders
    alone = np.stack([fast.encode([w])[0] for w in WORDS[:12]])
    together = fast.encode(list(reversed(WORDS[:12])), batch_size=5)[::-1]
    assert np.abs(alone - together).max() < 1e-5
    assert fast.encode([]).shape == (0, 384)


def test_similarity_gives_the_same_matches_either_way():
    fast, ref = Similarity(embeddings="fast"), Similarity(embeddings="reference")
    for said, name in [("mug", "cup"), ("couch", "sofa"), ("zorbag", "lamp"), ("crimson", "red")]:
        assert abs(fast.cosine(said, name) - ref.cosine(said, name)) < 1e-4
        assert fast.name(said, [name]) == ref.name(said, [name])
    with pytest.raises(ValueError, match="expected embeddings"):
        Similarity(embeddings="quick")


def test_the_fast_path_imports_no_torch(tmp_path):
    code = ("import sys; from dialogue.grounding.similarity import Similarity; s = Similarity(); "
            "print(round(s.cosine('mug', 'zorbag'), 3)); "
            "print(' '.join(m for m in ('torch', 'sentence_transformers', 'transformers') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=str(ROOT), timeout=120,
                       env={**os.environ, "PYTHONPATH": str(ROOT), "ASSISTANT_EMBEDDING_CACHE": str(tmp_path)})
    assert r.returncode == 0, r.stderr
    cosine, heavy = (r.stdout.splitlines() + [""])[:2]
    assert -1.0 <= float(cosine) < 0.8 and heavy == ""


def test_a_model_it_cannot_run_is_one_line(tmp_path):
    (tmp_path / "config.json").write_text(json.dumps({"model_type": "roberta", "hidden_act": "gelu"}))
    with pytest.raises(EncoderError, match="expected a BERT model"):
        SentenceEncoder(tmp_path)
    with pytest.raises(EncoderError, match="expected embeddings"):
        load_encoder(tmp_path, "quick")
    sim = Similarity(model_path=str(tmp_path))  # fast falls back to the reference, which says what is wrong
    with pytest.raises(SimilarityError, match="cannot load the sentence model"):
        sim.cosine("cup", "mug")
