"""The sentence encoder of all-MiniLM-L6-v2 in numpy: the same vectors as sentence-transformers
(cosines within 1e-4, ``tests/test_encoder.py``) without importing torch or sentence-transformers,
which take seconds; numpy and ``tokenizers`` load in a fraction of that.

The weights are read from the model's ``model.safetensors`` as a memory map (no copy: the word
table's rows are paged in as words use them), the word pieces by ``tokenizers`` from its
``tokenizer.json``. The network is BERT (post-norm, GELU), then the mean of the token vectors
under the attention mask, then unit length: what the model's ``modules.json`` declares
(Transformer, mean Pooling, Normalize). A model of another shape is refused with one line.
"""
from __future__ import annotations

import json
import math
import os
import struct
from pathlib import Path
from typing import Sequence

import numpy as np

from perception.blas import one_blas_thread

__all__ = ["EncoderError", "ReferenceEncoder", "SentenceEncoder", "load_encoder"]

_DTYPES = {"F32": np.float32, "F16": np.float16}
TOKENS_PER_BATCH = 2048   # a batch's padded tokens: long texts go in small batches


class EncoderError(RuntimeError):
    """The model directory cannot be run by this encoder; the message says why."""


def _read_safetensors(path: Path) -> dict[str, np.ndarray]:
    """Every tensor of a safetensors file as a read-only view of one memory map."""
    try:
        with open(path, "rb") as fh:
            (n,) = struct.unpack("<Q", fh.read(8))
            header = json.loads(fh.read(n))
    except (OSError, struct.error, ValueError) as exc:
        raise EncoderError(f"cannot read {path}: {exc}") from None
    data = np.memmap(path, dtype=np.uint8, mode="r", offset=8 + n)
    out: dict[str, np.ndarray] = {}
    for name, info in header.items():
        if name == "__metadata__" or info.get("dtype") not in _DTYPES:
            continue
        start, end = info["data_offsets"]
        out[name] = data[start:end].view(_DTYPES[info["dtype"]]).reshape(info["shape"])
    return out


def _erf(x: np.ndarray) -> np.ndarray:
    """erf within 1.5e-7 (Abramowitz and Stegun 7.1.26): the cosines stay within 1e-6 of the
    reference (checked by the tests), without importing scipy."""
    sign = np.sign(x)
    a = np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * a)
    poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))))
    return sign * (1.0 - poly * np.exp(-a * a))


def _gelu(x: np.ndarray) -> np.ndarray:
    return 0.5 * x * (1.0 + _erf(x * (1.0 / math.sqrt(2.0))))


def _layer_norm(x: np.ndarray, w: np.ndarray, b: np.ndarray, eps: float) -> np.ndarray:
    mean = x.mean(-1, keepdims=True)
    var = ((x - mean) ** 2).mean(-1, keepdims=True)
    return (x - mean) / np.sqrt(var + eps) * w + b


