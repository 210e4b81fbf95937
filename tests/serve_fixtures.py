"""Helpers for the service tests: the real server (uvicorn, in a thread, on 127.0.0.1 and a free
port) and a small synchronous client over the real ``websockets`` library."""
from __future__ import annotations

import base64
import json
import time
from pathlib import Path

TOKEN = "test-token-0123456789"


def start_server(*extra: str, log_dir: Path | None = None, token: str | None = TOKEN):
    """(ServerThread, Service) for ``assistant serve`` arguments ``extra`` (the demo scene by default)."""
    from assistant.serve import ServerThread, build_app, build_serve_parser

    argv = [*(["--token", token] if token else []), *(["--log-dir", str(log_dir)] if log_dir else ["--no-log"]), *extra]
    args = build_serve_parser().parse_args(argv)
    app, service, limits = build_app(args)
    timeouts = {"header_timeout_s": args.header_timeout_s} if hasattr(args, "header_timeout_s") else {}
    return ServerThread(app, limits, **timeouts).start(), service


class Client:
    """One WebSocket session; ``until(kind)`` collects messages up to the first of that type."""

    def __init__(self, base_url: str, token: str | None = TOKEN, query: str = "", headers: dict | None = None) -> None:
        from websockets.sync.client import connect

        url = base_url.replace("http://", "ws://") + "/v1/session" + (f"?{query}" if query else "")
        hdrs = dict(headers or {})
        if token:
            hdrs["Authorization"] = f"Bearer {token}"
        self.ws = connect(url, additional_headers=hdrs, max_size=None, open_timeout=10).__enter__()
        self.seen: list[dict] = []
        self.ready = self.until("prompt")[0]   # ready, then the greeting

    def send(self, **msg) -> None:
        self.ws.send(json.dumps(msg))

    def send_bytes(self, data: bytes) -> None:
        self.ws.send(data)

    def recv(self, timeout: float = 60.0) -> dict:
        msg = json.loads(self.ws.recv(timeout=timeout))
        self.seen.append(msg)
        return msg

    def until(self, kind: str, timeout: float = 60.0) -> list[dict]:
        got = []
        deadline = time.monotonic() + timeout
        while True:
            msg = self.recv(max(0.1, deadline - time.monotonic()))
            got.append(msg)
            if msg["type"] == kind:
                return got

    def say(self, text: str, until: str = "prompt") -> list[dict]:
        self.send(type="text", text=text)
        return self.until(until)

    def close(self) -> None:
        self.ws.close()


def raw_http(port: int, request: bytes, timeout: float = 10.0) -> bytes:
    """Send ``request`` as is on a new socket to 127.0.0.1:``port``; what comes back until close or timeout."""
    import socket

    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as sock:
        sock.sendall(request)
        got = b""
        try:
            while chunk := sock.recv(65536):
                got += chunk
                if b"\r\n\r\n" in got and request.startswith(b"GET /v1/session"):
                    break
        except TimeoutError:
            pass
        return got


def status_of(response: bytes) -> int:
    line = response.split(b"\r\n", 1)[0].split()
    return int(line[1]) if len(line) > 1 and line[1].isdigit() else 0


def b64(data: bytes) -> str:
    return base64.b64encode(data).decode("ascii")


def kinds(msgs: list[dict]) -> list[str]:
    return [m["type"] for m in msgs]
