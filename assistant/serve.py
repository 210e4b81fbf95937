"""``assistant serve``: the assistant as a local WebSocket and HTTP service with a live web view.

    assistant serve [--host 127.0.0.1] [--port 8765] [--token-file F] [scene, policy and --asr options]

Binds 127.0.0.1 by default; any other host needs a token (``--token-file``, ``$ASSISTANT_TOKEN``
or ``--token``). The protocol, every bound and every timeout are in docs/protocol.md;
:class:`ServerThread` runs the same server in a thread (tests, benchmarks).
"""
from __future__ import annotations

import argparse
import os
import re
import socket
import sys
import threading
import time
from pathlib import Path

from assistant.argtypes import OneLineParser, nonneg_float, positive_float, positive_int
from assistant.options import OptionsError, add_session_arguments, check_one_source, dialogue_options
from assistant.protocol import Limits

__all__ = ["main", "build_serve_parser", "ServerThread", "build_app", "ServeError", "LOOPBACK", "TOKEN_ENV",
           "HEADER_TIMEOUT_S"]

LOOPBACK = ("127.0.0.1", "localhost", "::1")
TOKEN_ENV = "ASSISTANT_TOKEN"
HEADER_TIMEOUT_S = 10.0
_HOST_NAME = re.compile(r"(?i)[a-z0-9_]([a-z0-9_-]{0,61}[a-z0-9_])?(\.[a-z0-9_]([a-z0-9_-]{0,61}[a-z0-9_])?)*\.?")
# the terminal session's options: refused by serve with a line saying so (hidden from --help)
_NOT_FOR_SERVE = {"--live": 0, "--recorded": 1, "--audio-out": 1, "--output": 1, "--annotate": 1, "--log": 1,
                  "--quiet": 0, "--silence-s": 1, "--no-speech-timeout-s": 1}


class ServeError(Exception):
    """A start-up problem: one line, exit status 2."""


def build_serve_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="assistant serve", description=(
        "Serve the assistant over WebSocket (/v1/session) and HTTP (/v1/scene, /v1/frame.png, POST /v1/frame, "
        "/healthz) with a live web view at /. Protocol, bounds and timeouts: docs/protocol.md."))
    add_session_arguments(p, local=False)
    for flag, nargs in _NOT_FOR_SERVE.items():
        if nargs:
            p.add_argument(flag, help=argparse.SUPPRESS)
        else:
            p.add_argument(flag, action="store_true", help=argparse.SUPPRESS)
    s = p.add_argument_group("service")
    s.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1; any other needs a token)")
    s.add_argument("--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)")
    s.add_argument("--token-file", metavar="FILE", help="read the secret every request must carry from FILE (its first "
                                                        f"line); or set ${TOKEN_ENV}")
    s.add_argument("--token", help="the secret itself (visible in the process list: prefer --token-file or "
                                   f"${TOKEN_ENV})")
    s.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                   help="another name this service answers to in the Host header, e.g. robot.local (repeatable); "
                        "the bound address and localhost always are")
    s.add_argument("--allow-origin", action="append", default=[], metavar="ORIGIN",
                   help="another browser origin allowed to open sessions, e.g. https://robot.local:8443 (repeatable)")
    s.add_argument("--no-log", action="store_true", help="keep no session logs")
    s.add_argument("--log-dir", help="folder for one JSON-lines log per session (default ~/.local/state/igsg-assistant/)")
    s.add_argument("--log-keep", default="1000", metavar="N|Nd",
                   help="keep the newest N session logs, or those of the last N days with Nd (default 1000)")
    s.add_argument("--max-frame-bytes", type=int, default=Limits.max_frame_bytes, help="largest frame accepted")
    s.add_argument("--max-frame-pixels", type=int, default=Limits.max_frame_pixels,
                   help=f"largest frame in pixels, read from its header before decoding (default {Limits.max_frame_pixels})")
    s.add_argument("--max-audio-bytes", type=int, default=Limits.max_audio_bytes, help="largest WAV utterance accepted")
    s.add_argument("--max-text-chars", type=int, default=Limits.max_text_chars, help="longest typed message accepted")
    s.add_argument("--max-sessions", type=positive_int, default=64, help="sessions at once (default 64)")
    s.add_argument("--frame-workers", type=int, choices=(1, 2), default=None,
                   help="frames decoded and detected at once (default 2 with more than 2 CPUs, else 1)")
    s.add_argument("--idle-timeout-s", type=nonneg_float, default=600.0,
                   help="close a session with no command or reply for this long, with a 'bye' message "
                        "(default 600; 0: never)")
    s.add_argument("--header-timeout-s", type=positive_float, default=HEADER_TIMEOUT_S,
                   help=f"close a connection whose request headers take longer (default {HEADER_TIMEOUT_S:g})")
    s.add_argument("--body-timeout-s", type=positive_float, default=30.0,
                   help="refuse a POST whose body takes longer (408; default 30)")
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
                      max_audio_bytes=audio, max_text_chars=args.max_text_chars, max_frame_pixels=args.max_frame_pixels)
    except ValueError as exc:
        raise ServeError(str(exc)) from None


