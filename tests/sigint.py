"""Ctrl-C in a child process: start a script, wait until it is busy, send it SIGINT."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path


def interrupt_script(script: str, delay: float = 0.5) -> tuple[int, str, str, float]:
    """Run ``script`` (it prints ``ready`` first), send SIGINT ``delay`` [s] after that.

    Returns:
        ``(exit status, stdout after "ready", stderr, time.monotonic() of the sending)``
        (CLOCK_MONOTONIC is the machine's: a child's own readings compare with it).
    """
    child = subprocess.Popen(
        [sys.executable, "-c", script],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=Path(__file__).parents[1],
    )
    try:
        assert child.stdout is not None and child.stdout.readline() == "ready\n"
        time.sleep(delay)  # inside the kernel by now
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)  # generous: a loaded machine or a sanitizer
        return child.returncode, out, err, sent
    finally:
        child.kill()
        child.wait()
