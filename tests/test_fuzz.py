"""Property-based fuzzing (hypothesis) of everything a person or a file can hand the assistant:
commands and replies of any Unicode, scene dictionaries of any shape, WAV headers and sample
arrays, recorded session scripts. Each asserts the contract: no exception escapes, a bad file is
one line, a command gets at most one result, and the dialogue is back where a normal command grounds.

A few hundred examples per test by default; ``ASSISTANT_FUZZ_EXAMPLES=50000`` for a long run.
"""
from __future__ import annotations

import io
import json
import math
import os
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dialogue.channel import Utterance
from dialogue.engine import DialogueEngine, State
from dialogue.options import DialogueOptions

EXAMPLES = int(os.environ.get("ASSISTANT_FUZZ_EXAMPLES", "200"))
settings.register_profile("assistant-fuzz", max_examples=EXAMPLES, deadline=None, derandomize=EXAMPLES <= 200,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                                 HealthCheck.data_too_large])
FUZZ = settings.get_profile("assistant-fuzz")

# --- text -----------------------------------------------------------------------------------------

WORDS = ["the", "cup", "second", "one", "yes", "no", "quit", "cancel", "repeat", "none", "of", "them", "on", "sofa",
         "red", "green", "white", "left", "not", "grab", "laptop", "table", "that", "it", "two", "first", "ｑｕｉｔ",
         "😀", "mug", "couch", "plate", "shelf", "next", "to", "a", "and", "or", "what", "1", "3", "100", "-", "!"]
any_char = st.characters(codec=None, categories=None)  # every code point, lone surrogates included
words = st.lists(st.sampled_from(WORDS), min_size=0, max_size=8).map(" ".join)
noise = st.text(alphabet=any_char, max_size=40)
surrogates = st.text(alphabet=st.characters(categories=["Cs"]), min_size=1, max_size=3)
utterance_text = st.one_of(words, noise, st.tuples(words, noise, words).map("".join),
                           st.tuples(words, surrogates, words).map(" ".join),
                           st.sampled_from(["the cup", "the second one the second one", "😀quit😀", "the plate",
                                            "the one on the sofa", "no, the red one", "", " ", "\x00", "\u2028"]))
utterance = st.builds(lambda t, s: Utterance(t, source=s), utterance_text, st.sampled_from(["text", "speech", "script"]))


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """One folder for every example's files (a folder per example would dominate the run time)."""
    return tmp_path_factory.mktemp("fuzz")


def _engine(demo, sim, policy):
    return DialogueEngine(demo, DialogueOptions(policy=policy), sim=sim)


def _grounds_a_normal_command(engine):
    if engine.state is State.ENDED:
        return
    if engine.state is State.WAITING_REPLY:
        engine.handle(Utterance("cancel"))
    turn = engine.handle(Utterance("the white cup next to the laptop"))
    if turn.result is None and engine.state is State.WAITING_REPLY:  # ingress offers one at a time: "yes"
        turn = engine.handle(Utterance("yes"))
    assert turn.result is not None and turn.result.object_id == 5, [e.kind for e in turn.events]


@FUZZ
@given(lines=st.lists(utterance, min_size=1, max_size=6), policy=st.sampled_from(["default", "paper", "ingress"]))
def test_any_commands_and_replies_keep_the_contract(demo, sim, lines, policy):
    engine = _engine(demo, sim, policy)
    for u in lines:
        turn = engine.handle(u)
        kinds = [e.kind for e in turn.events]
        assert "error" not in kinds, [e.data for e in turn.events if e.kind == "error"]
        for p in turn.prompts:
            p.text.encode("utf-8")
        assert len(turn.results) <= 1 or [r.status for r in turn.results[:-1]] == ["replaced"]
        for r in turn.results:
            line = json.dumps(r.to_json())
            assert "\n" not in line and json.loads(line)["status"]
        if turn.ended:
            break
    _grounds_a_normal_command(engine)
    engine.handle(None)  # input ends: no command is left without its result
    assert engine.state is State.ENDED


@FUZZ
@given(raw=st.binary(max_size=300))
def test_any_bytes_on_stdin_are_read_as_lines_of_valid_text(raw):
    from assistant.channels import TextChannel, _tolerant
    from dialogue.channel import Expectation

    stream = _tolerant(io.TextIOWrapper(io.BytesIO(raw), encoding="utf-8", errors="strict", newline=None))
    out = io.StringIO()
    ch = TextChannel(stream, out, echo=True)
    for _ in range(400):
        u = ch.hear(Expectation())
        if u is None:
            break
        u.text.encode("utf-8")  # never a lone surrogate
    else:
        pytest.fail("more lines than bytes")
    assert all(line.startswith("you: ") and line.isprintable() for line in out.getvalue().split("\n")[:-1])


