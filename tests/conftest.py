"""Shared fixtures and hypothesis strategies."""

from __future__ import annotations

import json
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


# Each test's measured cost [s] (setup, call and teardown), by node id: `make durations`.
DURATIONS = Path(__file__).with_name("durations.json")


def deal(nodeids: list[str], costs: dict[str, float], count: int) -> list[int]:
    """The shard of each test: the costliest first, each to the least loaded shard so far.

    A test missing from ``costs`` (new since ``make durations``) costs the median.
    """
    median = sorted(costs.values())[len(costs) // 2] if costs else 1.0
    cost = [costs.get(n, median) for n in nodeids]
    load, shard = [0.0] * count, [0] * len(nodeids)
    for k in sorted(range(len(nodeids)), key=lambda k: (-cost[k], k)):
        shard[k] = min(range(count), key=lambda j: (load[j], j))
        load[shard[k]] += cost[k]
    return shard


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Keep the i-th shard's tests when ``CUKEKIN_TEST_SHARD=i/n`` is set (``make pytest``).

    The tests are dealt out one by one by their measured cost (tests/durations.json,
    ``deal``), rather than whole files, so the slow files (the held-out URDFs, the
    single-target IK properties) spread over all shards and ``n`` processes end together;
    a module's fixtures are then built once in each shard. Collection order is kept.
    """
    shard = os.environ.get("CUKEKIN_TEST_SHARD", "").strip()
    if not shard:
        return
    index, _, count = shard.partition("/")
    if not (index.isdigit() and count.isdigit() and int(index) < int(count)):
        raise pytest.UsageError(f"CUKEKIN_TEST_SHARD must be i/n with 0 <= i < n, got {shard!r}")
    costs = json.loads(DURATIONS.read_text()) if DURATIONS.exists() else {}
    dealt = deal([t.nodeid for t in items], costs, int(count))
    mine = [d == int(index) for d in dealt]
    config.hook.pytest_deselected(items=[t for t, m in zip(items, mine, strict=True) if not m])
    items[:] = [t for t, m in zip(items, mine, strict=True) if m]


_MEASURED: dict[str, float] = {}


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """Sum each test's phases for ``make durations`` (``CUKEKIN_TEST_DURATIONS=folder``)."""
    _MEASURED[report.nodeid] = _MEASURED.get(report.nodeid, 0.0) + report.duration


def pytest_sessionfinish(session: pytest.Session) -> None:
    folder = os.environ.get("CUKEKIN_TEST_DURATIONS")
    if folder and _MEASURED:
        Path(folder).mkdir(parents=True, exist_ok=True)
        costs = {k: round(v, 2) for k, v in sorted(_MEASURED.items())}
        (Path(folder) / f"durations-{os.getpid()}.json").write_text(json.dumps(costs, indent=0))
