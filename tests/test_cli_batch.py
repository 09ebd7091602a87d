"""``cukekin ik -`` and ``--file``: one target per line, one status per line."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.app.cli import main

Capture = pytest.CaptureFixture[str]
TARGETS = (
    "# the paper's target, one too far, one under the shoulder\n"
    "700 200 670\n\n700, 200, 2000  # far\n500,0,-300\n"
)


def run_stdin(
    capsys: Capture, monkeypatch: pytest.MonkeyPatch, text: str, *args: str
) -> tuple[int, str, str]:
    monkeypatch.setattr("sys.stdin", io.StringIO(text))
    code = main(["ik", "-", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_csv_with_header_units_and_status(capsys: Capture, monkeypatch: pytest.MonkeyPatch) -> None:
    code, out, _ = run_stdin(capsys, monkeypatch, TARGETS)
    lines = out.strip().splitlines()
    assert code == 1
    assert lines[0] == "line,x,y,z,status,waist,shoulder,elbow,wrist"
    assert lines[1] == ",mm,mm,mm,,deg,deg,deg,deg"
    assert lines[2] == "2,700,200,670,OK,15.95,55.82,-33.48,-22.34"
    assert lines[3] == "4,700,200,2000,OUT_OF_REACH,,,,"
    assert lines[4] == "5,500,0,-300,JOINT_LIMIT,,,,"


def test_json_lines(capsys: Capture, monkeypatch: pytest.MonkeyPatch) -> None:
    code, out, _ = run_stdin(capsys, monkeypatch, "0.7 0.2 0.67\n0.6,-0.25,0.8\n", "--si", "--json")
    rows = [json.loads(line) for line in out.strip().splitlines()]
    assert code == 0 and [r["status"] for r in rows] == ["OK", "OK"]
    expected = ck.CucumberArm().ik([[0.7, 0.2, 0.67], [0.6, -0.25, 0.8]]).q
    np.testing.assert_allclose([r["q"] for r in rows], expected)
    assert rows[0]["units"] == {"target": "m", "q": "rad"} and rows[1]["line"] == 2


def test_file_and_exit_codes(capsys: Capture, tmp_path: Path) -> None:
    path = tmp_path / "targets.txt"
    path.write_text("700 200 670\n650 50 500\n")
    assert main(["ik", "--file", str(path)]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 4
    path.write_text("700 200 670\n700 200 abc\n")
    assert main(["ik", "--file", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and f"{path} line 2" in err and "'700 200 abc'" in err
    assert main(["ik", "--file", str(tmp_path / "missing.txt")]) == 2
    assert "cannot read" in capsys.readouterr().err


@pytest.mark.parametrize("text", ["1 2\n", "1 2 3 4\n", "nan 0 0\n", "# nothing\n", ""])
def test_bad_input_exits_2(capsys: Capture, monkeypatch: pytest.MonkeyPatch, text: str) -> None:
    code, out, err = run_stdin(capsys, monkeypatch, text, "--json")
    assert code == 2 and json.loads(out)["status"] == "INVALID_ARGUMENT"
    assert len(err.strip().splitlines()) == 1


def test_batch_and_all_do_not_mix(capsys: Capture, monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run_stdin(capsys, monkeypatch, "700 200 670\n", "--all")
    assert code == 2 and "--all" in err
