"""Screenshots of a page in headless Chromium, driven over the DevTools protocol on a pipe.

For the viewer's browser tests and the docs' figures (``make figures``): a real
browser with software WebGL (SwiftShader), a fresh profile, no background
networking, and the page's requests recorded so that a test can tell that an
exported page fetched nothing.
"""

from __future__ import annotations

import base64
import contextlib
import fcntl
import json
import math
import os
import select
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from .._errors import CukekinError, InvalidArgumentError, NonFiniteError
from .._validate import as_float, describe

__all__ = ["BROWSERS", "Browser", "find_chromium"]

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader-webgl",  # twice as fast to the first frame as "swiftshader"
    "--ignore-gpu-blocklist",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--no-first-run",
    "--no-default-browser-check",
    "--mute-audio",
    "--hide-scrollbars",
)
_SAFE_INTEGER = 2**53 - 1  # Number.MAX_SAFE_INTEGER
MAX_BUDGET = 86_400_000.0  # [ms] of virtual time in one advance_virtual_time: a day


def find_chromium() -> str | None:
    """The Chromium to use: ``$CUKEKIN_CHROMIUM``, else the first of :data:`BROWSERS` on PATH."""
    given = os.environ.get("CUKEKIN_CHROMIUM")
    if given:
        return shutil.which(given) or (given if os.access(given, os.X_OK) else None)
    for name in BROWSERS:
        found = shutil.which(name)
        if found:
            return found
    return None


