"""Hostile and clumsy input at start-up and at the edges (issue 13): every bad input one line
(exit 2 at start-up), signals end with a result line, full disks lose no line halfway."""
from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest

from perception.loaders import SceneError, load_scene, parse_image_id, scene_from_dict

ROOT = Path(__file__).resolve().parents[1]
OBJ = {"id": 1, "name": "cup", "box_xywh": [1, 2, 3, 4]}


def cli(args, stdin="", timeout=120, **kw):
    env = {**os.environ, "HF_HUB_OFFLINE": "1", **kw.pop("env", {})}
    return subprocess.run([sys.executable, "-m", "assistant.cli", *args], input=stdin, capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT, env=env, **kw)


def one_line_exit_2(p, message):
    assert p.returncode == 2, (p.returncode, p.stderr)
    err = p.stderr.strip().splitlines()
    assert len(err) == 1 and message in err[0] and "Traceback" not in p.stderr, p.stderr


def write_scene(tmp_path, text, name="s.json"):
    f = tmp_path / name
    f.write_text(text if isinstance(text, str) else json.dumps(text))
    return f


# --- scene numbers, nesting, text ----------------------------------------------------------------

@pytest.mark.parametrize("obj, message", [
    ({**OBJ, "box_xywh": [int("9" * 401), 2, 3, 4]}, "expected finite numbers"),
    ({**OBJ, "score": int("9" * 401)}, "expected a finite number as score"),
    ({**OBJ, "score": "nan"}, "expected a finite number as score"),
    ({**OBJ, "id": int("9" * 30)}, "fits in 64 bits"),
    ({**OBJ, "attributes": ["gr\udc00een"]}, "expected valid Unicode"),
    ({**OBJ, "name": "c\ud800up"}, "expected valid Unicode"),
])
def test_scene_values_out_of_range_are_one_line(obj, message):
    with pytest.raises(SceneError, match=message):
        scene_from_dict({"objects": [obj]})


@pytest.mark.parametrize("size", ["NaN", "Infinity", "1e400", "-Infinity"])
def test_scene_image_size_not_finite_is_one_line(tmp_path, size):
    f = write_scene(tmp_path, '{"image_size_wh": [%s, 480], "objects": [{"id": 1, "name": "cup", "box_xywh": [1, 2, 3, 4]}]}' % size)
    one_line_exit_2(cli(["--scene", str(f), "--no-log"]), "expected a positive image width and height")


def test_visual_genome_width_nan_is_one_line(tmp_path):
    f = write_scene(tmp_path, '[{"image_id": 1, "width": NaN, "height": 5, "objects": '
                              '[{"object_id": 1, "names": ["cup"], "x": 1, "y": 1, "w": 2, "h": 2}], "relationships": []}]')
    with pytest.raises(SceneError, match="expected a positive image width"):
        load_scene(f)


def test_scene_integer_over_python_digit_limit_is_one_line(tmp_path):
    f = write_scene(tmp_path, '{"objects": [{"id": %s, "name": "cup", "box_xywh": [1, 2, 3, 4]}]}' % ("7" * 5000))
    one_line_exit_2(cli(["--scene", str(f), "--no-log"]), "invalid JSON in")


def test_scene_nested_1000_deep_is_one_line(tmp_path):
    f = write_scene(tmp_path, '{"objects": ' + "[" * 1000 + "]" * 1000 + "}")
    one_line_exit_2(cli(["--scene", str(f), "--no-log"]), "nested at most")


def test_scene_lone_surrogate_is_refused_at_load(tmp_path):
    f = write_scene(tmp_path, '{"objects": [{"id": 1, "name": "cup", "attributes": ["gr\\udc00een"], "box_xywh": [1, 2, 3, 4]}]}')
    one_line_exit_2(cli(["--scene", str(f), "--no-log"]), "expected valid Unicode")


@pytest.mark.parametrize("value", ["7" * 5000, "", "   ", "x\udc80"])
def test_image_id_odd_values_are_one_line(value):
    with pytest.raises(SceneError, match="expected an image id"):
        parse_image_id(value)


def test_image_id_digits_become_ints_and_names_stay():
    assert parse_image_id("42") == 42 and parse_image_id("kitchen") == "kitchen" and parse_image_id(None) is None


