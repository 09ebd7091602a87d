"""The command line: operators' units, strict JSON, exit codes, one-line errors."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import cukekin as ck
from cukekin.app.cli import main

Capture = pytest.CaptureFixture[str]


def run(capsys: Capture, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def strict_json(text: str) -> Any:
    """json.loads that refuses NaN and infinities (which are not JSON)."""

    def refuse(name: str) -> None:
        raise ValueError(f"not JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_ik_prints_the_papers_angles(capsys: Capture) -> None:
    code, out, _ = run(capsys, "ik", "700", "200", "670")
    assert code == 0 and out.strip() == "15.95 55.82 -33.48 -22.34"


def test_ik_si_json_and_pitch(capsys: Capture) -> None:
    code, out, _ = run(capsys, "ik", "0.7", "0.2", "0.67", "--si", "--json")
    data = strict_json(out)
    assert code == 0 and data["status"] == "OK"
    assert data["units"] == {"target": "m", "q": "rad", "residual": "m"}
    np.testing.assert_allclose(data["q"], ck.CucumberArm().ik([0.7, 0.2, 0.67]).q)
    code, out, _ = run(capsys, "ik", "650", "50", "500", "--pitch", "10", "--json")
    assert code == 0 and abs(sum(strict_json(out)["q"][1:]) - 10.0) < 1e-9


def test_si_prints_six_significant_digits(capsys: Capture) -> None:
    _, out, _ = run(capsys, "ik", "0.7", "0.2", "0.67", "--si")
    expected = ck.CucumberArm().ik([0.7, 0.2, 0.67]).q
    assert out.split() == [f"{v:.6g}" for v in expected]
    _, out, _ = run(capsys, "fk", "0", "0", "0", "0", "--si")
    assert out.strip() == "0.8852 0 0.27"


def test_ik_all_branches_and_strict_json(capsys: Capture) -> None:
    code, out, _ = run(capsys, "ik", "700", "200", "670", "--all")
    lines = out.strip().splitlines()
    assert code == 0 and len(lines) == 4
    assert "OK" in lines[0] and "15.95 55.82 -33.48 -22.34" in lines[0]
    assert "JOINT_LIMIT" in lines[1] and lines[1].endswith("-")
    code, out, _ = run(capsys, "ik", "700", "200", "670", "--all", "--json")
    branches = strict_json(out)["branches"]
    assert [b["status"] for b in branches] == ["OK", "JOINT_LIMIT", "OUT_OF_REACH", "OUT_OF_REACH"]
    assert branches[0]["q"] is not None and all(b["q"] is None for b in branches[1:])


def test_fk_round_trip_and_json_units_per_field(capsys: Capture) -> None:
    code, out, _ = run(capsys, "fk", "15.95", "55.82", "-33.48", "-22.34")
    x, y, z = (float(v) for v in out.split())
    assert code == 0 and abs(x - 700) < 0.1 and abs(y - 200) < 0.1 and abs(z - 670) < 0.1
    code, out, _ = run(capsys, "fk", "0", "0", "0", "0", "--json")
    data = strict_json(out)
    assert data["position"] == pytest.approx([885.2, 0.0, 270.0])
    assert data["units"] == {"q": "deg", "position": "mm", "transform_tool_to_base": "m"}
    assert data["transform_tool_to_base"][0][3] == pytest.approx(0.8852)


def test_geometry_override(capsys: Capture) -> None:
    _, out, _ = run(capsys, "fk", "0", "0", "0", "0", "--l4", "200")
    assert float(out.split()[0]) == pytest.approx(284.6 + 433.0 + 200.0)
    _, out, _ = run(capsys, "fk", "0", "0", "0", "0", "--l4", "0.2", "--si")
    assert float(out.split()[0]) == pytest.approx(0.2846 + 0.433 + 0.2)


def test_urdf_to_stdout_and_file(capsys: Capture, tmp_path: Path) -> None:
    code, out, _ = run(capsys, "urdf")
    assert code == 0 and out == ck.CucumberArm().urdf
    path = tmp_path / "arm.urdf"
    assert main(["urdf", "-o", str(path)]) == 0
    assert path.read_text() == out


@pytest.mark.parametrize(
    ("args", "code"),
    [
        (["ik", "2000", "0", "0"], 1),
        (["ik", "700", "200"], 2),
        (["ik", "700", "200", "abc"], 2),
        (["ik", "700", "200", "670", "9"], 2),
        (["ik", "nan", "200", "670"], 2),
        (["ik", "700", "200", "inf"], 2),
        (["fk", "1", "2", "3"], 2),
        (["fk", "nan", "0", "0", "0"], 2),
        (["plan", "--start", "0", "0", "0", "0"], 2),
        (["plan", "--start", "0", "45", "-60", "15", "--goal", "0", "-10", "0", "0"], 2),
        (["plan", "--start", "0", "45", "-60", "15", "--goal-xyz", "2000", "0", "0"], 1),
        (["plan", "--cycle", "--period", "-1"], 2),
        (["ik", "700", "200", "670", "--pitch", "inf"], 2),
        (["ik", "700", "200", "670", "--extra"], 2),
        (["ik", "700", "200", "670", "--l3", "1e200"], 2),
        (["ik", "700", "200", "670", "--l2", "1e308"], 2),
        (["plan", "--cycle", "--vmax", "1e-320"], 2),
        (["plan", "--cycle", "--amax", "1e-320"], 2),
        (["plan", "--cycle", "--period", "1e-320"], 2),
        (["plan", "--start", "0", "45", "-60", "15", "--goal", "0", "45", "-60", "15"], 0),
        (["teleport"], 2),
        (["fk", "0", "0", "0", "0", "--l2", "-5"], 2),
    ],
)
def test_bad_arguments_exit_non_zero_with_one_line(
    capsys: Capture, args: list[str], code: int
) -> None:
    got, _, err = run(capsys, *args)
    assert got == code
    if code:
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert err.startswith("cukekin")


def test_errors_speak_the_users_units_without_float_noise(capsys: Capture) -> None:
    code, _, err = run(capsys, "ik", "700", "200", "2000")
    assert code == 1 and "(700, 200, 2000) mm" in err and "148.4 .. 717.6 mm" in err
    code, _, err = run(capsys, "ik", "0.7", "0.2", "2", "--si")
    assert code == 1 and "(0.7, 0.2, 2) m" in err and "0.1484 .. 0.7176 m" in err
    code, _, err = run(capsys, "ik", "500", "0", "-300")
    assert code == 1 and "shoulder" in err and "[0, 90] deg" in err
    code, _, err = run(capsys, "plan", "--start", "0", "-10", "0", "0", "--goal", *["0"] * 4)
    assert code == 2 and "shoulder = -10 deg" in err and "[0, 90] deg" in err
    assert not re.search(r"\d\.\d{7,}", err)


def test_failures_under_json_print_a_json_object(capsys: Capture) -> None:
    code, out, err = run(capsys, "ik", "700", "200", "2000", "--json")
    data = strict_json(out)
    assert code == 1 and data["status"] == "OUT_OF_REACH" and "out of reach" in data["message"]
    assert err.strip().endswith(data["message"])
    code, out, _ = run(capsys, "ik", "700", "200", "nan", "--json")
    assert code == 2 and strict_json(out)["status"] == "INVALID_ARGUMENT"
    code, out, _ = run(capsys, "fk", "0", "0", "--json")
    assert code == 2 and "required" in strict_json(out)["message"]


def test_version_and_bare_command_print_help(capsys: Capture) -> None:
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"cukekin {ck.__version__}"
    code, out, _ = run(capsys)
    assert code == 0 and out.startswith("usage: cukekin") and "plan" in out and "Exit codes" in out


@pytest.mark.parametrize("command", ["fk", "ik", "plan", "urdf", "demo", "bench", "servo"])
def test_help_shows_units_and_no_rest_markup(capsys: Capture, command: str) -> None:
    code, out, _ = run(capsys, command, "--help")
    assert code == 0 and "``" not in out and ":func:" not in out and " T T " not in out


def test_help_shows_the_arms_defaults_in_the_active_units(capsys: Capture) -> None:
    arm = ck.CucumberArm()
    _, out, _ = run(capsys, "plan", "--help")
    text = " ".join(out.split())
    assert f"{np.degrees(arm.velocity_limit[0]):.6g} deg/s" in text
    assert f"{np.degrees(arm.acceleration_limit[0]):.6g} deg/s^2" in text
    assert "[mm] (default 270)" in text and "WAIST SHOULDER ELBOW WRIST" in text
    _, out, _ = run(capsys, "plan", "--si", "--help")
    text = " ".join(out.split())
    assert f"the arm's, {arm.velocity_limit[0]:.6g} rad/s" in text
    assert "[m] (default 0.27)" in text
    _, out, _ = run(capsys, "fk", "--help")
    assert "WAIST SHOULDER ELBOW WRIST" in out and "[deg]" in out


def test_console_script_runs_without_traceback() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "cukekin", "ik", "2000", "0", "0"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 1 and "out of reach" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_closed_pipe_is_no_error() -> None:
    """`cukekin plan --cycle | head -1`: no "Broken pipe", exit 0."""
    process = subprocess.Popen(
        [sys.executable, "-m", "cukekin", "plan", "--cycle"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        bufsize=0,
    )
    assert process.stdout is not None and process.stderr is not None
    first = process.stdout.readline()
    process.stdout.close()
    err = process.stderr.read().decode()
    assert process.wait(timeout=60) == 0
    assert first.startswith(b"t,waist") and err == ""


def test_output_into_a_missing_folder_is_one_line(capsys: Capture) -> None:
    code, _, err = run(capsys, "urdf", "-o", "/nonexistent/folder/arm.urdf")
    assert code == 1 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "/nonexistent/folder/arm.urdf" in err


def test_two_decimals_and_no_negative_zero(capsys: Capture) -> None:
    _, out, _ = run(capsys, "fk", "0", "0", "0", "0")
    assert out.strip() == "885.20 0.00 270.00"
    _, out, _ = run(capsys, "fk", "-0", "0", "0", "0", "--si")
    assert "-0" not in out.split()


def test_metres_with_degrees_on_any_command(capsys: pytest.CaptureFixture[str]) -> None:
    # was: --si switched both units; metres with degrees could not be said
    assert main(["ik", "0.7", "0.2", "0.67", "--length-unit", "m"]) == 0
    assert capsys.readouterr().out.split() == ["15.9454", "55.8159", "-33.4782", "-22.3377"]
    assert main(["fk", "15.95", "55.82", "-33.48", "-22.34", "--length-unit=m"]) == 0
    x, y, z = (float(v) for v in capsys.readouterr().out.split())
    assert abs(x - 0.7) < 1e-3 and abs(y - 0.2) < 1e-3 and abs(z - 0.67) < 1e-3
    assert main(["ik", "700", "200", "670", "--si", "--length-unit", "mm"]) == 0  # wins over --si
    assert capsys.readouterr().out.split()[0] == "0.2783"  # rad
    assert main(["fk", "1", "2", "3", "4", "--length-unit", "km"]) == 2
    assert "invalid choice: 'km'" in capsys.readouterr().err
