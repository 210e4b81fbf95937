#!/usr/bin/env python3
"""Set-up's last step: derive once what every start would otherwise derive on first use, so the
first command of a fresh install waits for none of it.

* WordNet's tables (perception/language/wordnet.py), derived through nltk from the Debian database
  into one SQLite file in the cache folder (a minute, once);
* Whisper tiny.en's encoding of 30 s of silence (audio/whisper_decode.py), which a command's short
  encoder window is spliced with (one encoding, once).

Each step that cannot run (no WordNet, no Whisper model) says so in one line and the others go on;
the exit status is 0 either way (the assistant degrades as it would without them).

    .venv/bin/python scripts/prepare_caches.py
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _step(name: str, run) -> None:
    t0 = time.perf_counter()
    try:
        where = run()
    except Exception as exc:  # noqa: BLE001 - one line per step that cannot run, then the next
        print(f"prepare_caches: {name}: skipped ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})",
              file=sys.stderr)
        return
    took = time.perf_counter() - t0
    if took > 5.0:
        print(f"prepare_caches: {name} ready in {took:.0f} s{f' ({where})' if where else ''}", file=sys.stderr)


def _wordnet():
    from perception.language import wordnet
    from perception.language.wordnet_source import locate_wordnet

    path = wordnet.derived_path(locate_wordnet(), wordnet.cache_dir())
    if not path.is_file():       # set-up runs before every ./scripts/demo start: nothing to do then
        wordnet.load()
    return path


def _whisper_silence():
    from audio.recognition import locate_model, make_recogniser
    from audio.whisper_decode import silence_cache_path

    path = silence_cache_path(locate_model("whisper"))
    if not path.is_file():
        make_recogniser("whisper").decoder().silence()
    return path


def main() -> int:
    _step("WordNet tables", _wordnet)
    _step("Whisper's silence encoding", _whisper_silence)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