def test_image_id_superscript_on_the_command_line(tmp_path):
    f = write_scene(tmp_path, [{"image_id": 1, "objects": [], "relationships": []},
                               {"image_id": 2, "objects": [], "relationships": []}])
    one_line_exit_2(cli(["--scene", str(f), "--image-id", "¹", "--no-log"]), "no image with id ¹")
    one_line_exit_2(cli(["--scene", str(f), "--image-id", "7" * 5000, "--no-log"]), "expected an image id")


def test_dev_zero_as_scene_is_refused_without_reading():
    one_line_exit_2(cli(["--scene", "/dev/zero", "--no-log"], timeout=30), "expected a regular scene file, got a character device")


def test_fifo_as_scene_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "scene.fifo"
    os.mkfifo(fifo)
    one_line_exit_2(cli(["--scene", str(fifo), "--no-log"], timeout=30), "got a FIFO")


def test_empty_scene_path_is_refused_not_the_demo():
    one_line_exit_2(cli(["--scene", "", "--no-log"]), "expected a scene file, got an empty path")


def test_too_many_objects_says_the_limit():
    from perception.loaders import MAX_OBJECTS

    objs = [{"id": i, "name": "cup", "box_xywh": [i, 0, 1, 1]} for i in range(MAX_OBJECTS + 1)]
    with pytest.raises(SceneError, match=f"at most {MAX_OBJECTS} are supported"):
        scene_from_dict({"objects": objs})


# --- command-line values ---------------------------------------------------------------------------

@pytest.mark.parametrize("args, message", [
    (["--score-min", "nan"], "argument --score-min: expected a finite number"),
    (["--score-min", "inf"], "argument --score-min"),
    (["--threshold", "nan"], "argument --threshold: expected a finite number"),
    (["--max-questions", "¹"], "argument --max-questions: expected a whole number"),
    (["--silence-s", "-1"], "argument --silence-s"),
    (["--sgb-top-k", "1e9"], "argument --sgb-top-k"),
    (["--no-such-option"], "unrecognized arguments"),
])
def test_bad_option_values_are_one_line(args, message):
    one_line_exit_2(cli(args + ["--no-log"]), message)


# --- images -------------------------------------------------------------------------------------

def png_header(width: int, height: int, body: bytes = b"") -> bytes:
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    chunk = b"IHDR" + ihdr
    return (b"\x89PNG\r\n\x1a\n" + struct.pack(">I", len(ihdr)) + chunk + struct.pack(">I", zlib.crc32(chunk))
            + body)


def test_png_claiming_40000_square_is_refused_from_its_header(tmp_path):
    from perception.vision.camera import ImageError, read_image

    f = tmp_path / "huge.png"
    f.write_bytes(png_header(40000, 40000, b"\0" * 85))
    with pytest.raises(ImageError, match="its header says 40000x40000 pixels"):
        read_image(f)
    one_line_exit_2(cli(["--image", str(f), "--no-log"]), "40000x40000")
    one_line_exit_2(cli(["scene", "--image", str(f)]), "40000x40000")


def test_header_only_png_prints_no_opencv_warning(tmp_path):
    f = tmp_path / "header.png"
    f.write_bytes(png_header(64, 64))
    p = cli(["--image", str(f), "--no-log"])
    one_line_exit_2(p, "cannot read image")
    assert "WARN" not in p.stderr


def test_image_header_sizes_of_common_formats(tmp_path):
    import cv2

    from perception.vision.camera import image_size_from_header

    img = np.zeros((30, 50, 3), np.uint8)
    for ext in (".png", ".jpg", ".bmp", ".ppm", ".webp"):
        ok, buf = cv2.imencode(ext, img)
        assert ok and image_size_from_header(buf.tobytes()) == (50, 30), ext


# --- audio --------------------------------------------------------------------------------------

def test_wav_at_1_hz_is_refused_before_resampling(tmp_path):
    import soundfile as sf

    from audio.wav import AudioError, load_wav, to_mono_16k

    f = tmp_path / "slow.wav"
    sf.write(str(f), np.zeros(100_000, np.int16), 1, subtype="PCM_16", format="WAV")
    with pytest.raises(AudioError, match="expected a sample rate from 1000"):
        load_wav(f)
    with pytest.raises(AudioError, match="expected a sample rate"):
        to_mono_16k(np.zeros(100_000, np.float32), 1)