# --- scenes ----------------------------------------------------------------------------------------

json_leaf = st.one_of(st.none(), st.booleans(), st.integers(), st.integers(min_value=-(10 ** 500), max_value=10 ** 500),
                      st.floats(allow_nan=True, allow_infinity=True), st.text(alphabet=any_char, max_size=12),
                      st.sampled_from(["cup", "on", "red", "Cup", "", "1", "NaN"]))
json_any = st.recursive(json_leaf, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                           st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                        max_leaves=20)
number = st.one_of(st.integers(-5, 2000), st.floats(allow_nan=True, allow_infinity=True),
                   st.integers(min_value=10 ** 300, max_value=10 ** 400), json_leaf)
box = st.one_of(st.lists(number, min_size=4, max_size=4), json_any)
name = st.one_of(st.sampled_from(["cup", "table", "sofa", "red cup", "Mugs", "person"]), st.text(alphabet=any_char, max_size=10), json_leaf)
obj_id = st.one_of(st.integers(0, 6), st.text(max_size=3), json_leaf)
project_object = st.fixed_dictionaries({"id": obj_id, "name": name, "box_xywh": box},
                                       optional={"attributes": st.one_of(st.lists(name, max_size=3), json_any),
                                                 "aliases": st.lists(name, max_size=2), "score": number})
relation = st.fixed_dictionaries({"subject": obj_id, "predicate": name, "object": obj_id}, optional={"score": number})
project_scene = st.fixed_dictionaries({"objects": st.lists(project_object, max_size=6)},
                                      optional={"relations": st.lists(relation, max_size=5),
                                                "image_size_wh": st.one_of(st.lists(number, min_size=2, max_size=2), json_any),
                                                "image_id": json_leaf})
vg_object = st.fixed_dictionaries({"object_id": obj_id, "names": st.lists(name, max_size=2), "x": number, "y": number,
                                   "w": number, "h": number}, optional={"attributes": st.lists(name, max_size=2)})
vg_scene = st.fixed_dictionaries({"image_id": json_leaf, "objects": st.lists(vg_object, max_size=5),
                                  "relationships": st.lists(st.one_of(
                                      st.fixed_dictionaries({"subject_id": obj_id, "object_id": obj_id, "predicate": name}),
                                      st.fixed_dictionaries({"subject": vg_object, "object": vg_object, "predicate": name}),
                                      json_any), max_size=4)},
                                 optional={"width": number, "height": number})
scene_data = st.one_of(project_scene, vg_scene, st.lists(st.one_of(project_scene, vg_scene), max_size=3), json_any)


def _loads_or_one_line(data, image_id=None):
    from perception.loaders import SceneError, scene_from_dict, scene_to_dict

    try:
        scene = scene_from_dict(data, image_id=image_id)
    except SceneError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and len(msg) < 2000, msg
        return None
    json.dumps(scene_to_dict(scene), allow_nan=False)  # every number finite, every text valid
    for o in scene.objects:
        assert all(math.isfinite(v) for v in o.box_xywh) and o.box_xywh[2] > 0 and o.box_xywh[3] > 0
        o.name.encode("utf-8")
    return scene


@FUZZ
@given(data=scene_data, image_id=st.one_of(st.none(), st.sampled_from(["0", "1", "x"])))
def test_any_scene_dict_loads_or_is_one_line(data, image_id):
    _loads_or_one_line(data, image_id)


@FUZZ
@given(data=st.one_of(project_scene, vg_scene), command=utterance_text)
def test_a_loaded_scene_answers_a_command_without_a_fault(sim, data, command):
    scene = _loads_or_one_line(data)
    if scene is None or not scene.objects:
        return
    engine = DialogueEngine(scene, DialogueOptions(), sim=sim)
    for text in (command, "the first one", "the cup"):
        turn = engine.handle(Utterance(text))
        assert "error" not in [e.kind for e in turn.events], [e.data for e in turn.events if e.kind == "error"]
        if turn.result is not None:
            json.dumps(turn.result.to_json(), allow_nan=False)


@FUZZ
@given(text=st.one_of(st.text(alphabet=any_char, max_size=200), json_any.map(lambda d: json.dumps(d, allow_nan=True)),
                      st.integers(0, 2000).map(lambda n: '{"objects": ' + "[" * n + "]" * n + "}")))
def test_any_scene_file_text_loads_or_is_one_line(scratch, text):
    from perception.loaders import SceneError, load_scene

    f = scratch / "s.json"
    f.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        load_scene(f)
    except SceneError as exc:
        assert "\n" not in str(exc)


# --- audio -----------------------------------------------------------------------------------------

