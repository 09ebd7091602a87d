"""The viewer in a real browser: headless Chromium opens the live page and the exported page.

A screenshot proves the scene is drawn: the arm's orange, the plant's green and
the fruit's red are on it (an empty canvas, or the panel alone, has none of
them); two screenshots a second apart prove the live page is animated; the
exported page draws with the network switched off and requests nothing but its
own file and data: URLs. Skipped only when no Chromium can be had (``make
browser`` installs it with apt).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

import cukekin as ck
from cukekin.app._demo_cycle import demo_scene
from cukekin.app.cli import main
from cukekin.view._browser import Browser, find_chromium

from .pixels import drawn, fractions, masks

pytestmark = pytest.mark.skipif(
    find_chromium() is None,
    reason="no Chromium to test the viewer in: `make browser` (apt-get install chromium) "
    "or set CUKEKIN_CHROMIUM",
)


@pytest.fixture
def served() -> Iterator[str]:
    """``cukekin view`` in a process of its own; its page's address."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    process = subprocess.Popen(
        [sys.executable, "-m", "cukekin", "view", "--no-open", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        found = re.match(r"cukekin view: (http://[\d.]+:\d+)", line)
        assert found, line
        yield found.group(1)
    finally:
        process.send_signal(signal.SIGINT)
        try:
            assert process.wait(timeout=10) == 0
        finally:
            if process.poll() is None:
                process.kill()


def test_cukekin_view_serves_the_animated_harvest_scene(served: str) -> None:
    with Browser() as browser:
        browser.open(served)
        first = browser.wait_for(drawn)
        assert drawn(first), fractions(first)
        time.sleep(1.0)
        second = browser.screenshot()
    assert drawn(second), fractions(second)
    moved = masks(first)["arm"] ^ masks(second)["arm"]
    assert moved.sum() > 200, "the arm did not move in a second of playback"


def test_viewer_show_draws_the_arm_at_a_pose() -> None:
    arm = ck.CucumberArm()
    scene = demo_scene()
    with ck.Viewer(arm, scene, port=0) as viewer, Browser(width=800, height=600) as browser:
        viewer.show(arm.ik([0.70, 0.20, 0.67]).q)
        browser.open(viewer.url)
        png = browser.wait_for(drawn)
    assert drawn(png), fractions(png)


def test_exported_page_draws_offline(tmp_path: Path) -> None:
    page = tmp_path / "cycle.html"
    assert main(["view", "--html", str(page)]) == 0
    with Browser(offline=True) as browser:
        browser.open(page.as_uri())
        png = browser.wait_for(drawn)
        requests = list(browser.requests)
    assert drawn(png), fractions(png)
    assert requests and all(re.match(r"(file|data|blob):", url) for url in requests), requests