def test_wav_longer_than_the_bound_is_refused(tmp_path):
    from audio.wav import MAX_DURATION_S, AudioError, to_mono_16k

    with pytest.raises(AudioError, match="expected at most"):
        to_mono_16k(np.zeros(int(1000 * (MAX_DURATION_S + 1)), np.int16), 1000)


def test_wav_samples_nan_become_silence():
    from audio.wav import to_mono_16k

    out = to_mono_16k(np.array([np.nan, np.inf, -np.inf, 0.5], np.float32), 16000)
    assert np.isfinite(out).all() and out.tolist() == [0.0, 1.0, -1.0, 0.5]


# --- standard streams and signals ---------------------------------------------------------------------

def shell(cmd: str, timeout=120):
    return subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=timeout, cwd=ROOT,
                          env={**os.environ, "HF_HUB_OFFLINE": "1"})


def test_closed_stdin_is_one_line():
    p = shell(f"exec {sys.executable} -m assistant.cli --no-log --lexical <&-")
    one_line_exit_2(p, "standard input is closed")


def test_closed_stdout_is_one_line(tmp_path):
    p = shell(f"echo 'the cup' | {sys.executable} -m assistant.cli --no-log --lexical >&-")
    assert p.returncode == 2 and "standard output is closed" in p.stderr and "Traceback" not in p.stderr
    out = tmp_path / "r.jsonl"
    p = shell(f"printf 'the white cup\\n' | {sys.executable} -m assistant.cli --no-log --lexical --output {out} >&-")
    assert p.returncode == 0, p.stderr
    assert json.loads(out.read_text())["object_id"] == 5


def spawn(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "assistant.cli", *args], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "HF_HUB_OFFLINE": "1", "PYTHONUNBUFFERED": "1"}, **kw)


def read_until(proc, text, timeout_s=60.0):
    """Lines of stdout until one holds ``text`` (a reader thread: select() cannot see lines
    already in the pipe's Python buffer)."""
    import queue
    import threading

    if not hasattr(proc, "lines"):
        proc.lines = queue.Queue()
        threading.Thread(target=lambda: [proc.lines.put(x) for x in iter(proc.stdout.readline, "")], daemon=True).start()
    seen, t0 = [], time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        try:
            line = proc.lines.get(timeout=0.5)
        except queue.Empty:
            continue
        seen.append(line)
        if text in line:
            return seen
    raise AssertionError(f"no {text!r} in {seen}")


def rest_of(proc, timeout_s=60.0):
    """Wait for the exit; the rest of stdout and all of stderr."""
    err = proc.stderr.read()
    proc.wait(timeout=timeout_s)
    time.sleep(0.2)
    out = []
    while not proc.lines.empty():
        out.append(proc.lines.get())
    return "".join(out), err


def test_sigint_early_is_one_line():
    # Before the interpreter has run its site module no program can catch Ctrl-C; aim after that,
    # at the window where the assistant's own imports run (the first 0.3 s on an idle machine).
    t0 = time.monotonic()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    base = time.monotonic() - t0
    for delay in (base + 0.02, base + 0.1, base + 0.2, base + 0.4):
        proc = spawn(["--no-log", "--lexical"], stdin=subprocess.PIPE)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
        if "init_import_site" in err:
            continue  # a very loaded machine: still inside the interpreter's own start-up
        assert "Traceback" not in err, err
        assert proc.returncode in (130, -signal.SIGINT) or proc.returncode == 0, (proc.returncode, err)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_stop_signal_mid_question_gives_the_result_line_and_closes_the_log(tmp_path, sig):
    log = tmp_path / "log.jsonl"
    proc = spawn(["--log", str(log), "--lexical"], stdin=subprocess.PIPE)
    proc.stdin.write("the cup\n")
    proc.stdin.flush()
    read_until(proc, "Do you mean")
    proc.send_signal(sig)
    out, err = rest_of(proc)
    assert proc.returncode == 128 + sig, (proc.returncode, err)
    assert "Traceback" not in err and f"stopped by {signal.Signals(sig).name}" in err
    assert json.loads(out.strip().splitlines()[-1])["status"] == "no_reply"
    kinds = [json.loads(line)["kind"] for line in log.read_text().splitlines()]
    assert kinds[-2:] == ["ended", "result"] or kinds[-1] == "result"


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def test_dev_zero_as_stdin_stays_bounded_and_ends_in_one_line():
    peak = 0.0
    with open("/dev/zero", "rb") as zero:
        proc = spawn(["--no-log", "--lexical"], stdin=zero)
        while proc.poll() is None:  # VmHWM of the program itself (rusage would count the forked test process)
            try:
                peak = max(peak, next(int(x.split()[1]) / 1024 for x in Path(f"/proc/{proc.pid}/status").read_text()
                                      .splitlines() if x.startswith("VmHWM:")))
            except (OSError, StopIteration):
                pass
            time.sleep(0.02)
    err = proc.stderr.read()
    assert peak < 1000, peak
    assert proc.returncode == 0 and "Traceback" not in err and "stopped reading" in err, (proc.returncode, err[-500:])


