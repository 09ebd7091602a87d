"""Which web pages may open a viewer's websocket: the viewer's own, on a loopback address.

viser accepts a websocket from any page: a site the user visits could drive a
viewer served on 127.0.0.1 (every control of every open page). A browser
always sends an ``Origin`` header with a websocket handshake, and a page
cannot forge it; so a connection whose ``Origin`` is not the ``Host`` it
connected to is refused, and on a loopback address so is one whose ``Host`` is
not a loopback name (a page at ``evil.example`` whose name a DNS rebinding
points at 127.0.0.1 has both headers ``evil.example``). A client that sends no
``Origin`` is a program of this machine's user, not a page: it is let in, as
any local program could open the port. A viewer opened to the network on
purpose (``host="0.0.0.0"``) takes every page.
"""

from __future__ import annotations

import ipaddress
import logging
from typing import Any
from urllib.parse import urlsplit

__all__ = ["guard_origin", "origin_allowed"]

_LOOPBACK_NAMES = ("localhost",)


class CrossOriginRefused(Exception):
    """Raised in viser's connection handler to end a refused connection (never logged)."""


def _loopback(hostname: str) -> bool:
    if hostname.lower() in _LOOPBACK_NAMES or hostname.lower().endswith(".localhost"):
        return True
    try:
        return ipaddress.ip_address(hostname).is_loopback
    except ValueError:
        return False


def origin_allowed(origin: str | None, host: str | None, open_to_all: bool) -> bool:
    """Whether a websocket handshake with these headers may connect.

    Args:
        origin: The ``Origin`` header, or None (not a browser).
        host: The ``Host`` header, or None.
        open_to_all: Whether the viewer listens beyond loopback on purpose.

    Returns:
        True for no ``Origin``, for any with ``open_to_all``, else for an
        ``Origin`` of ``http://<Host>`` whose host name is a loopback one.
    """
    if origin is None or open_to_all:
        return True
    if host is None:
        return False
    parts = urlsplit(origin)
    if parts.scheme not in ("http", "https") or parts.netloc.lower() != host.lower():
        return False
    return _loopback(parts.hostname or "")


class _QuietRefusals(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        error = record.exc_info[1] if record.exc_info else None
        return not isinstance(error, CrossOriginRefused)


_QUIET = _QuietRefusals()
_TWICE = "\x00twice"  # a header sent more than once: refused, whatever its values


def _one(headers: Any, name: str) -> str | None:
    """The header's one value, None when absent, ``_TWICE`` when repeated."""
    if headers is None:
        return None
    values = headers.get_all(name)
    if len(values) > 1:
        return _TWICE
    return str(values[0]) if values else None


def guard_origin(server: Any, open_to_all: bool) -> None:
    """Refuse cross-origin websocket connections to a viser server (see the module's text).

    The check runs first among the server's connection callbacks, before the
    page gets its client handle or any of its messages is read.

    Args:
        server: A ``viser.ViserServer``.
        open_to_all: Whether every page may connect (a viewer opened to the network).
    """
    websock = server._websock_server

    async def check(connection: Any) -> None:
        client_id = connection.client_id
        raw = websock._live_connections.get(client_id)
        request = getattr(raw, "request", None)
        headers = getattr(request, "headers", None)
        origin, host = (_one(headers, name) for name in ("Origin", "Host"))
        single = origin is not _TWICE and host is not _TWICE
        if raw is not None and single and origin_allowed(origin, host, open_to_all):
            return
        if raw is not None:
            await raw.close(1008, "cross-origin connection refused")
        websock._client_state_from_id.pop(client_id, None)
        websock._live_connections.pop(client_id, None)
        raise CrossOriginRefused(origin)

    websock._client_connect_cb.insert(0, check)
    logging.getLogger("websockets.server").addFilter(_QUIET)  # once: the same filter
