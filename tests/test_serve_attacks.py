"""``assistant serve`` attacked as a hostile tester would (issue 22): each hole found becomes a
test here, against the real server (uvicorn on 127.0.0.1), the real image decoder and detector."""
from __future__ import annotations

import json
import socket
import threading
import time

import cv2
import httpx
import numpy as np
import pytest

from serve_fixtures import TOKEN, Client, b64, raw_http, start_server, status_of

AUTH = {"Authorization": f"Bearer {TOKEN}"}


def jpeg_claiming(width: int, height: int, *, fill: bool = True, progressive: bool = False) -> bytes:
    """A real 16x16 JPEG whose frame header is rewritten to claim ``width`` x ``height``; with
    ``fill``, a legal 0xFF fill byte before the frame marker (ITU T.81 B.1.1.2)."""
    params = [cv2.IMWRITE_JPEG_PROGRESSIVE, int(progressive)]
    data = bytearray(cv2.imencode(".jpg", np.full((16, 16, 3), 128, np.uint8), params)[1].tobytes())
    i = 2
    while data[i + 1] not in (0xC0, 0xC2):
        i += 2 + int.from_bytes(data[i + 2:i + 4], "big")
    data[i + 5:i + 7], data[i + 7:i + 9] = height.to_bytes(2, "big"), width.to_bytes(2, "big")
    if fill:
        data[i:i] = b"\xff"
    return bytes(data)


@pytest.fixture(scope="module")
def open_server(tmp_path_factory):
    """The default: loopback, no token, plus one more name it answers to."""
    srv, service = start_server("--allow-host", "robot.local", log_dir=tmp_path_factory.mktemp("logs"), token=None)
    yield srv, service
    srv.stop()


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    srv, service = start_server("--header-timeout-s", "1", "--body-timeout-s", "1",
                                log_dir=tmp_path_factory.mktemp("logs"))
    yield srv, service
    srv.stop()


def _png(w: int = 64, h: int = 48) -> bytes:
    return cv2.imencode(".png", np.full((h, w, 3), 200, np.uint8))[1].tobytes()