@dataclass
class Browser:
    """One headless Chromium with one page, as a context manager.

    Args:
        width: Viewport width [px].
        height: Viewport height [px].
        offline: Whether the page's network is switched off (file: and data:
            URLs still load).
        executable: The browser; :func:`find_chromium` if None.
        hidden: CSS selectors of elements hidden before each screenshot
            (viser's notice that WebGL runs in software sits over the scene).

    Attributes:
        requests: Every URL the page requested, in order.
    """

    width: int = 1000
    height: int = 700
    offline: bool = False
    executable: str | None = None
    hidden: tuple[str, ...] = (".mantine-Notifications-root",)
    requests: list[str] = field(default_factory=list)

    def __enter__(self) -> Browser:
        executable = self.executable or find_chromium()
        if executable is None:
            raise CukekinError(
                "no Chromium found (apt-get install chromium, or set CUKEKIN_CHROMIUM)"
            )
        self._profile = tempfile.TemporaryDirectory(prefix="cukekin-chromium-")
        to_browser_r, to_browser_w = os.pipe()
        from_browser_r, from_browser_w = os.pipe()

        def wire() -> None:  # the browser reads commands on fd 3 and answers on fd 4
            high = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (to_browser_r, from_browser_w)]
            for fd, wanted in zip(high, (3, 4), strict=True):
                os.dup2(fd, wanted, inheritable=True)

        args = [
            executable,
            *FLAGS,
            "--remote-debugging-pipe",
            f"--user-data-dir={self._profile.name}",
            f"--window-size={self.width},{self.height}",
            "about:blank",
        ]
        self._process = subprocess.Popen(
            args,
            preexec_fn=wire,  # only dup2 runs between fork and exec
            close_fds=False,  # would close 3 and 4; Python's own descriptors close on exec
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._out = os.fdopen(to_browser_w, "wb", buffering=0)
        self._in = os.fdopen(from_browser_r, "rb", buffering=0)
        self._buffer = b""
        self._next_id = 0
        self._loaded = False
        self._budgets_expired = 0
        try:
            self._attach()
        except BaseException:
            self.__exit__()
            raise
        return self

    def _attach(self) -> None:
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self._session = self.send("Target.attachToTarget", targetId=target, flatten=True)[
            "sessionId"
        ]
        self.send(
            "Emulation.setDeviceMetricsOverride",
            width=self.width,
            height=self.height,
            deviceScaleFactor=1,
            mobile=False,
            session=True,
        )
        self.send("Network.enable", session=True)
        self.send("Page.enable", session=True)
        if self.offline:
            self.go_offline()

    def go_offline(self) -> None:
        """Switch the page's network off (file: and data: URLs still load)."""
        self.offline = True
        self.send(
            "Network.emulateNetworkConditions",
            offline=True,
            latency=0,
            downloadThroughput=-1,
            uploadThroughput=-1,
            session=True,
        )

    def _read(self, timeout: float) -> dict[str, Any]:
        deadline = time.monotonic() + timeout
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0.0 or self._process.poll() is not None:
                raise CukekinError("Chromium did not answer (it may have crashed)")
            if not select.select([self._in], [], [], min(left, 1.0))[0]:
                continue
            chunk = self._in.read(1 << 16)
            if not chunk:
                raise CukekinError("Chromium closed its DevTools pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        answer = dict(json.loads(message))
        method = answer.get("method")
        if method == "Network.requestWillBeSent":
            self.requests.append(str(answer["params"]["request"]["url"]))
        elif method == "Page.loadEventFired":
            self._loaded = True
        elif method == "Emulation.virtualTimeBudgetExpired":
            self._budgets_expired += 1
        return answer

    def send(
        self, method: str, *, session: bool = False, timeout: float = 30.0, **params: Any
    ) -> dict[str, Any]:
        """Send one DevTools command and wait for its answer.

        Args:
            method: The command, e.g. ``"Page.navigate"``.
            session: Whether it goes to the page (else to the browser).
            timeout: How long to wait [s], more than 0.
            **params: Its parameters: JSON values (dicts with str keys, lists,
                tuples, str, bool, None, int within +-(2**53 - 1) and finite float).

        Returns:
            The command's result.

        Raises:
            InvalidArgumentError: ``method`` is not a str, ``timeout`` is not a
                positive number, or a parameter is not a JSON value (the error
                names it, e.g. ``params['clip']['x']``).
            NonFiniteError: a parameter holds NaN or an infinity (JSON has none:
                ``json.dumps`` wrote ``NaN``, which Chromium refuses).
            CukekinError: an error answer, or no answer in time.
        """
        if not isinstance(method, str):
            raise InvalidArgumentError("method", "a DevTools command name (str)", describe(method))
        timeout = as_float(timeout, "timeout", positive=True, unit="s")
        for name, value in params.items():
            _check_json(value, f"params[{name!r}]")
        message: dict[str, Any] = {"id": self._next_id + 1, "method": method, "params": params}
        if session:
            message["sessionId"] = self._session
        encoded = json.dumps(message, allow_nan=False).encode() + b"\0"
        self._next_id += 1
        self._out.write(encoded)
        while True:
            answer = self._read(timeout)
            if answer.get("id") == self._next_id:
                if "error" in answer:
                    raise CukekinError(f"Chromium: {method}: {answer['error']}")
                return dict(answer.get("result", {}))

    def open(self, url: str, timeout: float = 30.0) -> None:
        """Load a page; returns once its load event has fired.

        Args:
            url: Its address (``http://``, ``file://``).
            timeout: How long to wait [s].

        Raises:
            CukekinError: the page did not load in time.
        """
        self._loaded = False
        self.send("Page.navigate", url=url, session=True)
        deadline = time.monotonic() + timeout
        while not self._loaded:
            self._read(max(deadline - time.monotonic(), 0.0))

    def advance_virtual_time(self, budget: float, timeout: float = 60.0) -> None:
        """Run the page for ``budget`` of virtual time, as ``--virtual-time-budget`` does.

        Virtual time waits for pending network fetches and jumps from timer to
        timer while the page is idle; afterwards it stays paused, so later
        screenshots show the page at that instant.

        Args:
            budget: Virtual time to run [ms], more than 0 and at most a day.
            timeout: How long to wait for it [s] of real time, more than 0.

        Raises:
            InvalidArgumentError: ``budget`` or ``timeout`` is not a number in
                its range (NaN reached Chromium as invalid JSON and hung the
                call; 0 or less never ran out).
            NonFiniteError: ``budget`` or ``timeout`` is NaN or infinite.
            CukekinError: the budget did not run out in time (a page that keeps
                its main thread busy on every timer tick).
        """
        budget = as_float(budget, "budget", positive=True, maximum=MAX_BUDGET, unit="ms")
        timeout = as_float(timeout, "timeout", positive=True, unit="s")
        expired = self._budgets_expired
        self.send(
            "Emulation.setVirtualTimePolicy",
            policy="pauseIfNetworkFetchesPending",
            budget=budget,
            maxVirtualTimeTaskStarvationCount=9999,  # as Chromium's own flag sets it
            session=True,
        )
        deadline = time.monotonic() + timeout
        while self._budgets_expired == expired:
            left = deadline - time.monotonic()
            if left <= 0.0:
                raise CukekinError(
                    f"{budget:g} ms of virtual time did not run out in {timeout:g} s"
                )
            try:
                self._read(min(left, 1.0))
            except CukekinError as error:
                if self._process.poll() is not None or "did not answer" not in str(error):
                    raise

    def screenshot(self, attempts: int = 20) -> bytes:
        """A PNG of the viewport as it is now.

        Args:
            attempts: Tries while the page is between documents.
        """
        for _ in range(attempts - 1):
            try:
                for selector in self.hidden:
                    self.hide(selector)
                result = self.send("Page.captureScreenshot", format="png", session=True)
                return base64.b64decode(result["data"])
            except CukekinError as error:
                if "Not attached" not in str(error):
                    raise
                time.sleep(0.25)
        result = self.send("Page.captureScreenshot", format="png", session=True)
        return base64.b64decode(result["data"])

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page.

        Args:
            expression: The expression.
        """
        result = self.send(
            "Runtime.evaluate", expression=expression, returnByValue=True, session=True
        )
        return result.get("result", {}).get("value")

    def hide(self, selector: str) -> None:
        """Hide the page's elements that match a CSS selector (a notification over the scene).

        Args:
            selector: The selector, e.g. ``".mantine-Notifications-root"``.
        """
        self.evaluate(
            f"document.querySelectorAll({json.dumps(selector)})"
            ".forEach(e => e.style.setProperty('display', 'none', 'important'))"
        )

    def wait_for(
        self, ready: Callable[[bytes], bool], timeout: float = 15.0, interval: float = 0.5
    ) -> bytes:
        """Screenshots until one satisfies ``ready``; the last one.

        Args:
            ready: Whether a PNG shows what is awaited.
            timeout: How long to try [s].
            interval: Pause between screenshots [s].

        Returns:
            The first PNG that is ready, or the last taken when time ran out.
        """
        deadline = time.monotonic() + timeout
        while True:
            png = self.screenshot()
            if ready(png) or time.monotonic() > deadline:
                return png
            time.sleep(interval)

    def __exit__(self, *exc: object) -> None:
        with contextlib.suppress(OSError):
            self._out.write(json.dumps({"id": 0, "method": "Browser.close"}).encode() + b"\0")
        try:
            self._process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()
        for stream in (self._out, self._in):
            stream.close()
        self._profile.cleanup()


def _check_json(value: object, name: str, depth: int = 0) -> None:
    """Raise unless ``value`` is a JSON value :func:`json.dumps` writes as valid JSON.

    Args:
        value: A command parameter, or a part of one.
        name: Where it is, for the message (``params['clip']['x']``).
        depth: How deep in the parameter it is (a cycle or a very deep nesting stops at 64).

    Raises:
        InvalidArgumentError: a value of another type, a dict key that is not a
            str, or nesting deeper than 64.
        NonFiniteError: a float NaN or infinity.
    """
    if depth > 64:
        raise InvalidArgumentError(
            name, "JSON nested at most 64 deep", "a deeper (or cyclic) value"
        )
    if value is None or isinstance(value, (str, bool)):
        return
    if isinstance(value, int):  # JavaScript reads numbers as doubles: exact within 2**53
        if abs(value) > _SAFE_INTEGER:
            raise InvalidArgumentError(
                name,
                "an integer within +-(2**53 - 1) (JavaScript's safe integers)",
                describe(value),
            )
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise NonFiniteError(name, "a finite number (JSON has no NaN or infinity)", repr(value))
        return
    if isinstance(value, dict):
        for key, item in value.items():
            if not isinstance(key, str):
                raise InvalidArgumentError(name, "a dict with str keys", f"key {describe(key)}")
            _check_json(item, f"{name}[{key!r}]", depth + 1)
        return
    if isinstance(value, (list, tuple)):
        for k, item in enumerate(value):
            _check_json(item, f"{name}[{k}]", depth + 1)
        return
    raise InvalidArgumentError(
        name, "a JSON value (dict, list, tuple, str, bool, None, int, float)", describe(value)
    )
