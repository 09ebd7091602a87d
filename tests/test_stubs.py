"""The checked-in type stubs of the compiled core are what nanobind's stubgen makes now.

Regenerate them with ``make stubs`` after changing a binding.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import cukekin

STUBS = sorted(Path(cukekin.__file__).parent.glob("_*_core.pyi"))


@pytest.mark.parametrize("stub", STUBS, ids=lambda p: p.stem)
def test_stub_matches_the_module(stub: Path, tmp_path: Path) -> None:
    fresh = tmp_path / stub.name
    command = [sys.executable, "-m", "nanobind.stubgen", "-q", "-m", f"cukekin.{stub.stem}"]
    subprocess.run([*command, "-o", str(fresh)], check=True)
    assert fresh.read_text() == stub.read_text(), f"{stub.name} is stale: run `make stubs`"