# --- DNS rebinding ----------------------------------------------------------------------------------
def test_a_foreign_host_is_refused_on_every_door(open_server):
    srv, service = open_server
    evil = f"evil.example:{srv.port}"
    version = service.view.version
    for method, path in (("GET", "/v1/scene"), ("GET", "/"), ("GET", "/healthz"), ("GET", "/v1/frame.png"),
                         ("GET", "/no/such/path")):
        r = httpx.request(method, srv.url + path, headers={"Host": evil})
        assert r.status_code == 421 and "expected a Host" in r.json()["error"], path
    r = httpx.post(srv.url + "/v1/frame", content=_png(), headers={"Host": evil, "Origin": f"http://{evil}"})
    assert r.status_code == 421 and service.view.version == version      # nobody's view was replaced
    handshake = (f"GET /v1/session HTTP/1.1\r\nHost: {evil}\r\nOrigin: http://{evil}\r\nUpgrade: websocket\r\n"
                 f"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                 f"Sec-WebSocket-Version: 13\r\n\r\n").encode()
    assert status_of(raw_http(srv.port, handshake)) == 421
    assert status_of(raw_http(srv.port, handshake.replace(evil.encode(), f"127.0.0.1:{srv.port}".encode()))) == 101


def test_the_bound_address_localhost_and_allowed_names_are_served(open_server):
    srv, _ = open_server
    for host in (f"127.0.0.1:{srv.port}", f"localhost:{srv.port}", f"robot.local:{srv.port}", "ROBOT.local."):
        assert httpx.get(srv.url + "/healthz", headers={"Host": host}).status_code == 200, host
    for host in ("robot.local.evil.example", "127.0.0.1.nip.io", "", "a b"):
        assert httpx.get(srv.url + "/healthz", headers={"Host": host}).status_code == 421, host


def test_host_names_are_read_strictly():
    from assistant.access import host_name

    assert host_name("Example.COM:80") == "example.com" and host_name("[::1]:8765") == "::1"
    assert host_name("localhost.") == "localhost"
    for bad in ("", "evil.example:80@127.0.0.1", "[::1", "a:b", "x/y"):
        assert host_name(bad) is None, bad


# --- the image gate ---------------------------------------------------------------------------------
def test_a_small_jpeg_claiming_a_huge_picture_is_refused_before_decoding(server, monkeypatch):
    srv, service = server
    decoded = []
    real = cv2.imdecode
    monkeypatch.setattr(cv2, "imdecode", lambda *a, **k: decoded.append(1) or real(*a, **k))
    bomb = jpeg_claiming(12000, 12000)
    assert len(bomb) < 1000
    c = Client(srv.url)
    c.send_bytes(bomb)
    assert c.until("error")[-1]["error"] == "frame too large: expected at most 40000000 pixels, got 12000x12000"
    c.send(type="frame", image_b64=b64(jpeg_claiming(12000, 12000, progressive=True)))
    assert "12000x12000" in c.until("error")[-1]["error"]
    r = httpx.post(srv.url + "/v1/frame", content=jpeg_claiming(40000, 30000), headers=AUTH)   # over 1 GP
    assert r.status_code == 400 and r.json()["error"].startswith("frame too large") and "\n" not in r.text
    assert decoded == []
    c.close()


@pytest.mark.parametrize("suffix", [".tiff", ".bmp", ".ppm", ".webp"])
def test_frames_are_jpeg_or_png_only(server, suffix):
    srv, service = server
    data = cv2.imencode(suffix, np.full((48, 64, 3), 90, np.uint8))[1].tobytes()
    version = service.view.version
    r = httpx.post(srv.url + "/v1/frame", content=data, headers=AUTH)
    assert r.status_code == 400 and "expected JPEG or PNG bytes" in r.json()["error"]
    assert service.view.version == version


def test_the_gate_reads_every_kind_of_jpeg_frame_header():
    from perception.vision.camera import ImageError, gate_image_bytes

    base = jpeg_claiming(640, 480, fill=False)
    assert gate_image_bytes(base, 10**7) == ("jpeg", 640, 480)
    assert gate_image_bytes(jpeg_claiming(640, 480), 10**7) == ("jpeg", 640, 480)          # fill byte
    assert gate_image_bytes(jpeg_claiming(33, 7, progressive=True), 10**7) == ("jpeg", 33, 7)
    sof = base.index(b"\xff\xc0")
    for marker in (0xC1, 0xC3, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF):   # extended, lossless, arithmetic
        data = base[:sof + 1] + bytes([marker]) + base[sof + 2:]
        assert gate_image_bytes(data, 10**7) == ("jpeg", 640, 480), hex(marker)
    padded = base[:sof] + b"\xff" * 7 + base[sof:]
    assert gate_image_bytes(padded, 10**7)[1:] == (640, 480)
    assert gate_image_bytes(_png(300, 200), 10**7) == ("png", 300, 200)
    for bad, want in ((base[:sof], "gives no width and height"), (b"GIF89a" + bytes(40), "expected JPEG or PNG"),
                      (jpeg_claiming(0, 10), "above 0"), (_png()[:20], "IHDR")):
        with pytest.raises(ImageError, match=want):
            gate_image_bytes(bad, 10**7)


def test_a_truncated_picture_is_one_line_not_a_fault():
    from perception.vision.camera import ImageError, decode_gated

    png = cv2.imencode(".png", np.random.default_rng(0).integers(0, 255, (60, 80, 3), dtype=np.uint8))[1].tobytes()
    assert decode_gated(png, 10**7).shape == (60, 80, 3)
    with pytest.raises(ImageError, match="frame: expected PNG bytes OpenCV can decode, got corrupt or truncated"):
        decode_gated(png[: len(png) // 2], 10**7)


def test_frame_work_is_bounded_and_over_the_line_is_one_error(server):
    srv, service = server
    work = service.frame_work
    release = threading.Event()

    def hold():
        with work.slot():
            release.wait(20)

    threads = [threading.Thread(target=hold) for _ in range(work.workers + work.waiting)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + 10
    while work.active < work.workers + work.waiting and time.monotonic() < deadline:
        time.sleep(0.01)
    r = httpx.post(srv.url + "/v1/frame", content=_png(), headers=AUTH)
    release.set()
    for t in threads:
        t.join(20)
    assert r.status_code == 400 and r.json()["error"].startswith(f"busy: frames: {work.workers} at work and "
                                                                 f"{work.waiting} waiting")
    assert httpx.post(srv.url + "/v1/frame", content=_png(), headers=AUTH).status_code == 200


def test_the_camera_frame_passes_the_same_pixel_bound(tmp_path):
    from conftest import write_video

    from assistant.serve import ServeError, build_app, build_serve_parser

    video = write_video(tmp_path / "cam.avi", [np.full((48, 64, 3), 120, np.uint8)] * 12)
    args = build_serve_parser().parse_args(["--no-log", "--camera", str(video), "--max-frame-pixels", "1000",
                                            "--second-look", "off"])
    with pytest.raises(ServeError, match="camera: camera frame too large: expected at most 1000 pixels, got 64x48"):
        build_app(args)


# --- fairness -------------------------------------------------------------------------------------
def _first_answer(c: Client, timeout: float = 120.0) -> dict:
    while (m := c.recv(timeout))["type"] not in ("scene", "error"):
        pass
    return m


def test_a_session_flooding_frames_waits_only_for_itself(server):
    srv, _ = server
    flood, other = Client(srv.url), Client(srv.url)
    frame = _png(320, 240)
    for _ in range(12):                     # sent without waiting: the service reads them at its own pace
        flood.send_bytes(frame)
    other.send(type="text", text="the cup")
    assert other.until("prompt")[0]["type"] == "heard"
    answers = [_first_answer(flood) for _ in range(12)]
    assert [m["type"] for m in answers] == ["scene"] * 12, answers       # each taken, in order
    versions = [m["version"] for m in answers if m["type"] == "scene"]
    assert versions == sorted(versions)
    flood.close()
    other.close()


def test_frames_from_many_sessions_at_once_are_bounded_with_one_busy_line_each(server):
    srv, service = server
    work = service.frame_work
    n = work.workers + work.waiting + 3
    floods = [Client(srv.url) for _ in range(n)]
    frame = _png(320, 240)
    for c in floods:
        c.send_bytes(frame)
    answers = [_first_answer(c) for c in floods]
    busy = [m for m in answers if m["type"] == "error"]
    assert busy and all(m["error"].startswith(f"busy: frames: {work.workers} at work and {work.waiting} waiting")
                        for m in busy)
    assert sum(m["type"] == "scene" for m in answers) >= work.workers + work.waiting
    for c in floods:
        c.close()


def test_a_long_message_of_many_values_is_refused_before_parsing(server):
    srv, _ = server
    c = Client(srv.url)
    c.ws.send("[" + "0," * 100_000 + "0]")
    assert c.until("error")[-1]["error"].startswith("expected a message over 65536 characters to be a frame or audio")
    c.ws.send('{"type": "frame", "image_b64": "' + "A" * 200_000 + '", "pad": [' + "1," * 100 + '1]}')
    assert "JSON values" in c.until("error")[-1]["error"]
    c.send(type="ping")
    assert c.until("pong")[-1]["type"] == "pong"
    c.close()


def test_a_five_thousand_digit_version_is_the_protocol_error(server):
    srv, _ = server
    c = Client(srv.url)
    c.ws.send('{"type": "ping", "v": ' + "9" * 5000 + "}")
    assert c.until("error")[-1]["error"] == "expected protocol version 1, got a number of 5000 digits"
    c.close()


# --- lifetimes ------------------------------------------------------------------------------------
def test_an_idle_session_gets_bye_and_is_closed_and_logged(tmp_path):
    from websockets.exceptions import ConnectionClosed

    srv, service = start_server("--idle-timeout-s", "1.5", "--lexical", log_dir=tmp_path)
    try:
        c = Client(srv.url)
        sid = c.ready["session"]
        assert c.ready["limits"]["idle_timeout_s"] == 1.5
        assert c.say("the cup")[-1]["kind"] == "question"
        t0 = time.monotonic()
        msgs = []
        while time.monotonic() - t0 < 10 and (not msgs or msgs[-1]["type"] != "bye"):
            try:
                c.send(type="ping" if len(msgs) % 2 else "hello")   # neither keeps the session alive
                msgs.append(c.recv(0.3))
                time.sleep(0.2)
            except TimeoutError:
                continue
            except ConnectionClosed:
                break
        while msgs[-1]["type"] != "bye":             # what was sent before the close is still read
            msgs.append(c.recv(5))
        assert msgs[-1] == {"type": "bye", "v": 1, "reason": "idle", "idle_timeout_s": 1.5}
        with pytest.raises(ConnectionClosed):
            for _ in range(20):
                c.recv(5)
        deadline = time.monotonic() + 10
        while sid in service.sessions and time.monotonic() < deadline:
            time.sleep(0.05)
        assert sid not in service.sessions
        records = [json.loads(ln) for ln in next(tmp_path.glob(f"serve-*-{sid}.jsonl")).read_text().splitlines()]
        assert any(r["kind"] == "ended" and r["reason"] == "idle" for r in records)
        assert records[-1]["kind"] == "result" and records[-1]["status"] == "no_reply"
        other = Client(srv.url)                   # the slot is free
        other.close()
    finally:
        srv.stop()


def test_slow_headers_are_cut_off(server):
    srv, _ = server
    socks = []
    for _ in range(5):
        s = socket.create_connection(("127.0.0.1", srv.port), timeout=6)
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n")    # the blank line never comes
        socks.append(s)
    try:
        for s in socks:
            assert s.recv(100) == b""             # closed by the service
    finally:
        for s in socks:
            s.close()
    r = raw_http(srv.port, f"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Assistant-Token: {TOKEN}\r\n"
                           f"Connection: close\r\n\r\n".encode())
    assert status_of(r) == 200


def test_a_slow_body_gets_408(server):
    srv, _ = server
    with socket.create_connection(("127.0.0.1", srv.port), timeout=8) as s:
        s.sendall(f"POST /v1/frame HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Assistant-Token: {TOKEN}\r\n"
                  f"Content-Length: 1000\r\n\r\n".encode() + b"\x89PNG\r\n\x1a\n")
        reply = b""
        while b"got" not in reply and (chunk := s.recv(4096)):
            reply += chunk
    assert status_of(reply) == 408 and b"expected the whole body within 1 s" in reply


def test_session_logs_are_kept_to_the_newest(tmp_path):
    srv, service = start_server("--log-keep", "3", "--lexical", log_dir=tmp_path)
    (tmp_path / "notes.txt").write_text("not a session log")
    try:
        for _ in range(6):
            c = Client(srv.url)
            sid = c.ready["session"]
            c.close()
            deadline = time.monotonic() + 10
            while sid in service.sessions and time.monotonic() < deadline:
                time.sleep(0.02)
        Client(srv.url).close()
        logs = sorted(tmp_path.glob("serve-*.jsonl"))
        assert len(logs) <= 3 and (tmp_path / "notes.txt").exists()
    finally:
        srv.stop()


def test_log_keep_by_days_and_its_bad_values(tmp_path):
    import os

    from assistant.workers import parse_log_keep, prune_logs

    old, new = tmp_path / "serve-old.jsonl", tmp_path / "serve-new.jsonl"
    for p in (old, new):
        p.write_text("{}\n")
    os.utime(old, (time.time() - 3 * 86400, time.time() - 3 * 86400))
    assert prune_logs(tmp_path, parse_log_keep("2d")) == 1 and not old.exists() and new.exists()
    for bad in ("0", "-3", "2w", "", "1.5d"):
        with pytest.raises(ValueError, match="expected a number of sessions"):
            parse_log_keep(bad)


# --- the small ones ---------------------------------------------------------------------------------
def test_unknown_session_ids_are_not_listed(server):
    srv, _ = server
    c = Client(srv.url)
    sid = c.ready["session"]
    for path in ("/v1/scene", "/v1/frame.png"):
        r = httpx.get(srv.url + path, params={"session": "nope"}, headers=AUTH)
        assert r.status_code == 404 and sid not in r.text and "no session with that id" in r.json()["error"]
    assert httpx.get(srv.url + "/v1/scene", params={"session": sid}).status_code == 401   # the id alone is not enough
    c.close()


def test_the_token_from_a_file_and_never_both(tmp_path):
    from assistant.serve import ServeError, build_app, build_serve_parser

    f = tmp_path / "token"
    f.write_text("file-token-0123456789\n")
    srv, _ = start_server("--token-file", str(f), "--lexical", token=None)
    try:
        assert httpx.get(srv.url + "/healthz").status_code == 401
        assert httpx.get(srv.url + "/healthz", headers={"X-Assistant-Token": "file-token-0123456789"}).status_code == 200
    finally:
        srv.stop()
    for argv, want in ((["--token-file", str(f), "--token", TOKEN], "expected one of --token-file and --token"),
                       (["--token-file", str(tmp_path / "absent")], "cannot read the token from"),
                       (["--token-file", str(tmp_path)], "cannot read the token from")):
        with pytest.raises(ServeError, match=want):
            build_app(build_serve_parser().parse_args(["--no-log", *argv]))


def test_quit_with_other_letters_does_not_end_the_session(server):
    from dialogue.reply_forms import is_quit

    assert all(is_quit(t) for t in ("quit", "Quit!", "ｑｕｉｔ", "that's all.", "good-bye", "¡bye!"))
    assert not any(is_quit(t) for t in ("quit тест", "quitтест", "quit中文", "выход quit", "quit the cup"))
    srv, _ = server
    c = Client(srv.url)
    got = c.say("quit тест")
    assert "end" not in [m["type"] for m in got]
    c.send(type="ping")
    assert c.until("pong")[-1]["type"] == "pong"
    c.close()


def test_scene_files_bound_words_per_object_and_per_scene(tmp_path):
    from perception.loaders import MAX_SCENE_WORDS, SceneError, load_scene

    box = [0, 0, 10, 10]
    many = tmp_path / "many.json"
    many.write_text(json.dumps({"objects": [{"id": 1, "name": "cup", "box_xywh": box,
                                             "attributes": [f"a{i}" for i in range(20_000)]}]}))
    with pytest.raises(SceneError, match="expected at most 256 words in a list, got 20000"):
        load_scene(many)
    wide = tmp_path / "wide.json"
    wide.write_text(json.dumps({"objects": [{"id": k, "name": f"thing{k}", "box_xywh": box,
                                             "attributes": [f"w{k}x{i}" for i in range(20)]} for k in range(1100)]}))
    with pytest.raises(SceneError, match=f"holds 23100 distinct names, attributes and predicates; at most {MAX_SCENE_WORDS}"):
        load_scene(wide)


def test_every_result_status_bound_and_option_is_in_the_protocol_doc():
    import re
    from pathlib import Path

    from assistant.serve import build_serve_parser

    root = Path(__file__).resolve().parents[1]
    doc = (root / "docs" / "protocol.md").read_text()
    statuses = set()
    for f in (root / "dialogue").rglob("*.py"):
        statuses |= set(re.findall(r'_result\("([a-z_]+)"', f.read_text()))
        statuses |= set(re.findall(r'status="([a-z_]+)"', f.read_text()))
    assert {"grounded", "replaced", "no_reply"} <= statuses
    for s in statuses:
        assert f"`{s}`" in doc, s
    service = next(g for g in build_serve_parser()._action_groups if g.title == "service")
    for action in service._group_actions:
        assert action.option_strings[0] in doc, action.option_strings[0]
    for word in ("`bye`", "421", "408", "busy:", "64 KiB", "--max-sessions"):
        assert word in doc, word


def test_allow_host_takes_names_and_addresses_not_urls():
    from assistant.serve import ServeError, build_app, build_serve_parser

    for bad in ("robot.local:8080", "http://robot.local", "a b", "", "evil/x"):
        with pytest.raises(ServeError, match="--allow-host: expected a host name"):
            build_app(build_serve_parser().parse_args(["--no-log", "--lexical", "--allow-host", bad]))
    app, _, _ = build_app(build_serve_parser().parse_args(["--no-log", "--lexical", "--allow-host", "robot.local",
                                                           "--allow-host", "[fe80::1]", "--allow-host", "10.0.0.7"]))
    assert app is not None
