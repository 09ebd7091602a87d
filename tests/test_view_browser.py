"""The viewer in a real browser: headless Chromium opens the live page and the exported page.

A screenshot proves the scene is drawn: the arm's orange, the plant's green and
the fruit's red are on it (an empty canvas, or the panel alone, has none of
them); two screenshots apart in time prove the live page is animated; the
exported page draws with the network switched off and requests nothing but its
own file and data: URLs, and it runs under virtual time: ``chromium --headless
--virtual-time-budget`` ends on it and draws it, as the project's driver does.
Skipped only when no Chromium can be had (``make browser`` installs it with
apt). One browser serves the tests in real time; virtual time gets its own.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest

from cukekin.view._browser import FLAGS, Browser, find_chromium

from .pixels import counts, drawn, masks

pytestmark = pytest.mark.skipif(
    find_chromium() is None,
    reason="no Chromium to test the viewer in: `make browser` (apt-get install chromium) "
    "or set CUKEKIN_CHROMIUM",
)
WAIT = 40.0  # [s] at most for the first frame: software WebGL on a busy 2-core machine is slow
BUDGET = 10_000  # [ms] of virtual time, more than the page takes to start in real time
LIMIT = 150.0  # [s] of real time for it; about 10 s on an idle 2-core machine, never before


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with Browser(width=800, height=500) as opened:
        yield opened


@pytest.fixture
def served() -> Iterator[str]:
    """``cukekin view`` in a process of its own; its page's address."""
    process = subprocess.Popen(
        [sys.executable, "-m", "cukekin", "view", "--no-open", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
    )
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        found = re.match(r"cukekin view: (http://[\d.]+:\d+)", line)
        assert found, line
        yield found.group(1)
    finally:
        process.send_signal(signal.SIGINT)  # Ctrl-C: it stops the server and exits 0
        try:
            code = process.wait(timeout=60)
        except subprocess.TimeoutExpired:  # seen only on a heavily loaded CI machine
            process.kill()
            warnings.warn("cukekin view took over 60 s to stop after Ctrl-C", stacklevel=1)
        else:
            assert code == 0


def test_cukekin_view_serves_the_animated_harvest_scene(browser: Browser, served: str) -> None:
    browser.open(served)
    first = browser.wait_for(drawn, timeout=WAIT)
    assert drawn(first), counts(first)
    # The playback moves the arm; a loaded machine may draw few frames, so look a few times.
    moved_pixels = 0
    for _ in range(10):
        time.sleep(0.5)
        second = browser.screenshot()
        assert drawn(second), counts(second)
        moved_pixels = int((masks(first)["arm"] ^ masks(second)["arm"]).sum())
        if moved_pixels > 100:
            break
    assert moved_pixels > 100, "the arm did not move between screenshots of the playback"
    browser.open("about:blank")  # the page's websocket closed before Ctrl-C stops the server


def test_exported_page_draws_offline(browser: Browser, exported_page: Path) -> None:
    browser.go_offline()
    browser.requests.clear()
    browser.open(exported_page.as_uri())
    png = browser.wait_for(drawn, timeout=WAIT)
    assert drawn(png), counts(png)
    moved_pixels = 0  # in real time it plays, its player ticked by animation frames
    for _ in range(10):
        time.sleep(0.5)
        later = browser.screenshot()
        moved_pixels = int((masks(png)["arm"] ^ masks(later)["arm"]).sum())
        if moved_pixels > 100:
            break
    assert moved_pixels > 100, "the exported page's arm did not move between screenshots"
    requests = list(browser.requests)
    assert requests and all(re.match(r"(file|data|blob):", url) for url in requests), requests


TICKS = """(async () => {
  const frames = (n) => new Promise((done) => {
    const step = () => (n-- > 0 ? requestAnimationFrame(step) : done());
    step();
  });
  let ticks = 0;
  const ticker = setInterval(() => { ticks++; throw new Error("a tick that throws"); }, 1000 / 120);
  const other = setInterval(() => {}, 8);
  clearInterval(other);
  clearTimeout(-1);  // what code keeps for "no timer" (viser's colour scheme clears it)
  clearInterval(0);
  await frames(6);
  const seen = ticks;
  clearTimeout(ticker);
  await frames(3);
  return [ticker, other, seen, ticks];
})()"""


def _scene_drawn(png: bytes) -> bool:
    """The arm and the plant are on it (the fruit may be in the gripper, under the arm)."""
    found = counts(png)
    return found["arm"] >= 400 and found["plant"] >= 400


def test_chromium_virtual_time_budget_ends_on_the_exported_page(
    exported_page: Path, tmp_path: Path
) -> None:
    chromium = find_chromium()
    assert chromium is not None
    png = tmp_path / "page.png"
    process = subprocess.Popen(
        [
            chromium,
            *FLAGS,
            f"--user-data-dir={tmp_path / 'profile'}",
            "--window-size=800,500",
            f"--virtual-time-budget={BUDGET}",
            f"--screenshot={png}",
            exported_page.as_uri(),
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its renderer and GPU processes go with it on a timeout
    )
    try:
        code = process.wait(timeout=LIMIT)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        pytest.fail(f"--virtual-time-budget={BUDGET} did not end in {LIMIT:g} s")
    assert code == 0
    shot = png.read_bytes()
    assert _scene_drawn(shot), counts(shot)


def test_the_driver_runs_the_exported_page_in_virtual_time(exported_page: Path) -> None:
    with Browser(width=800, height=500, offline=True) as own:
        own.open(exported_page.as_uri())
        # The player's interval ticks by animation frames, through a tick that throws, until
        # clearTimeout stops it; every other interval is the browser's.
        answer = own.send(
            "Runtime.evaluate",
            expression=TICKS,
            awaitPromise=True,
            returnByValue=True,
            session=True,
        )
        ticker, other, ticks, after = answer["result"]["value"]
        assert ticker < 0 < other and ticks >= 3 and after == ticks, answer
        own.advance_virtual_time(BUDGET, timeout=LIMIT)
        first = own.screenshot()
        assert _scene_drawn(first), counts(first)
        time.sleep(1.0)  # virtual time stays paused after the budget: the page holds still
        second = own.screenshot()
        assert int((masks(first)["arm"] ^ masks(second)["arm"]).sum()) == 0
        own.advance_virtual_time(BUDGET, timeout=LIMIT)  # and plays on when it runs again
        third = own.screenshot()
        assert _scene_drawn(third), counts(third)
        assert int((masks(first)["arm"] ^ masks(third)["arm"]).sum()) > 100
