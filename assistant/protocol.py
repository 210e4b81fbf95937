"""The session protocol of ``assistant serve`` (version 1), as pure functions.

Messages are JSON objects with ``"type"`` and ``"v": 1`` (documented with examples in
docs/protocol.md). This module turns engine output (:class:`~dialogue.channel.Prompt`,
:class:`~dialogue.channel.Utterance`, :class:`~dialogue.result.GroundingResult`) into messages and
checks what a client sends; it does no I/O, so it is tested without a server.
"""
from __future__ import annotations

import base64
import binascii
import json
from dataclasses import dataclass
from typing import Any

from dialogue.channel import Prompt, Utterance
from dialogue.result import GroundingResult
from perception.scene import SceneGraph

__all__ = ["VERSION", "ProtocolError", "ClientMessage", "parse_text_message", "parse_binary_message",
           "sniff_bytes", "Limits", "SMALL_MESSAGE_CHARS", "MAX_LARGE_MESSAGE_ITEMS", "prompt_message", "heard_message", "result_message", "error_message",
           "scene_summary", "message"]

VERSION = 1
CLIENT_TYPES = ("hello", "text", "audio", "frame", "cancel", "ping")
# A message longer than this can only be a frame or an utterance (one long base64 string): it is
# parsed off the event loop, and may hold at most MAX_LARGE_MESSAGE_ITEMS of the characters that
# separate JSON values ("[", "{", ","), so that no message makes the parser build millions of objects.
SMALL_MESSAGE_CHARS = 64 * 1024
MAX_LARGE_MESSAGE_ITEMS = 64
MAX_NUMBER_DIGITS = 30


class ProtocolError(ValueError):
    """A client message that cannot be used; the text is the one line sent back as ``error``."""


@dataclass(frozen=True)
class ClientMessage:
    """One checked client message. ``kind``: hello, text, audio, frame, cancel, ping.
    ``text`` for text; ``data`` the raw bytes of audio (WAV) or a frame (JPEG/PNG);
    ``prompt_audio`` for hello (None: unchanged)."""

    kind: str
    text: str = ""
    data: bytes = b""
    prompt_audio: bool | None = None


def message(type_: str, **fields: Any) -> dict:
    """A server message: ``{"type": type_, "v": 1, ...fields}``."""
    return {"type": type_, "v": VERSION, **fields}


def error_message(text: str, **fields: Any) -> dict:
    return message("error", error=" ".join(str(text).split()) or "error", **fields)


def sniff_bytes(data: bytes) -> str | None:
    """"audio" for a WAV, "frame" for JPEG or PNG, else None."""
    if data[:4] == b"RIFF" and data[8:12] == b"WAVE":
        return "audio"
    if data[:3] == b"\xff\xd8\xff" or data[:8] == b"\x89PNG\r\n\x1a\n":
        return "frame"
    return None


def _describe_bytes(data: bytes) -> str:
    if not data:
        return "no bytes"
    head = data[:12]
    if all(32 <= b < 127 or b in (9, 10, 13) for b in head):
        return f"text ({head.decode('ascii', 'replace')!r}...)"
    return f"{len(data)} bytes starting {head[:4].hex()}"