def read_token(args: argparse.Namespace) -> str | None:
    """The token from --token-file, else $ASSISTANT_TOKEN, else --token; None for none."""
    given = [name for name, v in (("--token-file", args.token_file), ("--token", args.token)) if v is not None]
    if len(given) > 1:
        raise ServeError("expected one of --token-file and --token, got both")
    if args.token_file is not None:
        try:
            text = Path(args.token_file).expanduser().read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            why = getattr(exc, "strerror", None) or "not UTF-8 text"
            raise ServeError(f"cannot read the token from {args.token_file}: {why}") from None
        token = (text.splitlines() or [""])[0].strip()
        if not token:
            raise ServeError(f"expected a token on the first line of {args.token_file}, got an empty line")
        return token
    return args.token if args.token is not None else os.environ.get(TOKEN_ENV) or None


def build_app(args: argparse.Namespace):
    """(Starlette app, Service, Limits) from parsed ``assistant serve`` arguments."""
    from perception.vision.detector import DetectorOptions, parse_class_thresholds

    from assistant.access import AccessPolicy, is_ip
    from assistant.paths import default_log_path
    from assistant.service import Service, ServiceError
    from assistant.web_app import create_app
    from assistant.wiring import SceneSource, WiringError, speech_options
    from assistant.workers import parse_log_keep

    for flag in _NOT_FOR_SERVE:
        if getattr(args, flag[2:].replace("-", "_"), None):
            hint = "; use --log-dir" if flag == "--log" else ""
            raise ServeError(f"{flag} is not used by serve (clients send audio and get results "
                             f"over the session protocol){hint}")
    token = read_token(args)
    if token is not None and len(token) < 8:
        raise ServeError(f"expected a token of at least 8 characters, got {len(token)}")
    if args.host not in LOOPBACK and not token:
        raise ServeError(f"expected a token (--token-file, ${TOKEN_ENV} or --token) to serve on {args.host}: "
                         f"only 127.0.0.1 is open without one")
    if bool(args.tls_cert) != bool(args.tls_key):
        raise ServeError("expected both --tls-cert and --tls-key, or neither")
    if not 0 <= args.port <= 65535:
        raise ServeError(f"expected a port in 0..65535, got {args.port}")
    for name in args.allow_host:
        if not _HOST_NAME.fullmatch(name.strip()) and not is_ip(name.strip().strip("[]")):
            raise ServeError(f"--allow-host: expected a host name such as robot.local (no port), got {name!r}")
    limits = _limits(args)
    try:
        log_keep = parse_log_keep(args.log_keep)
    except ValueError as exc:
        raise ServeError(f"--log-keep: {exc}") from None
    try:
        check_one_source(args)
        options = dialogue_options(args)
        speech = speech_options(args)
        detector = DetectorOptions(score_min=args.score_min, class_score_min=parse_class_thresholds(args.class_score_min))
    except (OptionsError, WiringError, ValueError) as exc:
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
                          max_sessions=args.max_sessions, log_keep=log_keep, frame_workers=args.frame_workers)
    except (WiringError, ServiceError) as exc:
        raise ServeError(str(exc)) from None
    access = AccessPolicy(token=token, allowed_origins=tuple(o.rstrip("/") for o in args.allow_origin),
                          bound_host=args.host, allowed_hosts=tuple(h.strip().strip("[]") for h in args.allow_host))
    app = create_app(service, access, limits, idle_timeout_s=args.idle_timeout_s or None,
                     body_timeout_s=args.body_timeout_s)
    return app, service, limits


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