def test_an_endless_line_on_stdin_answers_sigint():
    import threading

    proc = spawn(["--no-log", "--lexical"], stdin=subprocess.PIPE)
    read_until(proc, "What should I get")

    def feed():
        try:
            for _ in range(30):  # 30 MB, no newline, slowly
                proc.stdin.write("x" * (1 << 20))
                proc.stdin.flush()
                time.sleep(0.1)
        except (BrokenPipeError, ValueError, OSError):
            pass
    threading.Thread(target=feed, daemon=True).start()
    time.sleep(1.0)
    peak = rss_mb(proc.pid)
    proc.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    out, err = rest_of(proc, timeout_s=20)
    assert time.monotonic() - t0 < 10 and proc.returncode == 130 and "Traceback" not in err, (proc.returncode, err[-500:])
    assert peak < 1000


def test_over_long_line_is_cut_at_the_channel_and_the_session_goes_on():
    import io

    from assistant.channels import MAX_LINE_CHARS, TextChannel
    from dialogue.channel import Expectation

    ch = TextChannel(io.StringIO("x" * (MAX_LINE_CHARS * 5) + "\nthe cup\n"), io.StringIO(), echo=True)
    first = ch.hear(Expectation())
    assert len(first.text) == MAX_LINE_CHARS and first.info == {"error": "line too long", "length": MAX_LINE_CHARS * 5 + 1}
    assert ch.hear(Expectation()).text == "the cup"
    assert len(ch.output.getvalue().splitlines()[0]) < 300  # the echo is a bounded prefix


def test_invalid_utf8_on_stdin_becomes_replacement_characters():
    p = subprocess.run([sys.executable, "-m", "assistant.cli", "--no-log", "--lexical", "--policy", "ingress"],
                       input=b"the \xff\xfe cup\nquit\n", capture_output=True, timeout=120, cwd=ROOT,
                       env={**os.environ, "HF_HUB_OFFLINE": "1", "LC_ALL": "C"})
    assert p.returncode == 0 and b"Traceback" not in p.stderr and b"went wrong" not in p.stdout, p.stdout


# --- writers on full or failing file systems ----------------------------------------------------------

def test_output_to_dev_full_says_so_once_and_the_session_goes_on():
    p = cli(["--no-log", "--lexical", "--output", "/dev/full"], "the white cup\nthe laptop\nquit\n")
    assert p.returncode == 0 and "Traceback" not in p.stderr
    assert p.stderr.count("cannot write results to /dev/full: No space left on device") == 1, p.stderr
    assert p.stdout.count("Grounded:") == 2


def test_log_on_dev_full_keeps_the_result_line():
    p = cli(["--log", "/dev/full", "--lexical"], "the white cup\nquit\n")
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert p.stderr.count("cannot write the session log /dev/full") == 1
    assert [json.loads(x)["object_id"] for x in p.stdout.splitlines() if x.startswith("{")] == [5]


def _no_core_file_limit(limit_bytes):
    def pre():
        import resource

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return pre


