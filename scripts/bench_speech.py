#!/usr/bin/env python3
"""Benchmark the speech recognisers on the shared human speech data (../shared/data/speech).

Part ``recognisers``: reply understanding (the recogniser's text, repaired and read by
dialogue.reply_forms): Speech Commands yes/no, FSDD digits 1-4 as a choice of four, one/two/three as
a choice of three, silence/noise must give nothing; word error rate on 16 human sentences;
per-utterance latency (end of speech -> transcript, i.e. the transcribe() call on an endpointed
clip) and real-time factor, as medians. A figure below its floor (:data:`FLOORS`) is named in one
line and the exit status is 1.
Parts ``choices``, ``yesno``, ``commands``: whole spoken sessions through the dialogue engine
(scripts/speech_sessions.py): human digits answering real choice questions, human "four" answering
a choice of three (out of set: no hand-over), yes/no in six variants, household commands in four espeak-ng voices, end of speech -> next prompt.
Prints Markdown tables; ``--json PATH`` writes the figures and, for the spoken answers, what was
heard and decided for each clip. ``--code DIR`` measures the code of
another checkout (e.g. an export of main) with the same benchmark, for before/after figures.

    .venv/bin/python scripts/bench_speech.py [--limit N] [--backends whisper,pocketsphinx]
        [--parts recognisers,choices,yesno,commands] [--code DIR] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import random
import re
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
if "--code" in sys.argv[:-1]:          # measure another checkout's packages (before/after)
    sys.path.insert(0, str(Path(sys.argv[sys.argv.index("--code") + 1]).resolve()))

from dialogue.channel import Expectation  # noqa: E402

DEFAULT_DATA = ROOT.parent / "shared" / "data" / "speech"
OPTIONS4 = ("the red cup", "the blue cup", "the cup on the table", "the cup next to the laptop")
# Accuracy floors this benchmark checks: (backend, reply set) -> the lowest acceptable figure.
# Prompted Whisper reads FSDD digits 1-4 as a choice of four at 0.94 on 50 clips (README, Speech).
FLOORS = {("whisper", "fsdd 1-4"): 0.80}


def wer(ref: str, hyp: str) -> tuple[int, int]:
    """(word edits, reference words)."""
    from audio.repair import edit_distance
    r, h = ref.split(), hyp.split()
    # word-level Levenshtein via the string one on word ids
    vocab = {w: chr(0x100 + i) for i, w in enumerate(dict.fromkeys(r + h))}
    return edit_distance("".join(vocab[w] for w in r), "".join(vocab[w] for w in h)), len(r)


def _norm(text: str) -> str:
    from audio.text import normalise_transcript
    return normalise_transcript(text)


def sentences(data: Path) -> list[tuple[Path, str]]:
    out: list[tuple[Path, str]] = []
    psv = data / "sentences" / "transcripts.psv"
    for line in psv.read_text().splitlines()[1:]:
        parts = line.split("|")
        if len(parts) >= 2:
            out.append((data / "sentences" / parts[0], parts[1]))
    ps = data / "pocketsphinx_sentences"
    for sub, trans in (("librivox", "transcription"), ("cards", "cards.transcription")):
        for line in (ps / sub / trans).read_text().splitlines():
            m = re.match(r"<s>(.*)</s>\s*\((.+)\)", line.strip())
            if m:
                out.append((ps / sub / f"{m.group(2)}.wav", m.group(1)))
    if (ps / "goforward.wav").is_file():
        out.append((ps / "goforward.wav", "go forward ten meters"))
    return [(p, _norm(t)) for p, t in out if p.is_file()]


def reply_sets(data: Path, limit: int | None, seed: int) -> dict[str, list[tuple[Path, str]]]:
    rng = random.Random(seed)
    sc = data / "speech_commands" / "tflite_micro"
    sets = {
        "yes/no": [(sc / "yes_1000ms.wav", "yes"), (sc / "no_1000ms.wav", "no")],
        "silence/noise": [(sc / "silence_1000ms.wav", ""), (sc / "noise_1000ms.wav", "")],
    }
    fsdd = sorted((data / "fsdd" / "recordings").glob("[1-4]_*.wav"))
    by_key: dict[tuple[str, str], list[Path]] = {}
    for p in fsdd:
        d, spk, _ = p.stem.split("_")
        by_key.setdefault((d, spk), []).append(p)
    picked: list[Path] = []
    n = limit or 200
    keys = sorted(by_key)
    while len(picked) < min(n, len(fsdd)):      # round-robin over digit x speaker: balanced sample
        for k in keys:
            if by_key[k] and len(picked) < n:
                picked.append(by_key[k].pop(rng.randrange(len(by_key[k]))))
    sets["fsdd 1-4"] = [(p, str(int(p.stem.split("_")[0]) - 1)) for p in picked]
    ott = []
    for i, word in enumerate(("one", "two", "three")):
        ott += [(p, str(i)) for p in sorted((data / "one_two_three" / word).glob("*.wav"))]
    rng.shuffle(ott)
    sets["one/two/three"] = ott[: limit or len(ott)]
    return sets


def understood(text: str, kind: str, n_options: int) -> str:
    """What an answer means: "yes", "no", "" (nothing), a 0-based choice index, or "?"."""
    from dialogue.reply_forms import reply_form
    from perception.language_graph import LanguageGraph
    if not text:
        return ""
    r = reply_form(text, kind, n_options, lambda t: LanguageGraph(t, ()))
    if r.kind == "choice":
        return str(r.index)
    return r.kind if r.kind in ("yes", "no") else "?"


def expectation(name: str) -> tuple[Expectation, str, int]:
    from perception.language.vocabulary import choice_words
    if name in ("yes/no", "silence/noise"):
        return Expectation("reply", replies=("yes", "no")), "validation", 2
    n = 4 if name == "fsdd 1-4" else 3
    opts = OPTIONS4[:n]
    vocab = tuple(dict.fromkeys(w for o in opts for w in o.split()))
    return Expectation("reply", vocabulary=vocab, replies=choice_words(n), options=opts), "choice", n


def run_backend(label: str, rec, sets, sents, repair: bool) -> dict:
    from audio.repair import repair_for
    from audio.wav import load_wav
    res: dict = {"backend": label}
    lat: list[float] = []
    rtf: list[float] = []
    for name, items in sets.items():
        expect, kind, n = expectation(name)
        ok = 0
        errors: list[str] = []
        for path, want in items:
            tr = rec.transcribe(load_wav(path), expect)
            text = repair_for(tr.text, expect).text if repair and tr.text else tr.text
            got = understood(text, kind, n)
            ok += got == want
            if got != want and len(errors) < 5:
                errors.append(f"{path.name}: {tr.raw_text!r}")
            if tr.duration_s > 0 and want != "":
                lat.append(tr.latency_s)
                rtf.append(tr.latency_s / tr.duration_s)
        res[name] = {"accuracy": round(ok / len(items), 3), "n": len(items), "errors": errors}
    edits = words = 0
    cmd = Expectation("command")
    for path, ref in sents:
        tr = rec.transcribe(load_wav(path), cmd)
        e, w = wer(ref, tr.text)
        edits, words = edits + e, words + w
        lat.append(tr.latency_s)
        rtf.append(tr.latency_s / tr.duration_s)
    res["sentences"] = {"wer": round(edits / max(words, 1), 3), "n": len(sents)}
    lat.sort()
    res["latency_s"] = {"p50": round(statistics.median(lat), 3),
                        "p90": round(lat[int(0.9 * (len(lat) - 1))], 3), "max": round(lat[-1], 3)}
    res["rtf_p50"] = round(statistics.median(rtf), 3)
    return res


def below_floors(results: list[dict]) -> list[str]:
    """One line per figure under its floor (backends or sets not run are not checked)."""
    out = []
    for r in results:
        for (backend, name), floor in FLOORS.items():
            if r["backend"] == backend and name in r and r[name]["accuracy"] < floor:
                out.append(f"{backend} {name}: accuracy {r[name]['accuracy']:.2f} is below its floor {floor:.2f}"
                           f" (n={r[name]['n']})")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA, help="the speech data folder")
    ap.add_argument("--limit", type=int, default=None, help="at most N clips per reply set (quick run)")
    ap.add_argument("--backends", default="whisper,whisper-open,whisper-unprompted,pocketsphinx",
                    help="also whisper-base (Whisper base, --asr-model base, when set up), whisper-noquick "
                         "(without the short-window first look at one-word replies), whisper-fullwindow "
                         "(commands encoded in the whole 30 s window, not a short one spliced with silence)")
    ap.add_argument("--no-repair", action="store_true", help="read the recogniser text as it is")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--json", type=Path, default=None, help="write the figures here")
    ap.add_argument("--parts", default="recognisers,choices,yesno,commands",
                    help="which parts to run (recognisers, choices, yesno, commands)")
    ap.add_argument("--code", type=Path, default=None, help="import the project's packages from this checkout")
    args = ap.parse_args(argv)
    parts = {x.strip() for x in args.parts.split(",") if x.strip()}
    unknown = parts - {"recognisers", "choices", "yesno", "commands"}
    if unknown:
        print(f"bench_speech: expected --parts among recognisers, choices, yesno, commands, got {sorted(unknown)}",
              file=sys.stderr)
        return 2
    if not (args.data / "fsdd").is_dir():
        print(f"bench_speech: no speech data at {args.data} (expected ../shared/data/speech next to the repo)",
              file=sys.stderr)
        return 2
    if args.limit is not None and args.limit < 1:
        print(f"bench_speech: expected --limit >= 1, got {args.limit}", file=sys.stderr)
        return 2
    from audio.recognition import make_recogniser
    sets = reply_sets(args.data, args.limit, args.seed)
    sents = sentences(args.data)
    results = []
    labels = [b.strip() for b in args.backends.split(",") if b.strip()] if "recognisers" in parts else []
    for label in labels:
        name = label.split("-")[0]
        if label == "whisper-base":        # --asr-model base (audio/whisper_base.py), set up on request
            from audio.whisper_base import locate_whisper_base
            rec = make_recogniser(name, locate_whisper_base())
        else:
            rec = make_recogniser(name)
        if label == "whisper-unprompted":
            rec.bias = False
        if label == "whisper-fullwindow" and hasattr(rec, "short_window"):
            rec.short_window = False        # commands in Whisper's whole 30 s window (audio/whisper_decode.py)
        if label == "whisper-open":        # open transcription only: no scoring of the expected answers
            rec.score_answers = False
        if label in ("whisper-noquick", "whisper-open", "whisper-unprompted") and hasattr(rec, "quick"):
            rec.quick = False               # no first look at one-word replies (audio/closed_set.py)
        t0 = time.perf_counter()
        if hasattr(rec, "load"):
            rec.load()
        load_s = time.perf_counter() - t0
        r = run_backend(label, rec, sets, sents, repair=not args.no_repair)
        r["load_s"] = round(load_s, 3)
        results.append(r)
        print(f"done {label}", file=sys.stderr)
    sessions = {}
    if parts & {"choices", "yesno", "commands"}:
        import audio
        from speech_sessions import run_sessions
        rec = make_recogniser("whisper")
        rec.load()
        sessions = run_sessions(args.data, (rec, rec), args.limit, args.seed,
                                parts=tuple(p for p in ("choices", "yesno", "commands") if p in parts))
        print(f"done sessions ({Path(audio.__file__).parent.parent})", file=sys.stderr)
    names = list(sets)
    low = below_floors(results)
    if results:
        _table(results, names, sets, sents)
        checked = [f"{b} {n} >= {f:.2f}" for (b, n), f in FLOORS.items() if any(r["backend"] == b for r in results)]
        print(f"\nFloors: {'; '.join(checked) or 'none checked'}: {'BELOW: ' + '; '.join(low) if low else 'all met'}.")
    if sessions:
        from speech_sessions import markdown
        print("\n".join(markdown(sessions)))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"limit": args.limit, "seed": args.seed, "repair": not args.no_repair,
                                         "results": results, "below_floors": low,
                                         "sessions": sessions, "code": str(args.code or ROOT)}, indent=1))
    for line in low:
        print(f"bench_speech: {line}", file=sys.stderr)
    return 1 if low else 0


def _table(results, names, sets, sents) -> None:
    head = ["backend", *[f"{n} (n={len(sets[n])})" for n in names], f"WER (n={len(sents)})",
            "latency p50 / p90 / max (s)", "RTF p50", "load (s)"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in results:
        lat = r["latency_s"]
        row = [r["backend"], *[f"{r[n]['accuracy']:.2f}" for n in names], f"{r['sentences']['wer']:.2f}",
               f"{lat['p50']:.2f} / {lat['p90']:.2f} / {lat['max']:.2f}", f"{r['rtf_p50']:.2f}", f"{r['load_s']:.2f}"]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    sys.exit(main())
