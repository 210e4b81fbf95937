"""The Starlette application of ``assistant serve``: the WebSocket session protocol
(``/v1/session``), the HTTP endpoints and the web view.

Who may connect: with a token, every HTTP request and WebSocket handshake must carry it
(``Authorization: Bearer T``, ``X-Assistant-Token: T`` or ``?token=T``), compared in constant
time; a browser's ``Origin`` must be the page's own host (or one given with ``--allow-origin``)
for the WebSocket and for ``POST``. Blocking work (grounding, recognition, detection, speech)
runs in worker threads, so a slow or vanished client never holds up another session.
"""
from __future__ import annotations

import hmac
from dataclasses import dataclass
from importlib import resources
from typing import Any
from urllib.parse import urlsplit

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import HTTPConnection, Request
from starlette.responses import HTMLResponse, JSONResponse, Response
from starlette.routing import Route, WebSocketRoute
from starlette.websockets import WebSocket, WebSocketDisconnect

from dialogue.channel import Prompt, Utterance
from perception.vision.annotate import scene_to_json

from assistant.protocol import (ClientMessage, Limits, ProtocolError, error_message, heard_message, message,
                       parse_binary_message, parse_text_message, prompt_message, result_message, scene_summary)
from assistant.service import ServeSession, Service, ServiceError

__all__ = ["AccessPolicy", "create_app", "GREETING"]

GREETING = "What should I get? Type or say a command."
_CSP = ("default-src 'self'; img-src 'self' data: blob:; media-src 'self' data: blob:; connect-src 'self' ws: wss:; "
        "style-src 'self' 'unsafe-inline'; script-src 'self' 'unsafe-inline'")


@dataclass(frozen=True)
class AccessPolicy:
    """``token`` None: no token needed (loopback only, enforced by the CLI); ``allowed_origins``:
    browser origins accepted besides the page's own host."""

    token: str | None = None
    allowed_origins: tuple[str, ...] = ()

    def token_ok(self, conn: HTTPConnection) -> bool:
        if not self.token:
            return True
        auth = conn.headers.get("authorization", "")
        given = auth[7:].strip() if auth[:7].lower() == "bearer " else ""
        given = given or conn.headers.get("x-assistant-token", "") or conn.query_params.get("token", "")
        return hmac.compare_digest(given.encode("utf-8"), self.token.encode("utf-8"))

    def origin_ok(self, conn: HTTPConnection) -> bool:
        origin = conn.headers.get("origin")
        if origin is None:          # not a browser (robot controllers, curl): the token decides
            return True
        if origin.rstrip("/") in self.allowed_origins:
            return True
        return urlsplit(origin).netloc.lower() == conn.headers.get("host", "").lower() != ""

    def refuse(self, conn: HTTPConnection, check_origin: bool) -> tuple[int, str] | None:
        if not self.token_ok(conn):
            return 401, "expected a valid token (Authorization: Bearer T, X-Assistant-Token or ?token=), got " + (
                "a wrong one" if _has_token(conn) else "none")
        if check_origin and not self.origin_ok(conn):
            return 403, f"expected a request from this service's own page, got origin {conn.headers.get('origin')!r}"
        return None


def _has_token(conn: HTTPConnection) -> bool:
    return bool(conn.headers.get("authorization") or conn.headers.get("x-assistant-token")
                or conn.query_params.get("token"))


def _error(status: int, text: str) -> JSONResponse:
    return JSONResponse({"error": text}, status_code=status, headers={"Cache-Control": "no-store"})


