"""``cukekin ik -`` and ``--file``: one target per line, one status per line."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.app._batch import MAX_LINE, MAX_REPORTED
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
    assert out.splitlines()[2].startswith("1,700,200,670,OK")
    assert f"{path} line 2: field 3 (z)" in err and "'abc'" in err
    assert main(["ik", "--file", str(tmp_path / "missing.txt")]) == 2
    assert "cannot read" in capsys.readouterr().err


@pytest.mark.parametrize("text", ["1 2\n", "1 2 3 4\n", "nan 0 0\n", "# nothing\n", ""])
def test_bad_input_exits_2(capsys: Capture, monkeypatch: pytest.MonkeyPatch, text: str) -> None:
    code, out, err = run_stdin(capsys, monkeypatch, text, "--json")
    assert code == 2 and json.loads(out)["status"] == "INVALID_ARGUMENT"
    assert len(err.strip().splitlines()) == 1


def test_a_bad_line_keeps_the_good_ones(capsys: Capture, monkeypatch: pytest.MonkeyPatch) -> None:
    text = "700 200 670\n700 200 abc\n\n500 0 -300\n1 2\n"
    code, out, err = run_stdin(capsys, monkeypatch, text)
    assert code == 2
    assert out.splitlines()[2:] == [
        "1,700,200,670,OK,15.95,55.82,-33.48,-22.34",
        "4,500,0,-300,JOINT_LIMIT,,,,",
    ]
    assert err.splitlines() == [
        "cukekin ik: error: stdin line 2: field 3 (z): expected an ASCII decimal number [mm], "
        "got 'abc'",
        "cukekin ik: error: stdin line 5: expected x y z [mm], three finite numbers separated "
        "by spaces or commas, got '1 2'",
    ]
    code, out, _ = run_stdin(capsys, monkeypatch, text, "--json")
    rows = [json.loads(line) for line in out.splitlines()]
    assert code == 2 and [(r["line"], r["status"]) for r in rows] == [
        (1, "OK"),
        (2, "INVALID_ARGUMENT"),
        (4, "JOINT_LIMIT"),
        (5, "INVALID_ARGUMENT"),
    ]
    assert "line 2" in rows[1]["message"]


def test_many_bad_lines_are_counted_past_the_first(
    capsys: Capture, monkeypatch: pytest.MonkeyPatch
) -> None:
    code, out, err = run_stdin(capsys, monkeypatch, "x\n" * 50 + "700 200 670\n")
    assert code == 2 and out.splitlines()[2].startswith("51,700,200,670,OK")
    lines = err.splitlines()
    assert len(lines) == MAX_REPORTED + 1 and "line 20:" in lines[MAX_REPORTED - 1]
    assert lines[-1] == f"cukekin ik: error: {50 - MAX_REPORTED} more bad lines not shown"


def test_all_branches_of_a_batch(capsys: Capture, monkeypatch: pytest.MonkeyPatch) -> None:
    code, out, _ = run_stdin(capsys, monkeypatch, "700 200 670\n2000 0 0\n", "--all")
    lines = out.splitlines()
    assert code == 1 and len(lines) == 2 + 2 * len(ck.IK_BRANCHES)
    assert lines[0] == "line,x,y,z,waist_branch,elbow_branch,status,waist,shoulder,elbow,wrist"
    assert lines[1] == ",mm,mm,mm,,,,deg,deg,deg,deg"
    assert lines[2] == "1,700,200,670,+1,-1,OK,15.95,55.82,-33.48,-22.34"
    assert [line.split(",")[6] for line in lines[6:]] == ["OUT_OF_REACH"] * 4
    code, out, _ = run_stdin(capsys, monkeypatch, "0.7 0.2 0.67\n", "--all", "--json", "--si")
    (row,) = [json.loads(line) for line in out.splitlines()]
    single = ck.CucumberArm().ik_all([0.7, 0.2, 0.67])
    assert code == 0 and [b["branch"] for b in row["branches"]] == [list(b) for b in ck.IK_BRANCHES]
    np.testing.assert_allclose(row["branches"][0]["q"], single.q[0])
    assert [b["q"] is None for b in row["branches"]] == (~single.ok).tolist()


def _run_cli(stdin: bytes) -> tuple[subprocess.CompletedProcess[bytes], int]:
    """``cukekin ik -`` in a child process: its result and its peak memory [KiB]."""
    code = (
        "import resource, subprocess, sys\n"
        "done = subprocess.run([sys.executable, '-m', 'cukekin', 'ik', '-'],"
        " input=sys.stdin.buffer.read(), capture_output=True)\n"
        "sys.stdout.buffer.write(done.stdout); sys.stderr.buffer.write(done.stderr)\n"
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr)\n"
        "sys.exit(done.returncode)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], input=stdin, capture_output=True)
    return done, int(done.stderr.splitlines()[-1])


def test_a_huge_line_is_capped_and_not_echoed() -> None:
    done, peak = _run_cli(b"9" * 40_000_000 + b"\n700 200 670\n")
    err = done.stderr.decode().splitlines()[:-1]
    assert done.returncode == 2 and len(err) == 1
    assert err[0].startswith(f"cukekin ik: error: stdin line 1: longer than {MAX_LINE} characters")
    assert len(err[0]) < 200 and err[0].endswith("...")
    assert b"2,700,200,670,OK" in done.stdout
    assert peak < 200_000  # KiB: one target alone takes ~95 MB; the uncapped read took 290 MB


def test_binary_input_is_bad_input(capsys: Capture, tmp_path: Path) -> None:
    done, _ = _run_cli(bytes(range(256)) * 4)
    err = done.stderr.decode().splitlines()[:-1]
    assert done.returncode == 2 and b"Traceback" not in done.stderr
    assert err and all(line.startswith("cukekin ik: error: stdin") for line in err)
    path = tmp_path / "binary.txt"
    path.write_bytes(bytes(range(128, 256)))
    assert main(["ik", "--file", str(path)]) == 2
    assert capsys.readouterr().err == (
        f"cukekin ik: error: {path}: not text (expected UTF-8 lines of x y z)\n"
    )


@pytest.mark.parametrize(
    ("line", "field"),
    [
        ("700 200 \u0666\u0667\u0660", "field 3 (z)"),  # Arabic-Indic digits: float() takes them
        ("5_00 200 670", "field 1 (x)"),  # float("5_00") is 500.0
        ("700 \uff12\uff10\uff10 670", "field 2 (y)"),  # full-width digits
        ("700 200\u3000670", "field 2 (y)"),  # an ideographic space is no separator
        ("700 inf 670", "field 2 (y): expected a finite number"),
    ],
)
def test_only_ascii_decimal_numbers_are_targets(
    line: str, field: str, monkeypatch: pytest.MonkeyPatch, capsys: Capture
) -> None:
    code, _, err = run_stdin(capsys, monkeypatch, f"{line}\n")
    assert code == 2 and f"stdin line 1: {field}" in err
