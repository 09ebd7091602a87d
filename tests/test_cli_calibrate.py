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


def test_calibrate_prints_the_table_and_writes_the_urdf(
    tmp_path: Path, capsys: Capture, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # the URDF goes to the current folder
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


def test_the_urdf_goes_to_the_current_folder_not_beside_the_csv(
    tmp_path: Path, capsys: Capture, monkeypatch: pytest.MonkeyPatch
) -> None:
    # was: written beside the input, into the source tree (docs/data/...)
    source, work = tmp_path / "src", tmp_path / "work"
    source.mkdir()
    work.mkdir()
    csv = _copy(source)
    monkeypatch.chdir(work)
    assert main(["calibrate", str(csv)]) == 0
    assert (work / "measurements_calibrated.urdf").is_file()
    assert not (source / "measurements_calibrated.urdf").exists()
    out = tmp_path / "out"
    out.mkdir()
    assert main(["calibrate", str(csv), "--output", str(out)]) == 0
    assert (out / "measurements_calibrated.urdf").is_file()
    capsys.readouterr()
    assert main(["calibrate", str(csv), "--output", str(tmp_path / "none")]) == 2
    assert "--output: expected an existing folder" in capsys.readouterr().err


def test_a_header_in_metres_is_read_in_metres(
    tmp_path: Path, capsys: Capture, monkeypatch: pytest.MonkeyPatch
) -> None:
    # was: 'x [m]' read as mm, then "positions: ... (metres, not millimetres?)"
    monkeypatch.chdir(tmp_path)
    data = ck.read_measurements(EXAMPLE)
    path = tmp_path / "metres.csv"
    ck.write_measurements(path, data.q, data.positions, data.joint_names)
    text = path.read_text().replace("[mm]", "[m]").splitlines()
    rows = [text[0]] + [
        ",".join(c if k < 4 else repr(float(c) / 1e3) for k, c in enumerate(line.split(",")))
        for line in text[1:]
    ]
    path.write_text("\n".join(rows) + "\n")
    code = main(["calibrate", str(path), "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert main(["calibrate", str(_copy(tmp_path)), "--json"]) == 0
    in_mm = json.loads(capsys.readouterr().out)
    in_m = json.loads(out)
    assert in_m["rms_before"] == pytest.approx(in_mm["rms_before"], rel=1e-6)  # the same fit
    assert in_m["rms_after"] == pytest.approx(in_mm["rms_after"], rel=1e-3)


def test_degrees_with_metres(
    tmp_path: Path, capsys: Capture, monkeypatch: pytest.MonkeyPatch
) -> None:
    # was: --si switched both: degrees with metres could not be said
    monkeypatch.chdir(tmp_path)
    code = main(["calibrate", str(_copy(tmp_path)), "--length-unit", "m"])
    out, err = capsys.readouterr()
    assert code == 0, err
    a2 = next(line for line in out.splitlines() if line.startswith("a2 "))
    assert a2.split()[1] == "0.2846000" and a2.split()[-1] == "m"
    alpha1 = next(line for line in out.splitlines() if line.startswith("alpha1 "))
    assert alpha1.split()[1] == "90.0000" and alpha1.split()[-1] == "deg"
    code = main(
        ["calibrate", str(_copy(tmp_path)), "--si", "--angle-unit=deg", "--json", "--compliance"]
    )
    out, err = capsys.readouterr()
    assert code == 0, err
    units = {row["name"]: row["unit"] for row in json.loads(out)["parameters"]}
    assert units["a2"] == "m" and units["alpha1"] == "deg" and units["c2"] == "deg/(N m)"