def _wav_bytes(fmt, channels, rate, bits, data_size, payload, riff_size=None):
    fmt_chunk = struct.pack("<HHIIHH", fmt, channels, rate, (rate * channels * max(bits, 8) // 8) & 0xFFFFFFFF,
                            (channels * max(bits, 8) // 8) & 0xFFFF, bits)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt_chunk)) + fmt_chunk + b"data" + struct.pack("<I", data_size) + payload
    return b"RIFF" + struct.pack("<I", (len(body) if riff_size is None else riff_size) & 0xFFFFFFFF) + body


wav_header = st.builds(_wav_bytes, st.sampled_from([1, 3, 6, 7, 0xFFFE, 0, 2]) | st.integers(0, 0xFFFF),
                       st.integers(0, 8) | st.integers(0, 0xFFFF), st.sampled_from([1, 8000, 16000, 44100, 999, 0])
                       | st.integers(0, 0xFFFFFFFF), st.sampled_from([8, 16, 24, 32, 64, 0, 12]),
                       st.integers(0, 0xFFFFFFFF), st.binary(max_size=2000), st.none() | st.integers(0, 0xFFFFFFFF))


@FUZZ
@given(raw=st.one_of(wav_header, st.binary(max_size=200)))
def test_any_wav_file_loads_or_is_one_line(scratch, raw):
    from audio.wav import AudioError, load_wav

    f = scratch / "x.wav"
    f.write_bytes(raw)
    try:
        samples = load_wav(f)
    except AudioError as exc:
        assert "\n" not in str(exc)
        return
    assert samples.dtype == np.float32 and samples.ndim == 1 and np.isfinite(samples).all()
    assert np.abs(samples).max(initial=0) <= 1.0


@FUZZ
@given(samples=st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=300).map(lambda x: np.array(x, np.float32)),
    st.lists(st.integers(-32768, 32767), max_size=300).map(lambda x: np.array(x, np.int16)),
    st.lists(st.lists(st.integers(0, 255), min_size=2, max_size=2), max_size=100).map(lambda x: np.array(x, np.uint8).reshape(-1, 2)),
    st.lists(st.booleans(), max_size=20).map(np.array),
    st.just(np.zeros((2, 2, 2), np.float32))),
    rate=st.integers(-5, 800_000) | st.sampled_from([8000, 16000, 44100, 48000, 1, 0]))
def test_any_sample_array_converts_or_is_one_line(samples, rate):
    from audio.wav import AudioError, to_mono_16k

    try:
        out = to_mono_16k(samples, rate)
    except AudioError as exc:
        assert "\n" not in str(exc)
        return
    assert out.dtype == np.float32 and out.ndim == 1 and np.isfinite(out).all() and np.abs(out).max(initial=0) <= 1.0


# --- recorded session scripts ---------------------------------------------------------------------------

script_entry = st.one_of(st.sampled_from(["a.wav", "missing.wav", "", ".", "/dev/zero", "sub/b.wav", "\x00.wav"]),
                         st.text(alphabet=any_char, max_size=12), json_any)


@FUZZ
@given(entries=st.one_of(st.lists(script_entry, max_size=5), json_any, st.dictionaries(st.sampled_from(["audio", "wavs", "x"]),
                                                                                        st.lists(script_entry, max_size=3))),
       suffix=st.sampled_from([".json", ".yaml", ".txt"]), wav=st.one_of(wav_header, st.binary(max_size=64)))
def test_any_recorded_script_runs_or_is_one_line(scratch, entries, suffix, wav):
    import yaml

    from audio import RecordedChannel, ScriptError
    from dialogue.channel import Expectation

    d = scratch / "script"
    (d / "sub").mkdir(parents=True, exist_ok=True)
    (d / "a.wav").write_bytes(wav)
    (d / "sub" / "b.wav").write_bytes(wav[:40])
    text = json.dumps(entries, allow_nan=True) if suffix == ".json" else yaml.safe_dump(entries) if suffix == ".yaml" \
        else "\n".join(map(str, entries)) if isinstance(entries, list) else str(entries)
    script = d / f"s{suffix}"
    script.write_bytes(text.encode("utf-8", "surrogatepass"))
    err = io.StringIO()

    class NoSpeech:  # the recogniser is not what is fuzzed here: a WAV that loads is "heard" as nothing
        def transcribe(self, samples, expect):
            from audio.transcript import Transcript

            assert np.isfinite(samples).all()
            return Transcript(text="", raw_text="", backend="none", latency_s=0.0, duration_s=len(samples) / 16000)
    try:
        ch = RecordedChannel(script, recognisers=(NoSpeech(), NoSpeech()), err=err)
    except ScriptError as exc:
        assert "\n" not in str(exc)
        return
    for _ in range(10):
        if ch.hear(Expectation()) is None:
            break
    ch.close()
    lines = err.getvalue().splitlines()   # one line for each item that cannot be read (the script goes on)
    assert len(lines) <= len(ch.files) and all(line.isprintable() for line in lines)
