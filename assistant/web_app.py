"""The Starlette application of ``assistant serve``: the WebSocket session protocol
(``/v1/session``), the HTTP endpoints and the web view.

Who may connect is :class:`assistant.access.AccessPolicy` (Host, token, Origin), checked before
anything else on every request and handshake; one WebSocket session is
:class:`assistant.ws_session.Connection`. A ``POST`` body must arrive within ``body_timeout_s``.
Blocking work (grounding, recognition, detection, speech) runs in worker threads, so a slow or
vanished client never holds up another session.
"""
from __future__ import annotations

import asyncio
from importlib import resources

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.requests import HTTPConnection, Request
from starlette.responses import HTMLResponse, JSONResponse, Response
from starlette.routing import Route, WebSocketRoute
from starlette.websockets import WebSocket

from perception.vision.annotate import scene_to_json

from assistant.access import AccessPolicy
from assistant.protocol import Limits, error_message, message, scene_summary
from assistant.service import Service, ServiceError
from assistant.ws_session import Connection

__all__ = ["create_app", "BODY_TIMEOUT_S"]

BODY_TIMEOUT_S = 30.0
_CSP = ("default-src 'self'; img-src 'self' data: blob:; media-src 'self' data: blob:; connect-src 'self' ws: wss:; "
        "style-src 'self' 'unsafe-inline'; script-src 'self' 'unsafe-inline'")


def _error(status: int, text: str) -> JSONResponse:
    return JSONResponse({"error": text}, status_code=status, headers={"Cache-Control": "no-store"})


class _HostCheck:
    """Every HTTP request, whatever its path, is first checked for its Host (421 otherwise)."""

    def __init__(self, app, access: AccessPolicy) -> None:
        self.app, self.access = app, access

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] == "http" and (line := self.access.host_refusal(HTTPConnection(scope))) is not None:
            await _error(421, line)(scope, receive, send)
            return
        await self.app(scope, receive, send)


def create_app(service: Service, access: AccessPolicy, limits: Limits, *, idle_timeout_s: float | None = None,
               body_timeout_s: float = BODY_TIMEOUT_S) -> Starlette:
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

        async def read() -> bool:
            async for chunk in request.stream():
                body.extend(chunk)
                if len(body) > limits.max_frame_bytes:
                    return False
            return True

        try:
            if not await asyncio.wait_for(read(), body_timeout_s):
                return _error(413, f"frame too large: expected at most {limits.max_frame_bytes} bytes, got more")
        except asyncio.TimeoutError:
            return _error(408, f"expected the whole body within {body_timeout_s:g} s, got {len(body)} bytes")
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
        await Connection(ws, service, sess, limits, idle_timeout_s).run()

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

    async def fault(request: Request, exc: Exception) -> Response:
        # a fault on this side is one line too, never a traceback in the body
        line = f"internal error ({type(exc).__name__}): {(str(exc).splitlines() or [''])[0][:200]}"
        return JSONResponse({"error": line}, status_code=500, headers={"Cache-Control": "no-store"})

    return Starlette(routes=routes, exception_handlers={404: http_error, 405: http_error, Exception: fault},
                     middleware=[Middleware(_HostCheck, access=access)])
