"""``assistant serve``: whole sessions through the real server (uvicorn on 127.0.0.1, a free port)
and a real WebSocket client (``websockets``); the real parser, embeddings, engine, recogniser
(speech synthesised with espeak-ng at test time), TTS and detector."""
from __future__ import annotations

import json
import threading
import time

import cv2
import httpx
import numpy as np
import pytest

from audio_fixtures import synth  # noqa: F401  (fixture)
from conftest import SHARED, need_shared
from serve_fixtures import TOKEN, Client, b64, kinds, start_server

AUTH = {"Authorization": f"Bearer {TOKEN}"}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    srv, service = start_server("--max-frame-bytes", "2000000", log_dir=tmp_path_factory.mktemp("logs"))
    yield srv, service
    srv.stop()


def _cli_result(lines: list[str]) -> dict:
    """The CLI's result JSON for the same typed session (same engine, text channel)."""
    from assistant.channels import ScriptedChannel
    from assistant.paths import demo_scene_path
    from dialogue.options import DialogueOptions
    from dialogue.session import Session
    from perception.loaders import load_scene

    report = Session(load_scene(demo_scene_path()), ScriptedChannel(lines), DialogueOptions()).run()
    return report.results[0].to_json()


def test_typed_session_asks_with_numbered_boxes_and_ends_with_the_cli_result(server):
    srv, service = server
    c = Client(srv.url)
    assert c.ready["type"] == "ready" and c.ready["v"] == 1 and c.ready["scene"]["objects"] == 16
    got = c.say("the cup")
    assert kinds(got) == ["heard", "prompt"]
    q = got[-1]
    assert q["kind"] == "question" and q["expect"] == "reply"
    assert [o["number"] for o in q["options"]] == [1, 2, 3]
    scene = service.view.scene
    for o in q["options"]:
        assert o["box_xywh"] == list(scene.object(o["object_id"]).box_xywh) and "cup" in o["words"]
    second = q["options"][1]
    got = c.say("the second one", until="result")
    assert kinds(got) == ["heard", "prompt", "result"]
    result = got[-1]["result"]
    assert result["object_id"] == second["object_id"] and result["status"] == "grounded"
    assert result["detection2d"]["bbox"]["size_x"] == second["box_xywh"][2]
    assert result == _cli_result(["the cup", "the second one"])
    c.close()


def test_session_log_is_written_as_it_happens(server):
    srv, service = server
    c = Client(srv.url)
    sid = c.ready["session"]
    c.say("the laptop", until="result")
    log = next(p for p in service.log_dir.glob(f"serve-*-{sid}.jsonl"))
    events = [json.loads(ln)["kind"] for ln in log.read_text().splitlines()]
    assert events[0] == "session" and {"heard", "parsed", "matched", "grounded", "said", "result"} <= set(events)
    c.close()


def test_spoken_session_over_wav_bytes_and_base64(server, synth):  # noqa: F811
    srv, _ = server
    c = Client(srv.url)
    c.send_bytes(synth("the cup").read_bytes())              # a binary WAV message
    got = c.until("prompt", timeout=120)
    heard = got[0]
    assert heard["type"] == "heard" and heard["source"] == "speech" and "cup" in heard["text"]
    assert "heard_text" in heard and isinstance(heard["repairs"], list)
    assert got[-1]["kind"] == "question"
    third = got[-1]["options"][2]
    c.send(type="audio", wav_b64=b64(synth("the third one").read_bytes()))   # the same as JSON
    got = c.until("result", timeout=120)
    assert got[0]["source"] == "speech"
    assert got[-1]["result"]["object_id"] == third["object_id"]
    c.close()


def test_prompt_audio_on_request(server):
    srv, _ = server
    c = Client(srv.url, query="audio=1")
    greeting = c.seen[-1]
    assert greeting["type"] == "prompt" and "audio_wav_b64" in greeting
    import base64
    wav = base64.b64decode(greeting["audio_wav_b64"])
    assert wav[:4] == b"RIFF" and len(wav) > 10_000
    c.send(type="hello", prompt_audio=False)
    assert c.until("hello")[-1]["prompt_audio"] is False
    assert "audio_wav_b64" not in c.say("the cup")[-1]
    c.close()


