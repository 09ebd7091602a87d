"""cukekin calibrate: the shipped example CSV, its table, RMS and URDF; bad files."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.app.cli import main

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "data" / "measurements.csv"
Capture = pytest.CaptureFixture[str]


def _copy(tmp_path: Path) -> Path:
    path = tmp_path / "measurements.csv"
    shutil.copy(EXAMPLE, path)
    return path


def test_calibrate_prints_the_table_and_writes_the_urdf(tmp_path: Path, capsys: Capture) -> None:
    csv = _copy(tmp_path)
    code = main(["calibrate", str(csv), "--compliance", "--save", str(tmp_path / "c.json")])
    out, err = capsys.readouterr()
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("30 measurements;") and "joint compliance included" in lines[0]
    assert lines[1].split() == [
        "parameter",
        "nominal",
        "calibrated",
        "change",
        "std",
        "error",
        "unit",
    ]
    a2 = next(line for line in lines if line.startswith("a2 "))
    assert a2.split()[1] == "284.6000" and a2.split()[-1] == "mm"
    assert any(line.startswith("c2 ") and line.endswith("deg/(N m)") for line in lines)
    assert "fixed (not identifiable from these data): " in out and "theta1" in out
    rms = next(line for line in lines if line.startswith("RMS before"))
    before, after = float(rms.split()[2]), float(rms.split()[5])
    assert before > 2.0 and after < 0.03  # mm
    urdf = tmp_path / "measurements_calibrated.urdf"
    arm = ck.Arm.from_urdf(urdf, "tool")
    calibration = ck.Calibration.load(tmp_path / "c.json")
    q = calibration.q[:5]
    np.testing.assert_allclose(arm.fk(q)[:, :3, 3], calibration.arm.fk(q)[:, :3, 3], atol=1e-12)


def test_calibrate_json(tmp_path: Path, capsys: Capture) -> None:
    csv = _copy(tmp_path)
    code = main(["calibrate", str(csv), "--json", "--urdf", str(tmp_path / "x.urdf")])
    out, _ = capsys.readouterr()
    assert code == 0
    document = json.loads(out)
    assert document["measurements"] == 30 and document["urdf"] == str(tmp_path / "x.urdf")
    assert document["rms_after"] < document["rms_before"] and document["units"]["rms"] == "mm"
    names = {row["name"] for row in document["parameters"]}
    assert "c2" not in names and "a2" in names  # no compliance asked for
    assert (tmp_path / "x.urdf").exists()


def test_bad_files(tmp_path: Path, capsys: Capture) -> None:
    code = main(["calibrate", str(tmp_path / "missing.csv")])
    _, err = capsys.readouterr()
    assert code == 2 and "cukekin calibrate: error: path: expected a readable CSV file" in err
    three = tmp_path / "three.csv"
    three.write_text("a,b,c,x,y,z\n1,2,3,4,5,6\n")
    code = main(["calibrate", str(three)])
    _, err = capsys.readouterr()
    assert code == 2 and "expected 4 joint columns (waist, shoulder, elbow, wrist)" in err


def test_unwritable_outputs_are_one_line_errors_with_code_2(
    tmp_path: Path, capsys: Capture
) -> None:
    # was: --urdf exited 1 without "error:", --save's message named "path"
    csv = _copy(tmp_path)
    code = main(["calibrate", str(csv), "--urdf", str(tmp_path)])
    _, err = capsys.readouterr()
    assert code == 2 and err.startswith("cukekin calibrate: error: --urdf: cannot write ")
    assert len(err.splitlines()) == 1
    code = main(["calibrate", str(csv), "--urdf", str(tmp_path / "x.urdf"), "--save", "/no/x"])
    _, err = capsys.readouterr()
    assert code == 2 and err.startswith("cukekin calibrate: error: --save: expected a writable")


@pytest.mark.parametrize(
    ("text", "args", "message"),
    [
        # was: a traceback (numpy's zero-size reduction error)
        ("waist,shoulder,elbow,wrist,x,y,z\n", [], "q: expected shape (N, 4) with N >= 1"),
        # was: a traceback (_csv.Error)
        ("waist,shoulder,elbow,wrist,x,y,z\n" + "1" * 200_000 + ",2,3,4,5,6,7\n", [], "limit"),
    ],
)
def test_bad_files_never_give_a_traceback(
    tmp_path: Path, capsys: Capture, text: str, args: list[str], message: str
) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    code = main(["calibrate", str(path), *args])
    _, err = capsys.readouterr()
    assert code == 2 and err.startswith("cukekin calibrate: error: ") and message in err


def test_si_on_a_file_in_degrees_says_so(tmp_path: Path, capsys: Capture) -> None:
    # was: "q: expected configurations varied enough ...": misleading
    code = main(["calibrate", str(_copy(tmp_path)), "--si"])
    _, err = capsys.readouterr()
    assert code == 2 and "degrees given as radians?" in err


@pytest.mark.parametrize("option", ["--urdf", "--save"])
def test_the_measurements_are_never_overwritten(
    tmp_path: Path, capsys: Capture, option: str
) -> None:
    # was: `--urdf FILE` with the CSV's own name replaced the measurements by the URDF
    csv = _copy(tmp_path)
    before = csv.read_text()
    code = main(["calibrate", str(csv), "--urdf", str(tmp_path / "x.urdf"), option, str(csv)])
    _, err = capsys.readouterr()
    assert code == 2 and f"error: {option}: " in err and "is the measurements file" in err
    assert csv.read_text() == before
