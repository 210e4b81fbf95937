"""Recognisers warmed in the background from the greeting on: the model loaded (faster-whisper's
import and the CTranslate2 model take about a second), the voice-activity model read and one short
silent clip run through the encoder and decoder, so that the first utterance pays none of it.

The first ``transcribe`` waits for what is still loading (the same locks), never for the silent
clip: a recogniser skips that step when an utterance came first.
"""
from __future__ import annotations

import threading

__all__ = ["warm_in_background"]


def _warm(recognisers) -> None:
    seen: set[int] = set()
    for rec in recognisers:
        if id(rec) in seen:
            continue
        seen.add(id(rec))
        try:
            warm = getattr(rec, "warm", None) or getattr(rec, "load", None)
            if warm is not None:
                warm()
        except Exception:  # noqa: BLE001 - the first utterance raises it again, as one line
            pass


def warm_in_background(recognisers) -> threading.Thread:
    """Start warming ``recognisers`` (the command and the reply recogniser, possibly one object)."""
    t = threading.Thread(target=_warm, args=(tuple(recognisers),), name="recogniser-warm", daemon=True)
    t.start()
    return t