def test_two_concurrent_sessions_keep_their_own_dialogue(server):
    srv, _ = server
    a, b = Client(srv.url), Client(srv.url)
    qa = a.say("the cup")[-1]
    qb = b.say("the plate")[-1]
    assert qa["kind"] == "question" and qb["kind"] == "question"
    assert a.ready["session"] != b.ready["session"]
    results: dict = {}

    def answer(name, client, text):
        results[name] = client.say(text, until="result")[-1]["result"]

    threads = [threading.Thread(target=answer, args=("a", a, "the first one")),
               threading.Thread(target=answer, args=("b", b, "the second one"))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert results["a"]["object_id"] == qa["options"][0]["object_id"] and results["a"]["name"] == "cup"
    assert results["b"]["object_id"] == qb["options"][1]["object_id"] and results["b"]["name"] == "plate"
    a.close()
    b.close()


def test_wrong_or_missing_token_is_refused_on_every_door(server):
    from websockets.exceptions import InvalidStatus

    srv, _ = server
    for token in (None, "wrong-token-000000"):
        with pytest.raises(InvalidStatus) as err:
            Client(srv.url, token=token)
        assert err.value.response.status_code == 401
        hdrs = {"Authorization": f"Bearer {token}"} if token else {}
        for path in ("/", "/healthz", "/v1/scene", "/v1/frame.png"):
            r = httpx.get(srv.url + path, headers=hdrs)
            assert r.status_code == 401 and "token" in r.json()["error"], path
        assert httpx.post(srv.url + "/v1/frame", content=b"x", headers=hdrs).status_code == 401
    assert httpx.get(srv.url + "/healthz", params={"token": TOKEN}).status_code == 200
    assert httpx.get(srv.url + "/healthz", headers={"X-Assistant-Token": TOKEN}).status_code == 200


def test_foreign_origin_is_refused_own_origin_accepted(server):
    from websockets.exceptions import InvalidStatus

    srv, _ = server
    with pytest.raises(InvalidStatus) as err:
        Client(srv.url, headers={"Origin": "http://evil.example"})
    assert err.value.response.status_code == 403
    r = httpx.post(srv.url + "/v1/frame", content=b"x", headers={**AUTH, "Origin": "http://evil.example"})
    assert r.status_code == 403
    own = Client(srv.url, headers={"Origin": f"http://127.0.0.1:{srv.port}"})
    assert own.ready["type"] == "ready"
    own.close()


def test_bad_messages_get_one_error_line_and_the_connection_stays(server):
    srv, _ = server
    c = Client(srv.url)
    c.send_bytes(b"\xff\xd8\xff" + bytes(2_100_000))            # a "JPEG" over the 2 MB frame limit
    err = c.until("error")[-1]
    assert err["error"].startswith("frame too large: expected at most 2000000 bytes")
    for bad, want in (("not json", "expected a JSON object"), ('{"type": "dance"}', "expected type one of"),
                      ('{"type": "text", "text": 5}', "text: expected a string"),
                      (json.dumps({"type": "text", "text": "x" * 5000}), "text too long"),
                      ('{"type": "audio", "wav_b64": "aGVsbG8="}', "audio: expected WAV bytes"),
                      ('{"type": "text", "text": "hi", "v": 7}', "expected protocol version 1"),
                      ('{"type": "ping", "v": true}', "expected protocol version 1"),
                      ("[" * 30_000 + "]" * 30_000, "expected a JSON object, got JSON nested too deeply"),
                      ("[" * 100_000 + "]" * 100_000, "expected a message over 65536 characters to be a frame"),
                      ('{"type": "text", "text": "\\ud800 cup"}', "text: expected valid Unicode")):
        c.ws.send(bad)
        msg = c.until("error")[-1]
        assert msg["error"].startswith(want) and "\n" not in msg["error"], msg
    c.send_bytes(b"hello there")
    assert "expected WAV, JPEG or PNG" in c.until("error")[-1]["error"]
    c.send(type="frame", image_b64=b64(b"\xff\xd8\xff" + bytes(1_999_000)))   # at the bound, as base64 in JSON
    assert c.until("error")[-1]["error"].startswith("frame: a JPEG whose header gives no width and height")
    c.send(type="frame", image_b64=b64(b"\xff\xd8\xff" + bytes(2_100_000)))   # the same, as base64 in JSON
    assert c.until("error")[-1]["error"].startswith("frame too large: expected at most 2000000 bytes")
    c.send_bytes(b"RIFF\x00\x00\x00\x00WAVEjunk")
    assert "WAV" in c.until("error")[-1]["error"]
    assert c.say("the cup")[-1]["kind"] == "question"          # still talking
    c.send(type="cancel")
    assert c.until("result")[-1]["result"]["status"] == "cancelled"
    c.close()


def test_client_vanishing_mid_question_ends_its_command_and_frees_the_session(server):
    srv, service = server
    c = Client(srv.url)
    sid = c.ready["session"]
    assert c.say("the cup")[-1]["kind"] == "question"
    c.ws.close()
    deadline = time.monotonic() + 10
    while sid in service.sessions and time.monotonic() < deadline:
        time.sleep(0.05)
    assert sid not in service.sessions
    log = next(service.log_dir.glob(f"serve-*-{sid}.jsonl"))
    records = [json.loads(ln) for ln in log.read_text().splitlines()]
    assert records[-1]["kind"] == "result" and records[-1]["status"] == "no_reply"
    other = Client(srv.url)
    assert other.say("the laptop", until="result")[-1]["result"]["name"] == "laptop"
    other.close()


def test_http_scene_health_and_annotated_frame(server):
    from perception.vision.annotate import OPTION_COLOURS_BGR

    srv, service = server
    h = httpx.get(srv.url + "/healthz", headers=AUTH).json()
    assert h["ok"] and h["models"]["sentence"] == "loaded" and h["uptime_s"] > 0 and "recogniser" in h["models"]
    scene = httpx.get(srv.url + "/v1/scene", headers=AUTH).json()
    assert scene["format"] == "igsg-scene/1" and len(scene["objects"]) == 16
    c = Client(srv.url)
    q = c.say("the cup")[-1]
    r = httpx.get(srv.url + "/v1/frame.png", params={"session": c.ready["session"]}, headers=AUTH)
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    img = cv2.imdecode(np.frombuffer(r.content, np.uint8), cv2.IMREAD_COLOR)
    assert img.shape[1::-1] == tuple(service.view.scene.image_size_wh)
    for o in q["options"]:          # each option's box is drawn in its number's colour
        x, y, w, h_ = (int(v) for v in o["box_xywh"])
        edge = img[y + h_ // 2, x]
        assert np.abs(edge.astype(int) - OPTION_COLOURS_BGR[o["number"] - 1]).max() < 40, o
    assert httpx.get(srv.url + "/v1/frame.png", params={"session": "nope"}, headers=AUTH).status_code == 404
    for method, path, status in (("GET", "/no/such/path", 404), ("GET", "/v1/frame", 405), ("POST", "/healthz", 405)):
        r = httpx.request(method, srv.url + path, headers=AUTH)    # every error is {"error": "one line"}
        assert r.status_code == status and path in r.json()["error"], r.text
    c.close()


@pytest.fixture()
def frame_server(tmp_path):
    srv, service = start_server("--max-frame-bytes", "3000000", log_dir=tmp_path)
    yield srv, service
    srv.stop()


def _png(image) -> bytes:
    return cv2.imencode(".png", image)[1].tobytes()


def test_synthesised_frame_replaces_the_scene(frame_server):
    srv, service = frame_server
    image = np.full((240, 320, 3), 200, np.uint8)
    cv2.rectangle(image, (40, 40), (120, 160), (0, 0, 255), -1)
    c = Client(srv.url)
    c.send(type="frame", image_b64=b64(_png(image)))
    scene = c.until("scene")[-1]
    assert scene["version"] == 2 and scene["image_size_wh"] == [320, 240]
    assert service.view.scene.image_size_wh == (320, 240)
    got = c.say("the cup")                     # grounded in the new (empty of cups) frame
    assert "cup" in got[-1]["text"] and got[-1]["kind"] != "question"
    r = httpx.get(srv.url + "/v1/frame.png", headers=AUTH)
    assert cv2.imdecode(np.frombuffer(r.content, np.uint8), cv2.IMREAD_COLOR).shape == (240, 320, 3)
    bad = httpx.post(srv.url + "/v1/frame", content=b"\x89PNG\r\n\x1a\n" + b"0" * 64, headers=AUTH)
    assert bad.status_code == 400 and "frame" in bad.json()["error"]
    big = httpx.post(srv.url + "/v1/frame", content=b"\xff\xd8\xff" + bytes(3_100_000), headers=AUTH)
    assert big.status_code == 413 and "too large" in big.json()["error"]
    c.close()


def test_photo_frame_from_shared_grounds_in_the_photo(frame_server):
    srv, service = frame_server
    photo = need_shared(SHARED / "data" / "coco" / "images" / "000000000009.jpg")
    r = httpx.post(srv.url + "/v1/frame", content=photo.read_bytes(), headers=AUTH)
    assert r.status_code == 200
    summary = r.json()
    assert summary["objects"] > 0 and any(d["name"] == "bowl" for d in summary["detections"])
    c = Client(srv.url)
    got = c.say("the bowl", until="prompt")
    if got[-1]["kind"] == "question":
        assert all(o["words"] and len(o["box_xywh"]) == 4 for o in got[-1]["options"])
        got = c.say("the first one", until="result")
    else:
        got = c.until("result")
    result = got[-1]["result"]
    assert result["status"] == "grounded" and result["name"] == "bowl"
    assert result["image_size_wh"] == list(service.view.scene.image_size_wh)
    c.close()


def test_protocol_messages_unit():
    from assistant.protocol import Limits, ProtocolError, parse_binary_message, parse_text_message, prompt_message
    from dialogue.channel import Prompt

    lim = Limits(max_frame_bytes=16, max_audio_bytes=16)
    assert parse_text_message('{"type": "text", "text": "the cup"}', lim).text == "the cup"
    assert parse_binary_message(b"RIFF\0\0\0\0WAVE", lim).kind == "audio"
    with pytest.raises(ProtocolError, match="audio \\(WAV\\) too large"):
        parse_binary_message(b"RIFF\0\0\0\0WAVE" + bytes(20), lim)
    with pytest.raises(ValueError, match="expected max_text_chars a positive integer"):
        Limits(max_text_chars=0)
    msg = prompt_message(Prompt("Which colour?", "question", ("the gray one", "the red one"), (None, None),
                                ((1, 2), (3,))), None, "reply")
    assert [o["number"] for o in msg["options"]] == [1, 2]
    assert [m["object_id"] for m in msg["options"][0]["members"]] == [1, 2]


def test_cli_refuses_other_hosts_without_a_token(capsys, monkeypatch):
    from assistant.cli import main

    monkeypatch.delenv("ASSISTANT_TOKEN", raising=False)
    assert main(["serve", "--host", "0.0.0.0", "--no-log"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "expected a token (--token-file" in err[0]
    assert main(["serve", "--token", "short", "--no-log"]) == 2
    assert "at least 8 characters" in capsys.readouterr().err
    assert main(["serve", "--live", "--no-log"]) == 2
    assert "--live is not used by serve" in capsys.readouterr().err


def test_sessions_opened_at_once_never_pass_the_limit(monkeypatch):
    """Eight sessions opened at the same moment against ``--max-sessions 3``: three open, five are
    refused with the limit's line (each open is slowed, so that they overlap)."""
    import threading
    import time

    from assistant import service as service_module
    from assistant.serve import build_app, build_serve_parser
    from assistant.service import ServiceError

    class SlowLog(service_module.SessionLog):
        def __init__(self, path):
            time.sleep(0.05)
            super().__init__(path)

    monkeypatch.setattr(service_module, "SessionLog", SlowLog)
    _, service, _ = build_app(build_serve_parser().parse_args(["--no-log", "--token", TOKEN, "--max-sessions", "3"]))
    gate = threading.Barrier(8)
    opened, refused = [], []

    def open_one():
        gate.wait()
        try:
            opened.append(service.open_session())
        except ServiceError as exc:
            refused.append(str(exc))

    threads = [threading.Thread(target=open_one) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert len(opened) == 3 and len(service.sessions) == 3
    assert refused == ["too many sessions: expected at most 3 at once"] * 5
    for sess in opened:
        service.close_session(sess)
    assert service.open_session() is not None  # the slots are free again