def create_app(service: Service, access: AccessPolicy, limits: Limits) -> Starlette:
    page = (resources.files("assistant") / "web" / "index.html").read_text(encoding="utf-8")

    def guard(request: Request) -> JSONResponse | None:
        refused = access.refuse(request, check_origin=request.method not in ("GET", "HEAD"))
        return _error(*refused) if refused else None

    async def index(request: Request) -> Response:
        return guard(request) or HTMLResponse(page, headers={"Content-Security-Policy": _CSP, "Cache-Control": "no-store",
                                                             "X-Content-Type-Options": "nosniff"})

    async def healthz(request: Request) -> Response:
        return guard(request) or JSONResponse(service.health())

    async def scene(request: Request) -> Response:
        if (refused := guard(request)) is not None:
            return refused
        try:
            view, _ = service.session_for_picture(request.query_params.get("session"))
        except ServiceError as exc:
            return _error(404, str(exc))
        return JSONResponse({**scene_to_json(view.scene), "version": view.version}, headers={"Cache-Control": "no-store"})

    async def frame_png(request: Request) -> Response:
        if (refused := guard(request)) is not None:
            return refused
        try:
            png = await run_in_threadpool(service.frame_png, request.query_params.get("session"))
        except ServiceError as exc:
            return _error(404, str(exc))
        return Response(png, media_type="image/png", headers={"Cache-Control": "no-store"})

    async def post_frame(request: Request) -> Response:
        if (refused := guard(request)) is not None:
            return refused
        declared = request.headers.get("content-length", "")
        if declared.isdigit() and int(declared) > limits.max_frame_bytes:
            return _error(413, f"frame too large: expected at most {limits.max_frame_bytes} bytes, got {declared}")
        body = bytearray()
        async for chunk in request.stream():
            body += chunk
            if len(body) > limits.max_frame_bytes:
                return _error(413, f"frame too large: expected at most {limits.max_frame_bytes} bytes, got more")
        try:
            view = await run_in_threadpool(service.set_frame, bytes(body), "POST /v1/frame")
        except ServiceError as exc:
            return _error(400, str(exc))
        return JSONResponse(message("scene", **scene_summary(view.scene, view.version)))

    async def session(ws: WebSocket) -> None:
        refused = access.refuse(ws, check_origin=True)
        if refused is not None:
            try:
                await ws.send_denial_response(_error(*refused))
            except RuntimeError:  # a server without the denial-response extension
                await ws.close(code=1008, reason=refused[1][:120])
            return
        await ws.accept()
        audio = ws.query_params.get("audio", "").lower() in ("1", "true", "wav", "yes")
        try:
            sess = await run_in_threadpool(service.open_session, audio)
        except ServiceError as exc:
            await ws.send_json(error_message(str(exc)))
            await ws.close(code=1013)
            return
        await _Connection(ws, service, sess, limits).run()

    routes = [Route("/", index), Route("/healthz", healthz), Route("/v1/scene", scene),
              Route("/v1/frame.png", frame_png), Route("/v1/frame", post_frame, methods=["POST"]),
              WebSocketRoute("/v1/session", session)]
    async def http_error(request: Request, exc: Exception) -> Response:
        # unknown paths and wrong methods answer like every other error: {"error": "one line"}
        status = getattr(exc, "status_code", 500)
        allowed = getattr(exc, "headers", None) or {}
        what = "no such path" if status == 404 else "method not allowed" if status == 405 else "request refused"
        return JSONResponse({"error": f"{what}: {request.method} {request.url.path}"
                                      + (f" (allowed: {allowed['Allow']})" if "Allow" in allowed else "")},
                            status_code=status, headers={"Cache-Control": "no-store", **allowed})

    return Starlette(routes=routes, exception_handlers={404: http_error, 405: http_error})


