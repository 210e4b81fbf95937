"""``assistant serve``: the assistant as a local WebSocket and HTTP service with a live web view.

    assistant serve [--host 127.0.0.1] [--port 8765] [--token T] [scene, policy and --asr options]

Binds 127.0.0.1 by default; any other host needs ``--token`` (or ``$ASSISTANT_TOKEN``). The
protocol is in docs/protocol.md; :class:`ServerThread` runs the same server in a thread (tests,
benchmarks).
"""
from __future__ import annotations

import argparse
import os
import socket
import sys
import threading
import time
from pathlib import Path

from assistant.protocol import Limits

__all__ = ["main", "build_serve_parser", "ServerThread", "build_app", "ServeError", "LOOPBACK", "TOKEN_ENV"]

LOOPBACK = ("127.0.0.1", "localhost", "::1")
TOKEN_ENV = "ASSISTANT_TOKEN"
_NOT_FOR_SERVE = ("live", "recorded", "audio_out", "output", "annotate", "log")


class ServeError(Exception):
    """A start-up problem: one line, exit status 2."""


def build_serve_parser() -> argparse.ArgumentParser:
    from assistant.cli import build_parser

    p = build_parser()
    p.prog = "assistant serve"
    for action in p._actions:   # the CLI's session-only options are refused by serve: keep them out of --help
        if action.dest in (*_NOT_FOR_SERVE, "quiet", "silence_s", "no_speech_timeout_s"):
            action.help = argparse.SUPPRESS
    p.description = ("Serve the assistant over WebSocket (/v1/session) and HTTP (/v1/scene, /v1/frame.png, "
                     "POST /v1/frame, /healthz) with a live web view at /. Protocol: docs/protocol.md.")
    s = p.add_argument_group("service")
    s.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1; any other needs --token)")
    s.add_argument("--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)")
    s.add_argument("--token", help=f"a secret every request must carry (default ${TOKEN_ENV})")
    s.add_argument("--allow-origin", action="append", default=[], metavar="ORIGIN",
                   help="another browser origin allowed to open sessions, e.g. https://robot.local:8443 (repeatable)")
    s.add_argument("--log-dir", help="folder for one JSON-lines log per session (default ~/.local/state/igsg-assistant/)")
    s.add_argument("--max-frame-bytes", type=int, default=Limits.max_frame_bytes, help="largest frame accepted")
    s.add_argument("--max-audio-bytes", type=int, default=Limits.max_audio_bytes, help="largest WAV utterance accepted")
    s.add_argument("--max-text-chars", type=int, default=Limits.max_text_chars, help="longest typed message accepted")
    s.add_argument("--max-sessions", type=int, default=64, help="sessions at once (default 64)")
    s.add_argument("--tls-cert", help="certificate (PEM) for HTTPS; browsers allow the microphone only over HTTPS "
                                      "(or on localhost)")
    s.add_argument("--tls-key", help="private key (PEM) for --tls-cert")
    return p


