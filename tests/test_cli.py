"""The command line: operators' units, JSON, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import cukekin as ck
from cukekin.app.cli import main


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_ik_prints_the_papers_angles(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "ik", "700", "200", "670")
    assert code == 0 and out.strip() == "15.95 55.82 -33.48 -22.34"


def test_ik_si_json_and_pitch(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "ik", "0.7", "0.2", "0.67", "--si", "--json")
    data = json.loads(out)
    assert code == 0 and data["status"] == "OK" and data["units"] == "rad"
    np.testing.assert_allclose(data["q"], ck.CucumberArm().ik([0.7, 0.2, 0.67]).q)
    code, out, _ = run(capsys, "ik", "650", "50", "500", "--pitch", "10", "--json")
    assert code == 0 and abs(sum(json.loads(out)["q"][1:]) - 10.0) < 1e-9


def test_ik_all_branches(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "ik", "700", "200", "670", "--all")
    lines = out.strip().splitlines()
    assert code == 0 and len(lines) == 4
    assert "OK" in lines[0] and "15.95 55.82 -33.48 -22.34" in lines[0]
    assert "JOINT_LIMIT" in lines[1]


def test_fk_round_trip(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "fk", "15.95", "55.82", "-33.48", "-22.34")
    x, y, z = (float(v) for v in out.split())
    assert code == 0 and abs(x - 700) < 0.1 and abs(y - 200) < 0.1 and abs(z - 670) < 0.1
    code, out, _ = run(capsys, "fk", "0", "0", "0", "0", "--json")
    assert json.loads(out)["position"] == pytest.approx([885.2, 0.0, 270.0])


def test_geometry_override(capsys: pytest.CaptureFixture[str]) -> None:
    _, out, _ = run(capsys, "fk", "0", "0", "0", "0", "--l4", "200")
    assert float(out.split()[0]) == pytest.approx(284.6 + 433.0 + 200.0)


def test_urdf_to_stdout_and_file(capsys: pytest.CaptureFixture[str], tmp_path: object) -> None:
    code, out, _ = run(capsys, "urdf")
    assert code == 0 and out == ck.CucumberArm().urdf
    path = f"{tmp_path}/arm.urdf"
    assert main(["urdf", "-o", path]) == 0
    with open(path) as handle:
        assert handle.read() == out


def test_plan_csv_and_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(
        capsys, "plan", "--start", "0", "45", "-60", "15", "--goal-xyz", "700", "200", "670"
    )
    lines = out.strip().splitlines()
    assert code == 0 and lines[0].startswith("t,q1,q2,q3,q4,dq1")
    last = [float(v) for v in lines[-1].split(",")]
    np.testing.assert_allclose(last[1:5], [15.95, 55.82, -33.48, -22.34], atol=0.005)
    assert last[5:9] == [0.0, 0.0, 0.0, 0.0]
    first = [float(v) for v in lines[1].split(",")]
    assert first[0] == 0.0 and first[1:5] == [0.0, 45.0, -60.0, 15.0]
    code, out, _ = run(capsys, "plan", "--cycle", "--json")
    data = json.loads(out)
    assert code == 0 and data["columns"][0] == "t" and len(data["rows"]) > 100
    t = np.array(data["rows"])[:, 0]
    np.testing.assert_allclose(np.diff(t), 0.01, atol=1e-9)


@pytest.mark.parametrize(
    ("args", "code"),
    [
        (["ik", "2000", "0", "0"], 1),
        (["ik", "700", "200"], 2),
        (["ik", "700", "200", "abc"], 2),
        (["ik", "700", "200", "670", "9"], 2),
        (["fk", "1", "2", "3"], 2),
        (["fk", "nan", "0", "0", "0"], 2),
        (["plan", "--start", "0", "0", "0", "0"], 2),
        (["plan", "--start", "0", "45", "-60", "15", "--goal", "0", "-10", "0", "0"], 2),
        (["plan", "--start", "0", "45", "-60", "15", "--goal-xyz", "2000", "0", "0"], 1),
        (["plan", "--cycle", "--period", "-1"], 2),
        (["ik", "700", "200", "670", "--pitch", "inf"], 2),
        (["ik", "700", "200", "670", "--extra"], 2),
        (["teleport"], 2),
        ([], 2),
        (["fk", "0", "0", "0", "0", "--l2", "-5"], 2),
    ],
)
def test_bad_arguments_exit_non_zero_with_one_line(
    capsys: pytest.CaptureFixture[str], args: list[str], code: int
) -> None:
    try:
        got = main(args)
    except SystemExit as exc:  # argparse exits for usage errors
        got = int(exc.code or 0)
    _, err = capsys.readouterr()
    assert got == code
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("cukekin")


def test_console_script_runs_without_traceback() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "cukekin", "ik", "2000", "0", "0"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 1 and "unreachable" in result.stderr
    assert "Traceback" not in result.stderr


def test_output_into_a_missing_folder_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "urdf", "-o", "/nonexistent/folder/arm.urdf")
    assert code == 1 and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_two_decimals_and_no_negative_zero(capsys: pytest.CaptureFixture[str]) -> None:
    _, out, _ = run(capsys, "fk", "0", "0", "0", "0")
    assert out.strip() == "885.20 0.00 270.00"
