"""Spoken sessions for scripts/bench_speech.py: real questions, real human answers, spoken commands.

* Choices: a command typed to the real dialogue engine ("the cup") opens a real choice question
  (four cups for FSDD digits 1-4, three for one/two/three); the human clip answers it through
  the recorded-audio channel; a success is the engine grounding the option the digit names.
* Out of set: FSDD "four" answers the demo scene's choice of three cups; every hand-over is wrong
  (confirmed "Do you mean ...?" and asked again are counted apart).
* Yes/no: "the green cup under the table" opens a validation question; Speech Commands "yes" and
  "no" answer it as recorded and in variants (8 kHz, -12 dB, 1 s of padding, stereo 44.1 kHz,
  white noise at 10 dB SNR); the engine's reading must be yes / no. Silence and noise must be
  read as nothing.
* Commands: household commands on the demo scene spoken by espeak-ng in four voices; the
  simulated user answers any question in text; counted: right object, wrong object without a
  question ("silent wrong"), wrong after questions, not found, and questions per command.
* Latency: end of speech (the endpointed clip handed to the channel) -> the engine's next prompt
  ready to be spoken, per answer and command, with the load average it ran under.

Only the public API is used (RecordedChannel, DialogueEngine, SimulatedUser), so the same code
measures another checkout (``bench_speech.py --code DIR``) for before/after figures.
"""
from __future__ import annotations

import os
import random
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

__all__ = ["run_sessions", "COMMANDS", "markdown"]

# (command, target object id in the demo scene); written for this benchmark
COMMANDS = (
    ("grab the laptop", 3), ("grab the remote", 9), ("hand me the red book on the shelf", 12),
    ("the green cup", 4), ("bring me the white cup next to the laptop", 5), ("the red cup on the sofa", 6),
    ("bring me the lamp", 8), ("pick up the blue pillow", 10), ("get the plant", 15),
    ("grab the blue bottle", 16), ("the blue book", 13), ("the plate on the shelf", 14),
    ("the plate on the table", 7), ("give me the cup on the sofa", 6), ("pick up the remote control", 9),
    ("the cushion on the sofa", 10), ("the bottle on the shelf", 16), ("bring me the black lamp", 8),
    ("show me the sofa", 1), ("hand me the green plant next to the shelf", 15),
)
FOUR_CUPS = {
    "format": "igsg-scene/1", "image_id": "bench-four-cups", "image_size_wh": [1280, 720],
    "objects": [
        {"id": 1, "name": "table", "box_xywh": [100, 400, 1000, 200]},
        {"id": 2, "name": "cup", "attributes": ["red"], "box_xywh": [150, 330, 60, 70]},
        {"id": 3, "name": "cup", "attributes": ["blue"], "box_xywh": [400, 330, 60, 70]},
        {"id": 4, "name": "cup", "attributes": ["green"], "box_xywh": [650, 330, 60, 70]},
        {"id": 5, "name": "cup", "attributes": ["white"], "box_xywh": [900, 330, 60, 70]},
    ],
    "relations": [{"subject": i, "predicate": "on", "object": 1} for i in (2, 3, 4, 5)],
}


def _variants(path: Path, out: Path) -> list[tuple[str, Path]]:
    """The clip as recorded and in five variants, written under ``out``."""
    from audio.wav import load_wav, write_wav
    from audio.resample import resample_poly

    a = load_wav(path)
    rng = np.random.default_rng(0)
    stem = path.stem
    power = float(np.mean(a ** 2)) or 1e-8
    noise = rng.normal(0.0, np.sqrt(power / 10 ** (10 / 10)), a.size).astype(np.float32)
    st = resample_poly(a, 441, 160).astype(np.float32)
    vs = [("as recorded", path),
          ("8 kHz", write_wav(out / f"{stem}_8k.wav", resample_poly(a, 1, 2).astype(np.float32), 8000)),
          ("-12 dB", write_wav(out / f"{stem}_quiet.wav", a * 10 ** (-12 / 20))),
          ("padded 1 s", write_wav(out / f"{stem}_pad.wav", np.concatenate([np.zeros(16000, np.float32), a,
                                                                            np.zeros(16000, np.float32)]))),
          ("stereo 44.1 kHz", write_wav(out / f"{stem}_st.wav", np.stack([st, st * 0.9], axis=1), 44100)),
          ("noise 10 dB", write_wav(out / f"{stem}_noise.wav", np.clip(a + noise, -1, 1)))]
    return vs


