"""What an exported page does in headless Chromium's virtual time (issue 34.12).

Usage: python benchmarks/page_virtual_time.py PAGE [--budget 1000] [--timeout 150]

Opens PAGE (`cukekin view --html PAGE` writes one) with the project's driver, runs
``--budget`` ms of virtual time as ``chromium --virtual-time-budget`` does, and prints the
real time it took, how far the page's clock moved, and how often the page ran viser's
120 Hz playback interval and animation-frame callbacks meanwhile (counted by wrappers
installed before the page's own scripts).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from cukekin import CukekinError
from cukekin.view._browser import Browser

COUNTERS = """(() => {
  const count = window.__counts = {interval120: 0, otherIntervals: 0, animationFrames: 0};
  const setInterval0 = window.setInterval, raf = window.requestAnimationFrame;
  window.setInterval = function (handler, delay, ...args) {
    const key = delay === 1000 / 120 ? "interval120" : "otherIntervals";
    const counted = typeof handler === "function"
      ? function () { count[key]++; return handler.apply(this, arguments); } : handler;
    return setInterval0.call(window, counted, delay, ...args);
  };
  window.requestAnimationFrame = function (callback) {
    return raf.call(window, (t) => { count.animationFrames++; callback(t); });
  };
})();"""


def main() -> None:
    """Print one line: the budget, the real time, the page's clock and the counts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page", type=Path)
    parser.add_argument("--budget", type=float, default=1000.0, help="[ms] of virtual time")
    parser.add_argument("--timeout", type=float, default=150.0, help="[s] of real time")
    args = parser.parse_args()
    with Browser(width=800, height=500, offline=True) as browser:
        browser.send("Page.addScriptToEvaluateOnNewDocument", source=COUNTERS, session=True)
        browser.open(args.page.resolve().as_uri(), timeout=60.0)
        before = browser.evaluate("JSON.stringify([performance.now(), window.__counts])")
        start = time.monotonic()
        try:
            browser.advance_virtual_time(args.budget, timeout=args.timeout)
        except CukekinError as error:
            print(f"{args.page.name}: {error}")
            return
        real = time.monotonic() - start
        after = browser.evaluate("JSON.stringify([performance.now(), window.__counts])")
    (clock0, counts0), (clock1, counts1) = json.loads(before), json.loads(after)
    ran = {key: counts1[key] - counts0[key] for key in counts1}
    print(
        f"{args.page.name}: {args.budget:g} ms of virtual time in {real:.1f} s; "
        f"page clock +{clock1 - clock0:.0f} ms; {ran}"
    )


if __name__ == "__main__":
    main()
