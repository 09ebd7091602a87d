"""Ctrl-C in a child process: start a script, wait until it is busy, send it SIGINT."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

# A shell without job control starts background commands with SIGINT ignored (`make
# pytest`'s shards), and Python installs no KeyboardInterrupt handler where SIGINT starts
# ignored: the child gets the handler a terminal's Python has, whoever started the suite.
_HANDLER = "import signal; signal.signal(signal.SIGINT, signal.default_int_handler)\n"


def interrupt_script(script: str, delay: float = 0.5) -> tuple[int, str, str, float]:
    """Run ``script`` (it prints ``ready`` first), send SIGINT ``delay`` [s] after that.

    The child runs with Python's own SIGINT handler (``KeyboardInterrupt``), as at a
    terminal, even where the suite was started with SIGINT ignored.

    Returns:
        ``(exit status, stdout after "ready", stderr, time.monotonic() of the sending)``
        (CLOCK_MONOTONIC is the machine's: a child's own readings compare with it).
    """
    child = subprocess.Popen(
        [sys.executable, "-c", _HANDLER + script],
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