class _Sessions:
    def __init__(self, recognisers, sim) -> None:
        from perception.loaders import load_scene, scene_from_dict

        root = Path(__file__).resolve().parents[1]
        self.recognisers = recognisers
        self.sim = sim
        self.demo = load_scene(root / "perception" / "data" / "demo_scene.json")
        self.four = scene_from_dict(FOUR_CUPS)
        self.latency: list[float] = []
        # per answer: seconds in the recogniser, in the rest of hearing (WAV, repair, readings), in
        # the dialogue, and rendering the next prompt's audio (espeak-ng, as the speaker would)
        self.parts: dict[str, list[float]] = {"recogniser": [], "hearing, other": [], "dialogue": [], "prompt audio": []}
        self._speaker = None

    def engine(self, scene):
        from dialogue.engine import DialogueEngine
        return DialogueEngine(scene, sim=self.sim)

    def channel(self, wavs):
        from audio.channels import RecordedChannel
        return RecordedChannel(list(wavs), recognisers=self.recognisers)

    def _reply(self, engine, turn, wav: Path):
        """Hear one recorded answer to the open question; (turn after it, seconds to the prompt,
        what was heard, for the per-clip record)."""
        ch = self.channel([wav])
        t0 = time.perf_counter()
        utt = ch.hear(turn.expect)
        t1 = time.perf_counter()
        after = engine.handle(utt)
        t2 = time.perf_counter()
        self._prompt_audio(after, t0, t1, t2, utt)
        return after, t2 - t0, _heard(utt)

    def _prompt_audio(self, turn, t0: float, t1: float, t2: float, utt) -> None:
        """Render the next prompt as the speaker would and note where the time went."""
        from audio.tts import Speaker

        if self._speaker is None:
            self._speaker = Speaker(Path(tempfile.mkdtemp(prefix="bench-prompts-")))
        t3 = time.perf_counter()
        if turn.prompts:
            self._speaker.speak(turn.prompts[0].text)
        rec = float((getattr(utt, "info", None) or {}).get("latency_s", 0.0)) if utt is not None else 0.0
        self.parts["recogniser"].append(rec)
        self.parts["hearing, other"].append(max(0.0, t1 - t0 - rec))
        self.parts["dialogue"].append(t2 - t1)
        self.parts["prompt audio"].append(time.perf_counter() - t3)

    def choice(self, scene, n: int, clips: list[tuple[Path, int]]) -> dict:
        ok, wrong, asked, errors, per_clip = 0, 0, 0, [], []
        for wav, index in clips:
            engine, turn = self._choice_asked(scene, n)
            prompt = turn.prompts[0]
            after, dt, heard_as = self._reply(engine, turn, wav)
            self.latency.append(dt)
            got = after.result.object_id if after.result is not None else None
            hit = got == prompt.option_ids[index]
            ok += hit
            wrong += got is not None and not hit      # a wrong object handed over, no question asked
            asked += after.result is None             # asked again or confirmed: a miss, not a wrong hand-over
            if not hit and len(errors) < 8:
                heard = next((e.data for e in after.events if e.kind == "heard"), {})
                errors.append(f"{wav.name}: heard {heard.get('heard_text', heard.get('text'))!r}")
            outcome = "right" if hit else ("wrong hand-over" if got is not None else "asked again")
            per_clip.append({"clip": wav.name, "want": index, "outcome": outcome,
                             "got": prompt.option_ids.index(got) if got in prompt.option_ids else None,
                             "next_prompt": after.prompts[0].kind if after.prompts else None,
                             "seconds": round(dt, 3), **heard_as})
        return {"accuracy": round(ok / max(len(clips), 1), 3), "n": len(clips), "wrong_handovers": wrong,
                "asked_again": asked, "errors": errors, "clips": per_clip}

    def out_of_set(self, scene, n: int, clips: list[Path]) -> dict:
        """Answers the question does not offer ("four" to a choice of three): any hand-over is wrong."""
        wrong, confirmed, per_clip = 0, 0, []
        for wav in clips:
            engine, turn = self._choice_asked(scene, n)
            after, _, heard_as = self._reply(engine, turn, wav)
            handed = after.result is not None and after.result.object_id is not None
            wrong += handed
            kind = after.prompts[0].kind if after.prompts else None
            confirmed += not handed and kind == "validation"
            per_clip.append({"clip": wav.name, "outcome": "wrong hand-over" if handed else f"asked ({kind})",
                             **heard_as})
        return {"n": len(clips), "wrong_handovers": wrong, "confirmed": confirmed, "clips": per_clip}

    def _choice_asked(self, scene, n: int):
        """A fresh engine on ``scene`` asked "the cup": (engine, its turn), a choice of ``n`` options."""
        from dialogue.channel import Utterance

        engine = self.engine(scene)
        turn = engine.handle(Utterance("the cup"))
        if len(turn.prompts[0].option_ids) != n:
            raise RuntimeError(f"expected a question with {n} options, got {turn.prompts[0].text!r}")
        return engine, turn

    def yes_no(self, clips: list[tuple[str, Path, str]]) -> dict:
        from dialogue.channel import Utterance
        ok, errors, per_clip = 0, [], []
        for label, wav, want in clips:
            engine = self.engine(self.demo)
            turn = engine.handle(Utterance("the green cup under the table"))
            if not turn.prompts or turn.prompts[0].kind != "validation":
                raise RuntimeError(f"expected a validation question, got {turn.prompts}")
            after, dt, heard_as = self._reply(engine, turn, wav)
            if want:
                self.latency.append(dt)
            reply = next((e.data.get("reply") for e in after.events if e.kind == "reply"), None)
            hit = reply == (want or "empty")
            ok += hit
            if not hit and len(errors) < 8:
                errors.append(f"{label} {wav.name}: read as {reply!r}")
            per_clip.append({"clip": f"{label} {wav.name}", "want": want or "empty", "read_as": reply,
                             "seconds": round(dt, 3), **heard_as})
        return {"accuracy": round(ok / max(len(clips), 1), 3), "n": len(clips), "errors": errors,
                "clips": per_clip}

    def commands(self, synth_dir: Path, voices=None, limit: int | None = None) -> dict:
        from assistant.simuser import SimulatedUser
        from assistant.spoken import VOICES   # the spoken evaluation's voices
        from audio.tts import synthesise
        from dialogue.channel import Utterance

        counts = {"right": 0, "silent wrong": 0, "wrong after questions": 0, "not found": 0, "questions": 0}
        wrong: list[str] = []
        n = 0
        for vi, voice in enumerate(voices or VOICES):
            for ci, (said, target) in enumerate(COMMANDS[:limit]):
                wav = synthesise(said, synth_dir / f"cmd_{vi}_{ci:02d}.wav", voice=voice)
                engine = self.engine(self.demo)
                user = SimulatedUser(self.demo, self.demo.object(target).box_xywh, seed=ci)
                ch = self.channel([wav])
                t0 = time.perf_counter()
                turn = engine.handle(ch.hear(engine.expect_command()))
                self.latency.append(time.perf_counter() - t0)
                heard = next((e.data for e in turn.events if e.kind == "heard"), {})
                for _ in range(6):
                    if turn.result is not None or not turn.prompts:
                        break
                    answer = user(turn.prompts[-1], turn.expect)
                    if answer is None:
                        break
                    turn = engine.handle(Utterance(answer))
                n += 1
                res = turn.result
                q = res.questions if res is not None else 0
                counts["questions"] += q
                if res is not None and res.object_id == target:
                    counts["right"] += 1
                elif res is not None and res.object_id is not None:
                    key = "silent wrong" if q == 0 else "wrong after questions"
                    counts[key] += 1
                    wrong.append(f"[{voice}] {said!r} heard {heard.get('heard_text', heard.get('text'))!r} -> "
                                 f"{res.name} ({key})")
                else:
                    counts["not found"] += 1
                    wrong.append(f"[{voice}] {said!r} heard {heard.get('heard_text', heard.get('text'))!r} -> "
                                 f"{res.status if res else 'no result'}")
        out = {k: v for k, v in counts.items() if k != "questions"}
        out.update({"n": n, "success": round(counts["right"] / max(n, 1), 3),
                    "mean_questions": round(counts["questions"] / max(n, 1), 2), "failures": wrong})
        return out