class SentenceEncoder:
    """``encode(texts)`` -> unit vectors (float32, one row per text), like
    ``SentenceTransformer(path).encode(texts, normalize_embeddings=True)``."""

    def __init__(self, model_dir: str | Path, max_tokens: int = 256) -> None:
        d = Path(model_dir)
        try:
            config = json.loads((d / "config.json").read_text())
        except (OSError, ValueError) as exc:
            raise EncoderError(f"cannot read {d / 'config.json'}: {exc}") from None
        if config.get("model_type") != "bert" or config.get("hidden_act") != "gelu" \
                or config.get("position_embedding_type", "absolute") != "absolute":
            raise EncoderError(f"expected a BERT model with GELU and absolute positions in {d}, got "
                               f"{config.get('model_type')}/{config.get('hidden_act')}")
        pooling = d / "1_Pooling" / "config.json"
        if pooling.exists():
            p = json.loads(pooling.read_text())
            if not p.get("pooling_mode_mean_tokens") or any(p.get(k) for k in (
                    "pooling_mode_cls_token", "pooling_mode_max_tokens", "pooling_mode_mean_sqrt_len_tokens")):
                raise EncoderError(f"expected mean pooling in {pooling}, got {p}")
        if not (d / "model.safetensors").exists() or not (d / "tokenizer.json").exists():
            raise EncoderError(f"expected model.safetensors and tokenizer.json in {d}")
        try:
            sbert = json.loads((d / "sentence_bert_config.json").read_text())
            max_tokens = int(sbert.get("max_seq_length", max_tokens))
        except (OSError, ValueError):
            pass
        from tokenizers import Tokenizer  # heavy (the Rust tokeniser library): with the model

        one_blas_thread()
        self.tokenizer = Tokenizer.from_file(str(d / "tokenizer.json"))
        self.tokenizer.no_padding()
        self.tokenizer.enable_truncation(max_length=max_tokens)
        self.heads = int(config["num_attention_heads"])
        self.layers = int(config["num_hidden_layers"])
        self.eps = float(config.get("layer_norm_eps", 1e-12))
        self.w = _read_safetensors(d / "model.safetensors")
        prefix = "bert." if "bert.embeddings.word_embeddings.weight" in self.w else ""
        self._p = prefix
        try:
            self.word = self.w[prefix + "embeddings.word_embeddings.weight"]
            self.dim = self.word.shape[1]
            self._layer_weights = [self._layer(i) for i in range(self.layers)]
        except KeyError as exc:
            raise EncoderError(f"{d / 'model.safetensors'} has no tensor {exc}") from None

    def _layer(self, i: int) -> tuple[np.ndarray, ...]:
        g = lambda name: self.w[f"{self._p}encoder.layer.{i}.{name}"]  # noqa: E731
        qkv_w = np.concatenate([g("attention.self.query.weight"), g("attention.self.key.weight"),
                                g("attention.self.value.weight")], axis=0).T.copy()  # (dim, 3 dim)
        qkv_b = np.concatenate([g("attention.self.query.bias"), g("attention.self.key.bias"),
                                g("attention.self.value.bias")])
        t = lambda name: np.ascontiguousarray(g(name).T)  # noqa: E731  (row-major products are fastest)
        return (qkv_w, qkv_b, t("attention.output.dense.weight"), g("attention.output.dense.bias"),
                g("attention.output.LayerNorm.weight"), g("attention.output.LayerNorm.bias"),
                t("intermediate.dense.weight"), g("intermediate.dense.bias"),
                t("output.dense.weight"), g("output.dense.bias"),
                g("output.LayerNorm.weight"), g("output.LayerNorm.bias"))

    def encode(self, texts: Sequence[str], batch_size: int = 64) -> np.ndarray:
        texts = list(texts)
        out = np.zeros((len(texts), self.dim), np.float32)
        if not texts:
            return out
        encodings = self.tokenizer.encode_batch(texts)
        # like lengths together: padding costs time, never the result (the mask removes it)
        order = sorted(range(len(texts)), key=lambda k: len(encodings[k].ids))
        batch: list[int] = []
        for k in order:  # at most batch_size texts and about TOKENS_PER_BATCH tokens, padding counted
            if batch and (len(batch) >= batch_size or (len(batch) + 1) * len(encodings[k].ids) > TOKENS_PER_BATCH):
                out[batch] = self._forward([encodings[j].ids for j in batch])
                batch = []
            batch.append(k)
        out[batch] = self._forward([encodings[j].ids for j in batch])
        return out

    def _forward(self, ids: list[list[int]]) -> np.ndarray:
        n, length = len(ids), max(len(x) for x in ids)
        tok = np.zeros((n, length), np.int64)
        mask = np.zeros((n, length), np.float32)
        for r, x in enumerate(ids):
            tok[r, :len(x)] = x
            mask[r, :len(x)] = 1.0
        p = self._p
        x = (self.word[tok] + self.w[p + "embeddings.position_embeddings.weight"][:length]
             + self.w[p + "embeddings.token_type_embeddings.weight"][0]).astype(np.float32)
        x = _layer_norm(x, self.w[p + "embeddings.LayerNorm.weight"], self.w[p + "embeddings.LayerNorm.bias"], self.eps)
        h, dh = self.heads, self.dim // self.heads
        bias = ((1.0 - mask) * np.finfo(np.float32).min)[:, None, None, :]
        scale = np.float32(1.0 / math.sqrt(dh))
        x = x.reshape(n * length, self.dim)  # one matrix product per weight, not one per text
        for (qkv_w, qkv_b, o_w, o_b, ln1_w, ln1_b, i_w, i_b, f_w, f_b, ln2_w, ln2_b) in self._layer_weights:
            qkv = x @ qkv_w + qkv_b                                       # (n L, 3 dim)
            qkv = qkv.reshape(n, length, 3, h, dh).transpose(2, 0, 3, 1, 4)  # (3, n, h, L, dh)
            scores = (qkv[0] @ qkv[1].transpose(0, 1, 3, 2)) * scale + bias
            scores -= scores.max(-1, keepdims=True)
            np.exp(scores, out=scores)
            scores /= scores.sum(-1, keepdims=True)
            ctx = (scores @ qkv[2]).transpose(0, 2, 1, 3).reshape(n * length, self.dim)
            x = _layer_norm(x + ctx @ o_w + o_b, ln1_w, ln1_b, self.eps)
            x = _layer_norm(x + _gelu(x @ i_w + i_b) @ f_w + f_b, ln2_w, ln2_b, self.eps)
        x = x.reshape(n, length, self.dim)
        pooled = (x * mask[:, :, None]).sum(1) / np.maximum(mask.sum(1, keepdims=True), 1e-9)
        norms = np.linalg.norm(pooled, axis=1, keepdims=True)
        return (pooled / np.maximum(norms, 1e-12)).astype(np.float32)