def test_log_and_output_at_a_file_size_limit_keep_whole_lines(tmp_path):
    log, out = tmp_path / "log.jsonl", tmp_path / "out.jsonl"
    commands = "".join("the white cup\n" for _ in range(20)) + "quit\n"
    p = subprocess.run([sys.executable, "-m", "assistant.cli", "--lexical", "--log", str(log), "--output", str(out)],
                       input=commands, capture_output=True, text=True, timeout=120, cwd=ROOT,
                       env={**os.environ, "HF_HUB_OFFLINE": "1"}, preexec_fn=_no_core_file_limit(6000))
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert p.stderr.count("cannot write the session log") == 1 and p.stderr.count("cannot write results") == 1
    for f in (log, out):
        data = f.read_bytes()
        assert 0 < len(data) <= 6000 and data.endswith(b"\n")
        assert all(json.loads(line) for line in data.splitlines())  # every line whole


def test_stdout_on_a_full_tmpfs_keeps_whole_lines(tmp_path):
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(mnt)], capture_output=True).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        target = mnt / "stdout.txt"
        commands = "".join("the white cup\n" for _ in range(60)) + "quit\n"
        with open(target, "w") as fh:
            p = subprocess.run([sys.executable, "-m", "assistant.cli", "--lexical", "--no-log"], input=commands,
                               stdout=fh, stderr=subprocess.PIPE, text=True, timeout=120, cwd=ROOT,
                               env={**os.environ, "HF_HUB_OFFLINE": "1"})
        assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
        assert p.stderr.count("cannot write standard output") == 1, p.stderr
        data = target.read_bytes()
        assert data.endswith(b"\n") and b"Grounded:" in data
        for line in data.decode().splitlines():
            if line.startswith("{"):
                json.loads(line)
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


def test_line_writer_truncates_a_half_written_line(tmp_path):
    import resource

    from dialogue.lines import LineWriter

    f = tmp_path / "w.jsonl"
    code = ("import sys, signal, resource; signal.signal(signal.SIGXFSZ, signal.SIG_IGN); "
            "resource.setrlimit(resource.RLIMIT_FSIZE, (100, 100)); from dialogue.lines import LineWriter; "
            f"w = LineWriter({str(f)!r}, name='w'); "
            "ok = [w.write_line('x' * 30) for _ in range(6)]; print(ok, w.failed)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert p.stdout.strip() == "[True, True, True, False, False, False] 3", p.stdout + p.stderr
    assert f.read_bytes() == (b"x" * 30 + b"\n") * 3 and p.stderr.count("cannot write w") == 1
    assert resource and LineWriter


def test_sgb_import_refuses_fifo_nesting_and_a_huge_image_header(tmp_path):
    from perception.importers import SGBImportError, load_sgb

    fifo = tmp_path / "pred.fifo"
    os.mkfifo(fifo)
    info = tmp_path / "info.json"
    info.write_text(json.dumps({"idx_to_files": ["huge.png"], "ind_to_classes": ["__background__", "cup"],
                                "ind_to_predicates": ["__background__", "on"]}))
    with pytest.raises(SGBImportError, match="got a FIFO"):
        load_sgb(fifo, info, 0)
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 5000 + "]" * 5000)
    with pytest.raises(SGBImportError, match="nested at most"):
        load_sgb(deep, info, 0)
    (tmp_path / "huge.png").write_bytes(png_header(40000, 30000))
    pred = tmp_path / "pred.json"
    pred.write_text(json.dumps({"0": {"bbox": [[0, 0, 10, 10]], "bbox_labels": [1], "bbox_scores": [0.9],
                                      "rel_pairs": [], "rel_labels": [], "rel_scores": []}}))
    scene = load_sgb(pred, info, 0)  # the size comes from the header; nothing is decoded
    assert scene.image_size_wh == (40000, 30000)
    pred.write_text(json.dumps({"0": {"bbox": [[0, 0, float("nan"), 10]], "bbox_labels": [1], "bbox_scores": [0.9],
                                      "rel_pairs": [], "rel_labels": [], "rel_scores": []}}))
    with pytest.raises(SGBImportError, match="expected \\[x1, y1, x2, y2\\]"):
        load_sgb(pred, info, 0)


# --- replies ------------------------------------------------------------------------------------

@pytest.mark.parametrize("reply", ["the first one the third one", "first, no, third", "the second one the last one"])
def test_a_reply_naming_two_picks_is_asked_again_not_guessed(demo, engine_for, reply):
    from dialogue.channel import Utterance

    engine = engine_for(demo)
    assert "Do you mean" in engine.handle(Utterance("the cup")).prompts[0].text
    turn = engine.handle(Utterance(reply))
    assert turn.result is None and "Please say first, second or third" in turn.prompts[0].text
    assert engine.handle(Utterance("the second one")).result.object_id == 5


