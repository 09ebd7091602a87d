"""The viewer's websocket against a hostile page (issue 34 item 6), with a websocket client.

A page of another origin (or a DNS-rebound name) is refused on a loopback viewer; the
viewer's own page and a local program (no Origin) connect. Whatever a client sends for
the panel's controls (NaN, inf, 1e308, a new min or max), the server clamps it and the
playback thread keeps playing.
"""

from __future__ import annotations

import asyncio
import math
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

import cukekin as ck

viser = pytest.importorskip("viser")
websockets = pytest.importorskip("websockets")
msgpack = pytest.importorskip("msgspec.msgpack")


@pytest.fixture
def viewer() -> Iterator[ck.Viewer]:
    arm = ck.CucumberArm()
    move = ck.sampled_cycloidal(np.zeros(4), np.array([0.3, 0.5, -0.4, -0.1]), duration=30.0)
    with ck.Viewer(arm, port=0) as opened:
        opened.play(move, loop=True)
        yield opened


def _connect(
    port: int, origin: str | None, host: str | None = None, send: tuple[bytes, ...] = ()
) -> str:
    """Open the viewer's websocket with this Origin and Host, send ``send``; "open" or "closed".

    The Host header is the URI's (``host``, default ``127.0.0.1:port``); the socket
    connects to 127.0.0.1 whatever it says.
    """

    async def run() -> str:
        uri = f"ws://{host or f'127.0.0.1:{port}'}"
        protocol = websockets.typing.Subprotocol(f"viser-v{viser.__version__}")
        headers = {} if origin is None else {"Origin": origin}
        async with websockets.connect(
            uri,
            additional_headers=headers,
            subprotocols=[protocol],
            open_timeout=10,
            host="127.0.0.1",
            port=port,
        ) as socket:
            for message in (CAMERA, *send) if send else ():
                await socket.send(message)
            try:
                await asyncio.wait_for(socket.recv(), timeout=5.0)
                await asyncio.sleep(0.5)  # the server handles what was sent
                await asyncio.wait_for(socket.recv(), timeout=5.0)
            except websockets.exceptions.ConnectionClosed:
                return "closed"
            return "open"

    try:
        return asyncio.run(run())
    except websockets.exceptions.ConnectionClosed:
        return "closed"


CAMERA = bytes(
    msgpack.encode(
        {
            "type": "ViewerCameraMessage",
            "wxyz": [1.0, 0.0, 0.0, 0.0],
            "position": [1.0, 1.0, 1.0],
            "fov": 1.0,
            "near": 0.01,
            "far": 100.0,
            "image_height": 100,
            "image_width": 100,
            "look_at": [0.0, 0.0, 0.0],
            "up_direction": [0.0, 0.0, 1.0],
        }
    )
)
"""What a page sends first: viser takes a client for connected at its first camera message."""


def _update(handle: Any, **updates: Any) -> bytes:
    body = {"type": "GuiUpdateMessage", "uuid": handle._impl.uuid, "updates": updates}
    return bytes(msgpack.encode(body))


@pytest.mark.parametrize(
    ("origin", "host", "expected"),
    [
        (None, None, "open"),  # a program of this machine's user, not a page
        ("http://127.0.0.1:{port}", "127.0.0.1:{port}", "open"),  # the viewer's own page
        ("http://localhost:9000", "localhost:9000", "open"),  # through an SSH port forward
        ("http://evil.example", None, "closed"),  # another site's page
        ("http://evil.example:{port}", "evil.example:{port}", "closed"),  # DNS rebinding
        ("null", None, "closed"),  # a sandboxed frame or a file: page
    ],
)
def test_cross_origin_pages_are_refused(
    viewer: ck.Viewer, origin: str | None, host: str | None, expected: str
) -> None:
    port = viewer.port
    origin = None if origin is None else origin.format(port=port)
    host = None if host is None else host.format(port=port)
    assert _connect(port, origin, host) == expected


def test_an_open_viewer_takes_every_page() -> None:
    from cukekin.view._origin import origin_allowed

    assert origin_allowed("http://evil.example", "10.0.0.2:8080", open_to_all=True)
    assert not origin_allowed("http://evil.example", "127.0.0.1:8080", open_to_all=False)
    assert origin_allowed("http://[::1]:8080", "[::1]:8080", open_to_all=False)


def _still_playing(viewer: ck.Viewer) -> None:
    before = viewer.time
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and viewer.time == before:
        time.sleep(0.05)
    assert viewer.time != before, "the playback thread stopped"
    assert viewer._thread.is_alive()


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, -5.0, 0.0, 1e308, 1e-300])
def test_a_hostile_speed_is_clamped_and_playback_goes_on(viewer: ck.Viewer, value: float) -> None:
    own = f"http://127.0.0.1:{viewer.port}"
    assert _connect(viewer.port, own, send=(_update(viewer._speed_box, value=value),)) == "open"
    speed = viewer._speed
    assert math.isfinite(speed) and 0.01 <= speed <= 100.0
    assert viewer._speed_box.value == speed
    _still_playing(viewer)


def test_hostile_slider_values_and_bounds_are_put_back(viewer: ck.Viewer) -> None:
    own = f"http://127.0.0.1:{viewer.port}"
    messages = (
        _update(viewer._slider, max=1e308, min=-1e308),
        _update(viewer._slider, value=1e308),
        _update(viewer._slider, value=math.nan),
        _update(viewer._speed_box, max=1e308, min=-5.0),
        _update(viewer._speed_box, value=500.0),
    )
    assert _connect(viewer.port, own, send=messages) == "open"
    assert viewer._slider.max == 30.0 and viewer._slider.min == 0.0
    assert 0.0 <= viewer.time <= 30.0
    assert viewer._speed_box.max == 100.0 and viewer._speed_box.min == 0.01
    assert viewer._speed == 100.0
    _still_playing(viewer)


def test_the_playback_thread_survives_an_error_in_a_frame(viewer: ck.Viewer) -> None:
    original = viewer._sample
    calls = {"n": 0}

    def failing(t: float) -> np.ndarray:
        calls["n"] += 1
        if calls["n"] == 1:
            raise RuntimeError("a frame that fails")
        return original(t)

    viewer._sample = failing  # type: ignore[method-assign]
    deadline = time.monotonic() + 10.0
    while calls["n"] == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert viewer._thread.is_alive()
    assert not viewer.playing  # stopped, not dead: play() resumes
    viewer._sample = original  # type: ignore[method-assign]
    viewer.play(viewer._trajectory)  # type: ignore[arg-type]
    _still_playing(viewer)
