"""Who may talk to ``assistant serve``: the Host a request names, its token and its browser Origin.

Checked in this order on every HTTP request and WebSocket handshake:

1. ``Host`` must name this service: the address it is bound to, ``localhost``, an IP literal when
   it is bound to every address (0.0.0.0 or ::), or a name given with ``--allow-host``. Anything
   else is refused with 421 before anything else is looked at, which stops DNS rebinding: a page
   on a foreign name that resolves to 127.0.0.1 sends its own name as Host.
2. With a token, the request must carry it (``Authorization: Bearer T``, ``X-Assistant-Token: T``
   or ``?token=T``), compared in constant time; otherwise 401.
3. A browser's ``Origin`` must be the page's own host or one given with ``--allow-origin``, for
   the WebSocket and for ``POST``; otherwise 403.
"""
from __future__ import annotations

import hmac
import ipaddress
from dataclasses import dataclass
from urllib.parse import urlsplit

from starlette.requests import HTTPConnection

__all__ = ["AccessPolicy", "host_name", "is_ip", "WILDCARD_HOSTS"]

WILDCARD_HOSTS = ("0.0.0.0", "::", "")


def host_name(header: str) -> str | None:
    """The name in a Host header, lower case, without port or IPv6 brackets; None if malformed."""
    h = header.strip().lower()
    if not h or any(c.isspace() or c in "/@?#\\" for c in h):
        return None
    if h.startswith("["):
        end = h.find("]")
        if end < 0 or (h[end + 1:] and not (h[end + 1] == ":" and h[end + 2:].isdigit())):
            return None
        return h[1:end]
    name, _, port = h.partition(":")
    if port and not port.isdigit():
        return None
    return name.rstrip(".")


def is_ip(name: str) -> bool:
    """Whether ``name`` is an IPv4 or IPv6 address (no brackets)."""
    try:
        ipaddress.ip_address(name)
        return True
    except ValueError:
        return False


@dataclass(frozen=True)
class AccessPolicy:
    """``bound_host``: the address the service listens on; ``allowed_hosts``: more names it answers
    to (``--allow-host``); ``token`` None: no token needed (loopback only, enforced by the CLI);
    ``allowed_origins``: browser origins accepted besides the page's own host."""

    token: str | None = None
    allowed_origins: tuple[str, ...] = ()
    bound_host: str = "127.0.0.1"
    allowed_hosts: tuple[str, ...] = ()

    def host_ok(self, conn: HTTPConnection) -> bool:
        name = host_name(conn.headers.get("host", ""))
        if name is None:
            return False
        bound = self.bound_host.strip("[]").lower()
        if name in (bound, "localhost", *(h.lower().rstrip(".") for h in self.allowed_hosts)):
            return True
        if bound in ("127.0.0.1", "::1", "localhost"):
            return name in ("127.0.0.1", "::1")
        return bound in WILDCARD_HOSTS and is_ip(name)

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

    def host_refusal(self, conn: HTTPConnection) -> str | None:
        if self.host_ok(conn):
            return None
        return (f"expected a Host this service answers to ({self.bound_host}, localhost or one given with "
                f"--allow-host), got {conn.headers.get('host', '')[:100]!r}")

    def refuse(self, conn: HTTPConnection, check_origin: bool) -> tuple[int, str] | None:
        """(status, one line) for a request that may not pass, else None."""
        if (line := self.host_refusal(conn)) is not None:
            return 421, line
        if not self.token_ok(conn):
            return 401, "expected a valid token (Authorization: Bearer T, X-Assistant-Token or ?token=), got " + (
                "a wrong one" if _has_token(conn) else "none")
        if check_origin and not self.origin_ok(conn):
            return 403, f"expected a request from this service's own page, got origin {conn.headers.get('origin')!r}"
        return None


def _has_token(conn: HTTPConnection) -> bool:
    return bool(conn.headers.get("authorization") or conn.headers.get("x-assistant-token")
                or conn.query_params.get("token"))