def _limits(args: argparse.Namespace) -> Limits:
    try:
        frame, audio = args.max_frame_bytes, args.max_audio_bytes
        # A WebSocket message may be twice the largest bound in base64, so a frame or a WAV over its
        # bound (JSON or binary) gets the one-line error and the connection stays; only a message
        # beyond that is cut off by the server (close code 1009).
        return Limits(max_message_bytes=2 * (max(frame, audio) * 4 // 3) + 4096, max_frame_bytes=frame,
                      max_audio_bytes=audio, max_text_chars=args.max_text_chars)
    except ValueError as exc:
        raise ServeError(str(exc)) from None


def build_app(args: argparse.Namespace):
    """(Starlette app, Service, Limits) from parsed ``assistant serve`` arguments."""
    from perception.vision.detector import DetectorOptions, parse_class_thresholds

    from assistant.cli import CliError, _options
    from assistant.paths import default_log_path
    from assistant.service import Service, ServiceError
    from assistant.web_app import AccessPolicy, create_app
    from assistant.wiring import SceneSource, WiringError, speech_options

    for name in _NOT_FOR_SERVE:
        if getattr(args, name, None):
            hint = "; use --log-dir" if name == "log" else ""
            raise ServeError(f"--{name.replace('_', '-')} is not used by serve (clients send audio and get results "
                             f"over the session protocol){hint}")
    chosen = [x for x in ("scene", "image", "camera", "sgb") if getattr(args, x) is not None]
    if len(chosen) > 1:
        raise ServeError(f"expected one of --scene, --image, --camera, --sgb, got {', '.join('--' + c for c in chosen)}")
    token = args.token if args.token is not None else os.environ.get(TOKEN_ENV) or None
    if token is not None and len(token) < 8:
        raise ServeError(f"expected a token of at least 8 characters, got {len(token)}")
    if args.host not in LOOPBACK and not token:
        raise ServeError(f"expected --token (or ${TOKEN_ENV}) to serve on {args.host}: only 127.0.0.1 is open without one")
    if bool(args.tls_cert) != bool(args.tls_key):
        raise ServeError("expected both --tls-cert and --tls-key, or neither")
    if not 0 <= args.port <= 65535:
        raise ServeError(f"expected a port in 0..65535, got {args.port}")
    limits = _limits(args)
    try:
        options = _options(args)
        speech = speech_options(args)
        detector = DetectorOptions(score_min=args.score_min, class_score_min=parse_class_thresholds(args.class_score_min))
    except (CliError, WiringError, ValueError) as exc:
        raise ServeError(str(exc)) from None
    log_dir = None if args.no_log else Path(args.log_dir) if args.log_dir else default_log_path().parent
    if log_dir is not None:
        try:
            log_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ServeError(f"cannot write session logs to {log_dir}: {exc.strerror or exc}") from None
    try:
        source = SceneSource(args)
        service = Service(source, options, speech, limits, log_dir=log_dir, detector_options=detector,
                          max_sessions=args.max_sessions)
    except (WiringError, ServiceError) as exc:
        raise ServeError(str(exc)) from None
    access = AccessPolicy(token=token, allowed_origins=tuple(o.rstrip("/") for o in args.allow_origin))
    return create_app(service, access, limits), service, limits


def _bind(host: str, port: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    # accepted connections inherit it: a prompt right after "heard" must not wait for a delayed ACK (~40 ms)
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise ServeError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def _server(app, limits: Limits, tls: tuple[str, str] | None = None):
    import uvicorn

    config = uvicorn.Config(app, log_level="warning", ws_max_size=limits.max_message_bytes, ws_ping_interval=20.0,
                            ws_ping_timeout=20.0, lifespan="off", access_log=False,
                            ssl_certfile=tls[0] if tls else None, ssl_keyfile=tls[1] if tls else None)
    return uvicorn.Server(config)


class ServerThread:
    """The real server (uvicorn) on ``host`` and a free port, in a daemon thread."""

    def __init__(self, app, limits: Limits, host: str = "127.0.0.1", port: int = 0) -> None:
        self.sock = _bind(host, port)
        self.host, self.port = host, self.sock.getsockname()[1]
        self.server = _server(app, limits)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True,
                                       name="assistant-serve")

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def start(self, timeout_s: float = 30.0) -> "ServerThread":
        self.thread.start()
        t0 = time.monotonic()
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() - t0 > timeout_s:
                raise ServeError("the server did not start")
            time.sleep(0.02)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=10)
        self.sock.close()


def main(argv: list[str] | None = None) -> int:
    args = build_serve_parser().parse_args(argv)
    try:
        app, service, limits = build_app(args)
        sock = _bind(args.host, args.port)
    except ServeError as exc:
        print(f"assistant serve: {exc}", file=sys.stderr)
        return 2
    host, port = sock.getsockname()[:2]
    scheme = "https" if args.tls_cert else "http"
    shown = f"[{host}]" if ":" in host else host
    view = service.view
    print(f"assistant serve: listening on {scheme}://{shown}:{port}/ (web view; WebSocket /v1/session); "
          f"scene: {view.scene.source} ({len(view.scene.objects)} objects); policy {service.options.policy}; "
          f"logs: {service.log_dir or 'none'}" + ("; token required (?token=...)" if _token_set(args) else ""),
          file=sys.stderr, flush=True)
    server = _server(app, limits, (args.tls_cert, args.tls_key) if args.tls_cert else None)
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()
        service.source.close()
    return 0


def _token_set(args: argparse.Namespace) -> bool:
    return bool(args.token or os.environ.get(TOKEN_ENV))