def _heard(utt) -> dict:
    """What the recogniser made of one answer: its text, the expected answer it was scored as, its
    confidence and readings (for the per-clip record in ``--json``)."""
    if utt is None:
        return {"heard": None}
    info = getattr(utt, "info", None) or {}
    return {"heard": utt.heard_text, "answer": info.get("answer"),
            "confidence": None if utt.confidence is None else round(float(utt.confidence), 4),
            "readings": [[t, round(float(p), 4)] for t, p in utt.alternatives]}


def run_sessions(data: Path, recognisers, limit: int | None, seed: int, parts=("choices", "yesno", "commands")) -> dict:
    """Every session set; ``limit`` caps the human clips per set."""
    from dialogue.grounding.similarity import Similarity

    rng = random.Random(seed)
    s = _Sessions(recognisers, Similarity())
    res: dict = {}
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench-speech-") as tmp:
        tmp_p = Path(tmp)
        if "choices" in parts:
            fsdd = sorted((data / "fsdd" / "recordings").glob("[1-4]_*.wav"))
            by_key: dict[tuple[str, str], list[Path]] = {}
            for p in fsdd:
                d, spk, _ = p.stem.split("_")
                by_key.setdefault((d, spk), []).append(p)
            n = limit or 200
            picked: list[Path] = []
            keys = sorted(by_key)
            while len(picked) < min(n, len(fsdd)):       # balanced over digit x speaker
                for k in keys:
                    if by_key[k] and len(picked) < n:
                        picked.append(by_key[k].pop(rng.randrange(len(by_key[k]))))
            res["fsdd 1-4 (four cups)"] = s.choice(s.four, 4, [(p, int(p.stem.split("_")[0]) - 1) for p in picked])
            ott = [(p, i) for i, w in enumerate(("one", "two", "three"))
                   for p in sorted((data / "one_two_three" / w).glob("*.wav"))]
            rng.shuffle(ott)
            res["one/two/three (three cups)"] = s.choice(s.demo, 3, ott[: limit or len(ott)])
            fours = sorted((data / "fsdd" / "recordings").glob("4_*.wav"))
            rng.shuffle(fours)
            res["fsdd 4 to three cups (out of set)"] = s.out_of_set(s.demo, 3, fours[: limit or 120])
        if "yesno" in parts:
            sc = data / "speech_commands" / "tflite_micro"
            clips = [(label, p, want) for name, want in (("yes_1000ms.wav", "yes"), ("no_1000ms.wav", "no"))
                     for label, p in _variants(sc / name, tmp_p)]
            res["yes/no, 6 variants"] = s.yes_no(clips)
            res["silence/noise -> nothing"] = s.yes_no([("silence", sc / "silence_1000ms.wav", ""),
                                                      ("noise", sc / "noise_1000ms.wav", "")])
        if "commands" in parts:
            res["commands, 4 voices"] = s.commands(tmp_p, limit=limit)
    lat = sorted(s.latency)
    if lat:
        res["latency_s"] = {"p50": round(statistics.median(lat), 3), "p90": round(lat[int(0.9 * (len(lat) - 1))], 3),
                            "n": len(lat), "load_avg_1min": [round(load0, 2), round(os.getloadavg()[0], 2)],
                            "cpus": os.cpu_count(),
                            "parts_p50": {k: round(statistics.median(v), 3) for k, v in s.parts.items() if v}}
    return res