def _http_protocol(header_timeout_s: float):
    """uvicorn's HTTP/1.1 protocol, closing a connection whose request headers have not all arrived
    within ``header_timeout_s`` (of connecting, or of the previous response); uvicorn alone waits
    for ever. A connection upgraded to a WebSocket is the WebSocket's from then on."""
    import h11
    from uvicorn.protocols.http.h11_impl import H11Protocol

    class TimedH11Protocol(H11Protocol):
        _header_timer = None

        def connection_made(self, transport) -> None:  # type: ignore[override]
            super().connection_made(transport)
            self._arm()

        def on_response_complete(self) -> None:
            super().on_response_complete()
            self._arm()

        def connection_lost(self, exc) -> None:
            if self._header_timer is not None:
                self._header_timer.cancel()
            super().connection_lost(exc)

        def _arm(self) -> None:
            if self._header_timer is not None:
                self._header_timer.cancel()
            self._header_timer = self.loop.call_later(header_timeout_s, self._headers_late)

        def _headers_late(self) -> None:
            self._header_timer = None
            waiting = self.conn.their_state is h11.IDLE   # no whole request line and headers yet
            if waiting and self.transport.get_protocol() is self and not self.transport.is_closing():
                self.transport.close()

    return TimedH11Protocol


def _server(app, limits: Limits, tls: tuple[str, str] | None = None, header_timeout_s: float = HEADER_TIMEOUT_S):
    import uvicorn

    # no per-message deflate: a compressed message costs the service CPU to inflate, up to the bound
    config = uvicorn.Config(app, log_level="warning", ws_max_size=limits.max_message_bytes, ws_ping_interval=20.0,
                            ws_ping_timeout=20.0, ws_max_queue=4, ws_per_message_deflate=False, lifespan="off",
                            access_log=False, http=_http_protocol(header_timeout_s),
                            ssl_certfile=tls[0] if tls else None, ssl_keyfile=tls[1] if tls else None)
    return uvicorn.Server(config)


class ServerThread:
    """The real server (uvicorn) on ``host`` and a free port, in a daemon thread."""

    def __init__(self, app, limits: Limits, host: str = "127.0.0.1", port: int = 0,
                 header_timeout_s: float = HEADER_TIMEOUT_S) -> None:
        self.sock = _bind(host, port)
        self.host, self.port = host, self.sock.getsockname()[1]
        self.server = _server(app, limits, header_timeout_s=header_timeout_s)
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
          f"logs: {service.log_dir or 'none'}" + ("; token required (?token=...)" if read_token(args) else ""),
          file=sys.stderr, flush=True)
    try:   # decoding and detection leave a core for the sessions' commands (this process is the service)
        import cv2

        cv2.setNumThreads(max(1, (os.cpu_count() or 1) - 1))
    except ImportError:  # pragma: no cover
        pass
    server = _server(app, limits, (args.tls_cert, args.tls_key) if args.tls_cert else None, args.header_timeout_s)
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()
        service.source.close()
    return 0

