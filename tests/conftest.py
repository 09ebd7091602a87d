"""Shared fixtures and hypothesis strategies."""

from __future__ import annotations

import math
import os
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

import cukekin as ck

settings.register_profile(
    "ci",
    deadline=None,
    max_examples=60,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("ci")

LOWER = np.radians([-90.0, 0.0, -90.0, -90.0])
UPPER = np.radians([90.0, 90.0, 0.0, 90.0])


@pytest.fixture(scope="session")
def arm() -> ck.CucumberArm:
    return ck.CucumberArm()


def angles(lo: float = -math.pi, hi: float = math.pi) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def limited_q(draw: st.DrawFn) -> np.ndarray:
    """A configuration inside the paper's joint limits (wrist free)."""
    return np.array([draw(angles(lo, hi)) for lo, hi in zip(LOWER, UPPER, strict=True)])


@st.composite
def constrained_q(draw: st.DrawFn, pitch: float = 0.0) -> np.ndarray:
    """Inside the limits and on the wrist constraint theta2 + theta3 + theta4 = pitch."""
    t1 = draw(angles(LOWER[0], UPPER[0]))
    t2 = draw(angles(LOWER[1], UPPER[1]))
    lo3 = max(LOWER[2], pitch - UPPER[3] - t2)
    hi3 = min(UPPER[2], pitch - LOWER[3] - t2)
    t3 = draw(angles(lo3, hi3))
    return np.array([t1, t2, t3, pitch - t2 - t3])


@pytest.fixture(scope="session")
def exported_page(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``cukekin view --html``'s page of the demo cycle, written once for the viewer's tests."""
    from cukekin.app.cli import main

    page = tmp_path_factory.mktemp("view") / "cycle.html"
    assert main(["view", "--html", str(page)]) == 0
    return page


# CAN: python-can's virtual bus on a channel of each test's own (the CAN test files share
# these; python-can is imported only when a test asks for a bus).


@pytest.fixture
def channel() -> str:
    """A virtual CAN channel that no other test uses."""
    return f"test-{uuid.uuid4().hex}"


@pytest.fixture
def open_bus(channel: str) -> Iterator[Callable[[], Any]]:
    """``open_bus()`` opens a virtual bus on ``channel``; each is shut down after the test."""
    import can

    buses: list[can.BusABC] = []

    def open_one() -> can.BusABC:
        buses.append(can.Bus(interface="virtual", channel=channel))
        return buses[-1]

    yield open_one
    for bus in buses:
        bus.shutdown()


@pytest.fixture
def bus(open_bus: Callable[[], Any]) -> Any:
    """A virtual bus to stream on."""
    return open_bus()


@pytest.fixture
def capture(open_bus: Callable[[], Any]) -> Any:
    """A second virtual bus on the channel, that receives what ``bus`` sends."""
    return open_bus()


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Keep every n-th test from the i-th when ``CUKEKIN_TEST_SHARD=i/n`` is set (``make pytest``).

    Dealing the tests out one by one, rather than whole files, spreads the slow files (the
    held-out URDFs, the single-target IK properties) over all shards, so ``n`` processes
    share the cores evenly; a module's fixtures are then built once in each shard.
    """
    shard = os.environ.get("CUKEKIN_TEST_SHARD", "").strip()
    if not shard:
        return
    index, _, count = shard.partition("/")
    if not (index.isdigit() and count.isdigit() and int(index) < int(count)):
        raise pytest.UsageError(f"CUKEKIN_TEST_SHARD must be i/n with 0 <= i < n, got {shard!r}")
    step, first = int(count), int(index)
    config.hook.pytest_deselected(items=[t for k, t in enumerate(items) if k % step != first])
    items[:] = items[first::step]