def markdown(res: dict) -> list[str]:
    lines = ["", "Spoken sessions (real questions from the dialogue engine, answered by the clips):", "",
             "| set | n | figure |", "|---|---|---|"]
    for name, r in res.items():
        if name == "latency_s":
            continue
        if "confirmed" in r:
            lines.append(f"| {name} | {r['n']} | wrong hand-overs {r['wrong_handovers']}, confirmed (\"Do you mean "
                         f"...?\") {r['confirmed']}, asked again {r['n'] - r['wrong_handovers'] - r['confirmed']} |")
        elif "wrong_handovers" in r:
            lines.append(f"| {name} | {r['n']} | {r['accuracy']:.3f}; wrong hand-overs {r['wrong_handovers']}, "
                         f"asked again {r['asked_again']}, other misses "
                         f"{r['n'] - round(r['accuracy'] * r['n']) - r['wrong_handovers'] - r['asked_again']} |")
        elif "accuracy" in r:
            lines.append(f"| {name} | {r['n']} | {r['accuracy']:.3f} |")
        else:
            lines.append(f"| {name} | {r['n']} | right {r['right']}, silent wrong {r['silent wrong']}, wrong after "
                         f"questions {r['wrong after questions']}, not found {r['not found']}; "
                         f"{r['mean_questions']:.2f} questions per command |")
    if "latency_s" in res:
        lat = res["latency_s"]
        lines.append(f"| end of speech -> next prompt | {lat['n']} | p50 {lat['p50']:.2f} s, p90 {lat['p90']:.2f} s "
                     f"(load average {lat['load_avg_1min'][0]:.1f} -> {lat['load_avg_1min'][1]:.1f} on "
                     f"{lat['cpus']} CPUs) |")
        if lat.get("parts_p50"):
            lines.append("| of which (answers, p50) | | " + ", ".join(f"{k} {v:.3f} s" for k, v in lat["parts_p50"].items())
                         + " |")
    return lines
