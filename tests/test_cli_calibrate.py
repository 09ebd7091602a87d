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
