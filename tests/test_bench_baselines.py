"""benchmarks/baselines.py --quick: plan_path and OMPL on the Panda and cucumber problems.

A smoke run of the planning benchmark (the baselines VAMP and roboplan are left
out: they are not in the lock). It checks that the run completes, that the
exact check's bounding filter gives coal's answers, that cukekin's ``free()``
agrees with that exact check, and that no path plan_path returns collides
under it. Skipped without OMPL (the ``bench`` extra).
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "benchmarks.baselines", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
        check=False,
    )


def test_quick_run_cukekin_and_ompl() -> None:
    pytest.importorskip("ompl.geometric")
    try:
        importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data (the test extra) is not installed")
    result = _run("--quick", "--tools", "cukekin,ompl")
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout
    checks = re.findall(
        r"differs from coal on every pair at (\d+), cukekin's free\(\) from it at (\d+)", out
    )
    assert len(checks) == 2, out  # the Panda set and the cucumber set
    assert all(f == "0" and c == "0" for f, c in checks), out
    rows = re.findall(
        r"^\| (\w+) \| (\w+) \| (\d+)/(\d+) \|(?: [^|]+ \|){4} (\d+) \| (\d+) \|$",
        out,
        re.M,
    )
    table = {(s, t): (int(k), int(n), int(bad) + int(lim)) for s, t, k, n, bad, lim in rows}
    assert set(table) == {(s, t) for s in ("panda", "cucumber") for t in ("cukekin", "ompl")}, out
    assert table["panda", "cukekin"][1] == 4 and table["cucumber", "cukekin"][1] == 2
    assert table["panda", "cukekin"][2] == 0 and table["cucumber", "cukekin"][2] == 0, out
    counts = re.findall(
        r"^# cukekin on (\w+): checks per plan median (\d+), .* total (\d+);", out, re.M
    )
    assert [name for name, _, _ in counts] == ["panda", "cucumber"], out
    assert all(0 < int(median) <= int(total) for _, median, total in counts), out


def test_unknown_tool_set_and_a_negative_count_are_refused() -> None:
    result = _run("--tools", "cukekin,moveit")
    assert result.returncode == 2 and "moveit" in result.stderr and "vamp" in result.stderr
    result = _run("--quick", "--sets", "mars")
    assert result.returncode == 2 and "mars" in result.stderr and "panda" in result.stderr
    result = _run("--quick", "--cross-check", "-5")
    assert result.returncode == 2 and "--cross-check" in result.stderr and "-5" in result.stderr