def _check_unicode(text: str) -> None:
    """JSON lets a client send a lone surrogate (``"\\ud800"``), which no UTF-8 log or reply can hold."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise ProtocolError(f"text: expected valid Unicode, got a lone surrogate {text[exc.start]!r} "
                            f"at character {exc.start + 1}") from None


def parse_binary_message(data: bytes, limits: "Limits") -> ClientMessage:
    """A binary WebSocket message: WAV bytes (an utterance) or JPEG/PNG bytes (a frame)."""
    kind = sniff_bytes(data)
    if kind is None:
        raise ProtocolError(f"binary message: expected WAV, JPEG or PNG bytes, got {_describe_bytes(data)}")
    limits.check_bytes(kind, len(data))
    return ClientMessage(kind, data=data)


class _LongNumber(int):
    """A number of more digits than any field can mean, kept as its digit count (not converted)."""

    def __repr__(self) -> str:
        return f"a number of {int(self)} digits"


def _number(text: str) -> int:
    digits = len(text.lstrip("-"))
    return _LongNumber(digits) if digits > MAX_NUMBER_DIGITS else int(text)


def parse_text_message(raw: str, limits: "Limits") -> ClientMessage:
    """A JSON text message; :class:`ProtocolError` with one line for anything unusable. A message
    over the JSON bound, or a long one that is not one long string, is refused before parsing."""
    if len(raw) > limits.max_json_chars:
        raise ProtocolError(f"message too large: expected a JSON message of at most {limits.max_json_chars} "
                            f"characters (a frame or WAV at its bound, in base64), got {len(raw)}")
    if len(raw) > SMALL_MESSAGE_CHARS:
        items = raw.count(",") + raw.count("[") + raw.count("{")
        if items > MAX_LARGE_MESSAGE_ITEMS:
            raise ProtocolError(f"expected a message over {SMALL_MESSAGE_CHARS} characters to be a frame or audio "
                                f"(one base64 string), got {items} JSON values or more")
    try:
        data = json.loads(raw, parse_int=_number)
    except RecursionError:
        raise ProtocolError("expected a JSON object, got JSON nested too deeply to read") from None
    except json.JSONDecodeError as exc:
        raise ProtocolError(f"expected a JSON object, got unparsable text ({exc.msg} at column {exc.colno})") from None
    except ValueError as exc:   # e.g. a float too long for the float parser
        raise ProtocolError(f"expected a JSON object, got unparsable text ({(str(exc).splitlines() or ['?'])[0]})") from None
    if not isinstance(data, dict):
        raise ProtocolError(f"expected a JSON object, got {type(data).__name__}")
    kind = data.get("type")
    if kind not in CLIENT_TYPES:
        raise ProtocolError(f"expected type one of {', '.join(CLIENT_TYPES)}, got {kind!r}")
    v = data.get("v", VERSION)
    if isinstance(v, (bool, _LongNumber)) or not isinstance(v, int) or v != VERSION:   # true == 1 and 1.0 == 1 are not versions
        raise ProtocolError(f"expected protocol version {VERSION}, got {v!r}")
    if kind == "text":
        text = data.get("text")
        if not isinstance(text, str):
            raise ProtocolError(f"text: expected a string, got {type(text).__name__}")
        if len(text) > limits.max_text_chars:
            raise ProtocolError(f"text too long: expected at most {limits.max_text_chars} characters, got {len(text)}")
        _check_unicode(text)
        return ClientMessage("text", text=text)
    if kind in ("audio", "frame"):
        field_name = "wav_b64" if kind == "audio" else "image_b64"
        b64 = data.get(field_name)
        if not isinstance(b64, str):
            raise ProtocolError(f"{kind}: expected base64 bytes in {field_name!r}, got {type(b64).__name__}")
        limits.check_bytes(kind, len(b64) * 3 // 4)
        try:
            raw_bytes = base64.b64decode(b64, validate=True)
        except (binascii.Error, ValueError):
            raise ProtocolError(f"{kind}: expected base64 in {field_name!r}, got invalid base64") from None
        got = sniff_bytes(raw_bytes)
        if got != kind:
            want = "WAV" if kind == "audio" else "JPEG or PNG"
            raise ProtocolError(f"{kind}: expected {want} bytes, got {_describe_bytes(raw_bytes)}")
        return ClientMessage(kind, data=raw_bytes)
    if kind == "hello":
        pa = data.get("prompt_audio")
        if pa is not None and not isinstance(pa, bool):
            raise ProtocolError(f"hello: expected prompt_audio true or false, got {pa!r}")
        return ClientMessage("hello", prompt_audio=pa)
    return ClientMessage(kind)


@dataclass(frozen=True)
class Limits:
    """Bounded sizes: a whole message, a frame's bytes, an utterance's WAV bytes, typed text."""

    max_message_bytes: int = 24 * 1024 * 1024
    max_frame_bytes: int = 12 * 1024 * 1024
    max_audio_bytes: int = 4 * 1024 * 1024
    max_text_chars: int = 2000
    max_frame_pixels: int = 40_000_000

    @property
    def max_json_chars(self) -> int:
        """The longest JSON text message: a frame or a WAV at its bound in base64, and the envelope."""
        return 4 * -(-max(self.max_frame_bytes, self.max_audio_bytes) // 3) + 4096

    def __post_init__(self) -> None:
        for name in ("max_message_bytes", "max_frame_bytes", "max_audio_bytes", "max_text_chars", "max_frame_pixels"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
                raise ValueError(f"expected {name} a positive integer, got {v!r}")

    def check_bytes(self, kind: str, n: int) -> None:
        limit = self.max_audio_bytes if kind == "audio" else self.max_frame_bytes
        if n > limit:
            what = "audio (WAV)" if kind == "audio" else "frame"
            raise ProtocolError(f"{what} too large: expected at most {limit} bytes, got {n}")


def _option_entries(prompt: Prompt, scene: SceneGraph | None) -> list[dict]:
    def box(oid) -> list[float] | None:
        if scene is None or oid is None or not scene.has(oid):
            return None
        return [round(float(v), 2) for v in scene.object(oid).box_xywh]

    out = []
    for k, words in enumerate(prompt.options):
        oid = prompt.option_ids[k] if k < len(prompt.option_ids) else None
        entry: dict = {"number": k + 1, "words": words, "object_id": oid, "box_xywh": box(oid)}
        if prompt.option_groups and k < len(prompt.option_groups):
            entry["members"] = [{"object_id": m, "box_xywh": box(m)} for m in prompt.option_groups[k]]
        out.append(entry)
    return out


def prompt_message(prompt: Prompt, scene: SceneGraph | None, expect: str, audio_wav: bytes | None = None) -> dict:
    """``prompt``: what the assistant says; for a question each option's number, words, object id
    and box (group options also list their ``members``); ``expect``: command or reply next."""
    msg = message("prompt", text=prompt.text, kind=prompt.kind, options=_option_entries(prompt, scene), expect=expect)
    if audio_wav is not None:
        msg["audio_wav_b64"] = base64.b64encode(audio_wav).decode("ascii")
    return msg


def heard_message(utt: Utterance) -> dict:
    """``heard``: the text the dialogue got, and for speech what the recogniser heard and repaired."""
    msg = message("heard", text=utt.text, source=utt.source)
    if utt.heard_text is not None:
        msg["heard_text"] = utt.heard_text
        msg["repairs"] = [list(r) for r in utt.repairs]
        msg["confidence"] = None if utt.confidence is None else round(float(utt.confidence), 3)
        msg["duration_s"] = None if utt.duration_s is None else round(float(utt.duration_s), 3)
        if utt.info.get("rejected"):
            msg["rejected"] = utt.info["rejected"]
    return msg


def result_message(result: GroundingResult) -> dict:
    """``result``: exactly the CLI's result JSON line under ``"result"``."""
    return message("result", result=result.to_json())


def scene_summary(scene: SceneGraph, version: int) -> dict:
    return {"version": version, "source": scene.source, "image_id": scene.image_id,
            "image_size_wh": list(scene.image_size_wh) if scene.image_size_wh else None,
            "objects": len(scene.objects), "relations": len(scene.relations),
            "detections": [{"object_id": o.id, "name": o.name, "attributes": list(o.attributes),
                            "box_xywh": [round(float(v), 2) for v in o.box_xywh],
                            "score": o.score} for o in scene.objects]}
