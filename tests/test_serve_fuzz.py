"""A hypothesis-driven message fuzzer for ``assistant serve``: messages of every shape, near-valid
and hostile, first against the pure protocol checks, then over one real WebSocket session. Every
answer must be a well-formed server message (an ``error`` one line), and the session must keep
answering afterwards."""
from __future__ import annotations

import base64
import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from assistant.protocol import CLIENT_TYPES, Limits, ProtocolError, parse_binary_message, parse_text_message
from serve_fixtures import Client, start_server

SERVER_TYPES = {"ready", "prompt", "heard", "result", "scene", "error", "hello", "pong", "end", "bye"}
LIMITS = Limits(max_frame_bytes=4096, max_audio_bytes=4096, max_text_chars=200)

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**40, 10**40), st.floats(allow_nan=False),
                    st.text(max_size=30))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                      max_leaves=12)
byte_heads = st.sampled_from([b"", b"RIFF\x00\x00\x00\x00WAVE", b"\xff\xd8\xff", b"\xff\xd8\xff\xff\xc0\x00\x11",
                              b"\x89PNG\r\n\x1a\n", b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR", b"GIF89a", b"II*\x00"])
blobs = st.builds(lambda head, tail: head + tail, byte_heads, st.binary(max_size=64))


@st.composite
def messages(draw) -> str:
    """A text message: a JSON object near the protocol (a real type, maybe wrong fields), any JSON
    value, or text that is not JSON at all."""
    shape = draw(st.sampled_from(["near", "near", "near", "any", "raw"]))
    if shape == "raw":
        return draw(st.text(max_size=60))
    if shape == "any":
        return json.dumps(draw(values))
    msg: dict = {"type": draw(st.one_of(st.sampled_from(CLIENT_TYPES), scalars))}
    if draw(st.booleans()):
        msg["v"] = draw(st.one_of(st.just(1), scalars))
    field = draw(st.sampled_from(["text", "wav_b64", "image_b64", "prompt_audio", "extra"]))
    if field in ("wav_b64", "image_b64") and draw(st.booleans()):
        msg[field] = base64.b64encode(draw(blobs)).decode("ascii")
    elif field == "text" and draw(st.booleans()):
        # never a quit phrase: the session must go on
        msg[field] = draw(st.text(max_size=40).filter(lambda t: "quit" not in t.lower() and "bye" not in t.lower()
                                                      and "exit" not in t.lower() and "done" not in t.lower()))
    else:
        msg[field] = draw(values)
    return json.dumps(msg, ensure_ascii=draw(st.booleans()))


@settings(max_examples=400, deadline=None)
@given(messages())
def test_every_text_message_is_a_message_or_one_protocol_line(raw):
    try:
        msg = parse_text_message(raw, LIMITS)
    except ProtocolError as exc:
        assert str(exc) and "\n" not in str(exc)
    else:
        assert msg.kind in CLIENT_TYPES


@settings(max_examples=200, deadline=None)
@given(blobs)
def test_every_binary_message_is_a_message_or_one_protocol_line(data):
    try:
        msg = parse_binary_message(data, LIMITS)
    except ProtocolError as exc:
        assert str(exc) and "\n" not in str(exc)
    else:
        assert msg.kind in ("audio", "frame")


@pytest.fixture(scope="module")
def fuzz_session():
    srv, _ = start_server("--lexical", "--max-frame-bytes", "65536", "--max-audio-bytes", "65536",
                          "--idle-timeout-s", "0")
    client = Client(srv.url)
    yield client
    client.close()
    srv.stop()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(messages(), blobs))
def test_the_service_answers_every_message_and_goes_on(fuzz_session, raw):
    c = fuzz_session
    if isinstance(raw, bytes):
        c.send_bytes(raw)
    else:
        c.ws.send(raw)
    # the marker goes through the session's line in order (a ping is answered at once), so that
    # everything before it has been answered; it also turns off prompt audio a fuzzed hello asked for
    c.send(type="hello", prompt_audio=False)
    got = c.until("hello", timeout=60)
    while got[-1].get("prompt_audio") is not False:
        got += c.until("hello", timeout=60)
    for m in got:
        assert m.get("v") == 1 and m["type"] in SERVER_TYPES, m
        if m["type"] == "error":
            assert m["error"] and "\n" not in m["error"] and "internal error" not in m["error"], m
    assert "end" not in [m["type"] for m in got] and "bye" not in [m["type"] for m in got]
    if any(m["type"] == "prompt" and m.get("expect") == "reply" for m in got):
        c.send(type="cancel")              # leave no question open for the next example
        c.until("result", timeout=60)