@pytest.mark.parametrize("text, quits", [("quit", True), ("Quit!", True), ("ｑｕｉｔ", True), ("that's all.", True),
                                         ("😀quit😀", False), ("😀ｑｕｉｔ😀", False), ("quit the cup", False)])
def test_quit_only_when_the_whole_reply_is_a_quit_phrase(demo, engine_for, text, quits):
    from dialogue.channel import Utterance

    engine = engine_for(demo)
    engine.handle(Utterance("the cup"))
    assert engine.handle(Utterance(text)).ended is quits
    engine = engine_for(demo)
    assert engine.handle(Utterance(text)).ended is quits  # as a command too


# --- one result line per command, bounded memory and logs -------------------------------------------

def test_every_command_gets_exactly_one_result_line(demo, run_session):
    r = run_session(demo, ["the cup", "grab the laptop", "the", "x" * 2000, "the cup", "the second one", "the cup"])
    assert [(x.status, x.command) for x in r.results] == [
        ("replaced", "the cup"), ("grounded", "grab the laptop"), ("not_understood", "the"),
        ("not_understood", "x" * 200 + "... (2000 characters)"), ("grounded", "the cup"), ("no_reply", "the cup")]


def test_a_too_long_answer_keeps_the_question_open(demo, engine_for):
    from dialogue.channel import Utterance

    engine = engine_for(demo)
    engine.handle(Utterance("the cup"))
    turn = engine.handle(Utterance("y" * 5000))
    assert turn.result is None and turn.expect.kind == "reply"
    assert engine.handle(Utterance("the second one")).result.object_id == 5


def test_a_huge_line_is_logged_as_a_bounded_prefix_with_its_length(demo, run_session, tmp_path):
    log = tmp_path / "log.jsonl"
    run_session(demo, ["z" * 1_000_000], log=log)
    assert log.stat().st_size < 10_000
    heard = next(json.loads(x) for x in log.read_text().splitlines() if json.loads(x)["kind"] == "heard")
    assert heard["text"].endswith("... (1000000 characters)")


@pytest.mark.parametrize("policy", ["default", "paper", "ingress"])
def test_lone_surrogates_in_a_command_never_fault_the_engine(demo, engine_for, policy):
    from dialogue.channel import Utterance

    engine = engine_for(demo, policy=policy)
    for text in ("the \udcff cup", "gr\ud800een cup", "\udc80"):
        turn = engine.handle(Utterance(text))
        assert "error" not in [e.kind for e in turn.events]
        if engine.state.value == "waiting_reply":
            engine.handle(Utterance("cancel"))


def test_session_report_keeps_counts_and_the_last_n(demo, engine_for):
    from assistant.channels import ScriptedChannel
    from dialogue.session import Session

    lines = ["the white cup next to the laptop"] * 50
    report = Session(demo, ScriptedChannel(lines), engine=engine_for(demo), keep_last=10).run()
    assert report.result_count == 50 and len(report.results) == 10
    assert report.event_count > len(report.events) == 10 and report.input_ended


def test_an_odd_sample_rate_resamples_with_a_small_filter():
    from audio.wav import MAX_RESAMPLE_FACTOR, resample_factors, to_mono_16k

    for rate in (767_999, 44_101, 96_001, 1_001, 8_001):
        up, down = resample_factors(rate)
        assert max(up, down) <= MAX_RESAMPLE_FACTOR and abs(up / down - 16000 / rate) < 1e-3 * 16000 / rate
    assert resample_factors(44_100) == (160, 441)  # exact where the factors are small
    t0 = time.monotonic()
    out = to_mono_16k(np.zeros(767_999, np.float32), 767_999)  # was 5.7 s and 800 MB for this one second
    assert abs(len(out) - 16000) <= 2 and time.monotonic() - t0 < 30


def test_audio_over_the_sample_bound_is_refused_before_resampling():
    from audio.wav import MAX_SAMPLES, AudioError, to_mono_16k

    with pytest.raises(AudioError, match="expected at most 30 M samples"):
        to_mono_16k(np.zeros(MAX_SAMPLES + 1, np.int16), 768_000)  # 39 s at 768 kHz: within 600 s, over the samples