class ReferenceEncoder:
    """sentence-transformers itself (imports torch: seconds), the reference the fast encoder is
    checked against; ``--embeddings reference``."""

    def __init__(self, model_dir: str | Path) -> None:
        for key, value in (("HF_HUB_OFFLINE", "1"), ("TRANSFORMERS_OFFLINE", "1"), ("TOKENIZERS_PARALLELISM", "false"),
                           ("HF_HUB_DISABLE_PROGRESS_BARS", "1"), ("TRANSFORMERS_VERBOSITY", "error")):
            os.environ.setdefault(key, value)
        try:
            import torch

            # one thread: a single short phrase is 60x slower with two on a busy 2-core
            # machine (scripts/bench_grounding.py), batches lose little
            torch.set_num_threads(1)
            from sentence_transformers import SentenceTransformer
        except ImportError:
            raise EncoderError("sentence-transformers is missing: install it with "
                               "'pip install sentence-transformers'") from None
        try:
            self.model = SentenceTransformer(str(model_dir), device="cpu")
        except Exception as exc:  # a broken model directory
            raise EncoderError(f"cannot load the sentence model from {model_dir}: {exc}") from None

    def encode(self, texts: Sequence[str], batch_size: int = 64) -> np.ndarray:
        return self.model.encode(list(texts), batch_size=batch_size, normalize_embeddings=True,
                                 show_progress_bar=False, convert_to_numpy=True)


def load_encoder(model_dir: str | Path, kind: str = "fast"):
    """``fast``: :class:`SentenceEncoder` (numpy), or the reference when the model is not one it
    can run (another architecture); ``reference``: :class:`ReferenceEncoder`."""
    if kind == "fast":
        try:
            encoder = SentenceEncoder(model_dir)
        except EncoderError:
            return ReferenceEncoder(model_dir)
        return encoder
    if kind == "reference":
        return ReferenceEncoder(model_dir)
    raise EncoderError(f"expected embeddings 'fast' or 'reference', got {kind!r}")
