#!/usr/bin/env python3
"""A robot controller's side of ``assistant serve``: send a typed or spoken command (and, if the
robot has a camera, its frame), answer the assistant's questions from the terminal, and print the
box it would hand to the arm. Protocol: docs/protocol.md.

    python scripts/robot_client.py "grab the cup"                      # type the answers when asked
    python scripts/robot_client.py --wav command.wav --frame photo.jpg --url ws://robot:8765/v1/session
    python scripts/robot_client.py "the cup" --answer "the second one"  # scripted answers, then stdin

The token comes from --token-file (its first line), --token or $ASSISTANT_TOKEN. Exit status 0 when grounded, 1 otherwise
(also when the service answers the command or the frame with an error: a robot must not act on a
box from a view it did not mean), 2 when the service cannot be reached or a file cannot be read.
"""
from __future__ import annotations

import argparse
import base64
import json
import os
import socket
import sys
from pathlib import Path

from websockets.exceptions import InvalidStatus, WebSocketException
from websockets.sync.client import connect


class ServiceSaidNo(Exception):
    """The service answered with an ``error`` message (its one line)."""


def _ask() -> str:
    """One answer from the terminal (the prompt on stderr: stdout carries only the result)."""
    print("you: ", end="", file=sys.stderr, flush=True)
    line = sys.stdin.readline()
    if not line:
        raise EOFError
    return line.strip()


def ground(url: str, token: str | None, command: str | None, wav: Path | None, frame: Path | None,
           answers: list[str]) -> dict | None:
    """One command to its result (the CLI's result JSON), or None when the session ended."""
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    with connect(url, additional_headers=headers, max_size=None, open_timeout=10) as ws:
        ws.socket.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)   # small messages go out at once
        def send(**msg) -> None:
            ws.send(json.dumps(msg))

        if frame is not None:
            send(type="frame", image_b64=base64.b64encode(frame.read_bytes()).decode())
        if wav is not None:
            send(type="audio", wav_b64=base64.b64encode(wav.read_bytes()).decode())
        else:
            send(type="text", text=command)
        for raw in ws:
            msg = json.loads(raw)
            if msg["type"] == "heard" and msg["source"] == "speech":
                print(f"heard: {msg['text']!r}", file=sys.stderr)
            elif msg["type"] == "error":     # a bad frame or utterance: stop rather than ground in a stale view
                raise ServiceSaidNo(msg["error"])
            elif msg["type"] == "prompt":
                print(f"assistant: {msg['text']}", file=sys.stderr)
                for o in msg["options"]:
                    print(f"  {o['number']}. {o['words']}  box_xywh={o['box_xywh']}", file=sys.stderr)
                # a question, or a hint asking for the command again ("I didn't understand ...")
                if msg["expect"] == "reply" or msg["kind"] == "hint":
                    reply = answers.pop(0) if answers else _ask()
                    send(type="text", text=reply)
            elif msg["type"] == "result":
                return msg["result"]
            elif msg["type"] == "end":
                return None
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", nargs="?", help="the command as text (or --wav)")
    ap.add_argument("--wav", type=Path, help="the command as a WAV recording")
    ap.add_argument("--frame", type=Path, help="a JPEG/PNG from the robot's camera to ground in")
    ap.add_argument("--answer", action="append", default=[], help="an answer to the next question (repeatable)")
    ap.add_argument("--url", default="ws://127.0.0.1:8765/v1/session", help="the service's session URL")
    ap.add_argument("--token-file", type=Path, help="read the service token from the first line of FILE")
    ap.add_argument("--token", default=None, help="the service token (visible in the process list: prefer "
                                                  "--token-file or $ASSISTANT_TOKEN)")
    args = ap.parse_args(argv)
    if args.token_file is not None and args.token is not None:
        ap.error("expected one of --token-file and --token, got both")
    if args.token_file is not None:
        try:
            args.token = (args.token_file.expanduser().read_text(encoding="utf-8").splitlines() or [""])[0].strip()
        except (OSError, UnicodeDecodeError) as exc:
            print(f"robot_client: --token-file: cannot read {str(args.token_file)!r}: "
                  f"{getattr(exc, 'strerror', None) or 'not UTF-8 text'}", file=sys.stderr)
            return 2
        if not args.token:
            print(f"robot_client: --token-file: expected a token on the first line of {str(args.token_file)!r}, "
                  "got an empty line", file=sys.stderr)
            return 2
    elif args.token is None:
        args.token = os.environ.get("ASSISTANT_TOKEN") or None
    if not args.command and not args.wav:
        ap.error("expected a command or --wav FILE")
    for flag, path in (("--wav", args.wav), ("--frame", args.frame)):
        if path is not None and not path.is_file():
            print(f"robot_client: {flag}: expected a readable file, got {str(path)!r} (no such file)", file=sys.stderr)
            return 2
    try:
        result = ground(args.url, args.token, args.command, args.wav, args.frame, list(args.answer))
    except ServiceSaidNo as exc:
        print(f"robot_client: the service refused: {exc}", file=sys.stderr)
        return 1
    except InvalidStatus as exc:     # the handshake refused: say why (the service's one-line reason)
        try:
            why = json.loads(exc.response.body)["error"]
        except (ValueError, TypeError, KeyError):
            why = exc.response.reason_phrase
        print(f"robot_client: cannot talk to {args.url}: HTTP {exc.response.status_code}: {why}", file=sys.stderr)
        return 2
    except (OSError, WebSocketException) as exc:
        print(f"robot_client: cannot talk to {args.url}: {exc}", file=sys.stderr)
        return 2
    except (EOFError, KeyboardInterrupt):
        print("robot_client: no answer given", file=sys.stderr)
        return 1
    if result is None or result["status"] != "grounded":
        print(f"not grounded: {result['status'] if result else 'session ended'}")
        return 1
    box = result["detection2d"]["bbox"]   # what the arm gets: centre and size in image pixels
    print(f"hand to the arm: {result['name']} (id {result['object_id']}) centre "
          f"({box['center']['position']['x']:.0f}, {box['center']['position']['y']:.0f}) "
          f"size {box['size_x']:.0f}x{box['size_y']:.0f} px, box_xywh {result['box_xywh']}")
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