class _Connection:
    """One WebSocket session: messages in, turns of the session's engine, messages out."""

    def __init__(self, ws: WebSocket, service: Service, sess: ServeSession, limits: Limits) -> None:
        self.ws, self.service, self.sess, self.limits = ws, service, sess, limits
        self.ended = False
        self.connected = True

    async def send(self, msg: dict) -> None:
        await self.ws.send_json(msg)

    async def run(self) -> None:
        sess = self.sess
        try:
            await self.send(message("ready", session=sess.id, scene=scene_summary(sess.view.scene, sess.view.version),
                                    expect="command", prompt_audio=sess.prompt_audio,
                                    limits={"max_frame_bytes": self.limits.max_frame_bytes,
                                            "max_audio_bytes": self.limits.max_audio_bytes,
                                            "max_text_chars": self.limits.max_text_chars}))
            await self.say([Prompt(GREETING, "info")], "command")
            while not self.ended:
                raw = await self.ws.receive()
                if raw["type"] == "websocket.disconnect":
                    break
                try:
                    if raw.get("bytes") is not None:
                        msg = parse_binary_message(raw["bytes"], self.limits)
                    else:
                        msg = parse_text_message(raw.get("text") or "", self.limits)
                    await self.dispatch(msg)
                except (ProtocolError, ServiceError) as exc:   # one line back; the connection stays
                    sess.log.write("error", {"error": str(exc)})
                    await self.send(error_message(str(exc)))
                except (WebSocketDisconnect, OSError):
                    raise
                except Exception as exc:  # noqa: BLE001 - a fault on this side: say so in one line, go on
                    line = f"internal error ({type(exc).__name__}): {(str(exc).splitlines() or [''])[0]}"
                    sess.log.write("error", {"error": line})
                    await self.send(error_message(line))
            if self.ended:
                await self.ws.close(code=1000)
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass   # the client went away (mid-send or mid-question): end its command below
        finally:
            self.connected = False
            if not self.ended:
                await self.turn(None)      # "input ended": a question left open ends as no_reply
            self.service.close_session(sess)

    async def dispatch(self, msg: ClientMessage) -> None:
        sess = self.sess
        if msg.kind == "ping":
            await self.send(message("pong"))
        elif msg.kind == "hello":
            if msg.prompt_audio is not None:
                sess.prompt_audio = msg.prompt_audio
            await self.send(message("hello", session=sess.id, prompt_audio=sess.prompt_audio))
        elif msg.kind == "frame":
            view = await run_in_threadpool(self.service.set_frame, msg.data)
            sess.log.write("frame", {"version": view.version, "bytes": len(msg.data), "objects": len(view.scene.objects)})
            await self.send(message("scene", **scene_summary(view.scene, view.version)))
        elif msg.kind == "text":
            await self.turn(Utterance(msg.text, source="text"))
        elif msg.kind == "audio":
            if sess.expect.kind == "command":
                await run_in_threadpool(self.service.renew_engine, sess)
            utt = await run_in_threadpool(self.service.recognise, msg.data, sess.expect)
            await self.turn(utt, renewed=True)
        elif msg.kind == "cancel":
            if sess.expect.kind == "reply":
                await self.turn(Utterance("cancel", source="client"))
            else:
                await self.say([Prompt("There is nothing to cancel. What should I get?", "hint")], "command")

    async def turn(self, utt: Utterance | None, renewed: bool = False) -> None:
        sess = self.sess
        if utt is not None and not renewed and sess.expect.kind == "command":
            await run_in_threadpool(self.service.renew_engine, sess)
        if utt is not None:
            await self.send(heard_message(utt))
        turn = await run_in_threadpool(sess.engine.handle, utt)
        for ev in turn.events:
            sess.log.write(ev.kind, ev.data if utt is not None else {**ev.data, "disconnected": True})
        sess.expect = turn.expect
        self.service.last_active = sess.id
        for p in turn.prompts:
            if p.option_ids:
                self._show_options(p)
        for earlier in turn.earlier:  # a command replaced by a new one still gets its line
            sess.log.write("result", earlier.to_json())
        if turn.result is not None:
            sess.option_ids, sess.option_numbers = (), ()
            sess.grounded_id = turn.result.object_id if turn.result.grounded else None
            sess.log.write("result", turn.result.to_json())
        elif turn.expect.kind == "command":
            sess.option_ids, sess.option_numbers = (), ()
        if self.connected:
            await self.say(list(turn.prompts), turn.expect.kind)
            for r in turn.results:
                await self.send(result_message(r))
            if turn.ended:
                await self.send(message("end", reason=next((e.data.get("reason") for e in turn.events
                                                            if e.kind == "ended"), "ended")))
        self.ended = self.ended or turn.ended

    def _show_options(self, p: Prompt) -> None:
        sess = self.sess
        if p.option_groups:   # every member of a group option carries that option's number
            sess.option_ids = tuple(m for g in p.option_groups for m in g)
            sess.option_numbers = tuple(k + 1 for k, g in enumerate(p.option_groups) for _ in g)
        else:
            sess.option_ids = tuple(p.option_ids)
            sess.option_numbers = tuple(range(1, len(p.option_ids) + 1))
        sess.grounded_id = None

    async def say(self, prompts: list[Prompt], expect: str) -> None:
        for p in prompts:
            self.sess.log.write("said", {"text": p.text, "prompt_kind": p.kind, "options": list(p.options)})
            wav: Any = await run_in_threadpool(self.service.speak, p.text) if self.sess.prompt_audio else None
            await self.send(prompt_message(p, self.sess.view.scene, expect, wav))
