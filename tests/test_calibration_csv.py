"""Measurements as CSV (deg, mm): round trips, instrument exports, bad files, the example."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck

from .calibration_cases import scenario

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "data" / "measurements.csv"


def test_csv_round_trip(tmp_path: Path) -> None:
    case = scenario()
    path = tmp_path / "m.csv"
    ck.write_measurements(path, case.q, case.measured, case.arm.joint_names, comment="a\nb")
    text = path.read_text().splitlines()
    assert text[:3] == ["# a", "# b", "waist,shoulder,elbow,wrist,x [mm],y [mm],z [mm]"]
    data = ck.read_measurements(path)
    assert data.joint_names == case.arm.joint_names
    np.testing.assert_allclose(data.q, case.q, atol=np.radians(0.5e-4))  # 4 decimals of deg
    np.testing.assert_allclose(data.positions, case.measured, atol=0.5e-7)  # of mm
    si = ck.read_measurements(path, angle_unit="rad", length_unit="m")
    np.testing.assert_allclose(si.q, np.degrees(case.q), atol=1e-4)  # no unit in the header
    np.testing.assert_allclose(si.positions, data.positions)  # "x [mm]": the header's unit


def test_an_instrument_export_reads(tmp_path: Path) -> None:
    path = tmp_path / "export.csv"
    path.write_text(
        "# FaroArm export\n\nJ1,J2,J3,J4,X,Y,Z\n10,20,-30,10,700.5,200,670\n1,2,3,4,,5,6\n"
    )
    data = ck.read_measurements(path)
    np.testing.assert_allclose(data.q[0], np.radians([10, 20, -30, 10]))
    np.testing.assert_allclose(data.positions[0], [0.7005, 0.2, 0.67])
    assert np.isnan(data.positions[1, 0])  # a failed reading: calibrate names its row


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a,b,c\n1,2,3\n", "path: expected a header of joint names then x, y, z"),
        ("j1,x,y,z\n1,2,3\n", "line 2: 3"),
        ("j1,x,y,z\n1,2,three,4\n", "path: expected numbers in every cell, got line 2"),
        ("# nothing\n", "path: expected a CSV file with a header row"),
    ],
)
def test_bad_csv_names_the_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ck.InvalidArgumentError, match=message):
        ck.read_measurements(path)


def test_bad_csv_arguments(tmp_path: Path) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="path: expected a readable CSV"):
        ck.read_measurements(tmp_path / "missing.csv")
    with pytest.raises(ck.InvalidArgumentError, match="angle_unit: expected one of"):
        ck.read_measurements(EXAMPLE, angle_unit="grad")  # type: ignore[arg-type]


def test_the_shipped_example_is_what_its_script_makes(tmp_path: Path) -> None:
    sys.path.insert(0, str(EXAMPLE.parents[1]))
    from make_calibration_example import write_example  # type: ignore[import-not-found]

    assert write_example(tmp_path / "m.csv").read_text() == EXAMPLE.read_text()


def test_a_byte_order_mark_is_not_part_of_the_first_name(tmp_path: Path) -> None:
    # was: the first joint read as '\ufeffwaist' (a spreadsheet's UTF-8 export)
    path = tmp_path / "bom.csv"
    path.write_bytes("\ufeffwaist,shoulder,elbow,wrist,x,y,z\n1,2,-3,4,700,200,670\n".encode())
    assert ck.read_measurements(path).joint_names == ("waist", "shoulder", "elbow", "wrist")


@pytest.mark.parametrize(
    ("row", "what"),
    [
        ("10,20,-30,10,1e400,200,670", "1e400 read as inf"),
        ("10,20,-30,10,inf,200,670", "inf position"),
        ("10,20,-30,10,Infinity,200,670", "Infinity position"),
        ("nan,20,-30,10,700,200,670", "nan angle named q, not the line"),
        (",20,-30,10,700,200,670", "empty angle named q, not the line"),
        ("1e400,20,-30,10,700,200,670", "1e400 angle named q, not the line"),
    ],
)
def test_non_finite_cells_name_their_line(tmp_path: Path, row: str, what: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(f"# export\nwaist,shoulder,elbow,wrist,x,y,z\n1,2,-3,4,700,200,670\n{row}\n")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: expected finite joint angles") as e:
        ck.read_measurements(path)
    assert "line 4" in str(e.value), what


def test_a_field_beyond_the_csv_limit_is_our_error(tmp_path: Path) -> None:
    # was: _csv.Error leaked
    path = tmp_path / "huge.csv"
    path.write_text("waist,shoulder,elbow,wrist,x,y,z\n" + "1" * 200_000 + ",2,3,4,5,6,7\n")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: expected a CSV file, got .*limit"):
        ck.read_measurements(path)


def test_nameless_joint_columns_name_the_file_and_line(tmp_path: Path) -> None:
    # was: "joint_names: expected 4 names", an argument the caller never passed
    path = tmp_path / "blank.csv"
    path.write_text("  , ,,,x,y,z\n1,2,3,4,5,6,7\n")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: expected a name for every joint"):
        ck.read_measurements(path)


@pytest.mark.parametrize("delimiter", [";", "\t"])
def test_another_delimiter_is_told(tmp_path: Path, delimiter: str) -> None:
    path = tmp_path / "semi.csv"
    path.write_text(delimiter.join(["waist", "shoulder", "elbow", "wrist", "x", "y", "z"]) + "\n")
    with pytest.raises(ck.InvalidArgumentError, match=r"x, y, z \(comma-separated\)"):
        ck.read_measurements(path)


def test_zero_configurations_name_q(tmp_path: Path) -> None:
    """The fuzz found zero rows of q refused as a positions mismatch (q not named)."""
    case = scenario()
    for call in (
        lambda: ck.Measurements(np.zeros((0, 4)), case.measured, ck.CucumberArm().joint_names),
        lambda: ck.write_measurements(
            tmp_path / "m.csv", np.zeros((0, 4)), case.measured, ck.CucumberArm().joint_names
        ),
    ):
        with pytest.raises(ck.ShapeError, match=r"^q: .*N >= 1"):
            call()
    assert not (tmp_path / "m.csv").exists()


def _write(tmp_path: Path, header: str, row: str = "10,20,-30,10,0.7,0.2,0.67") -> Path:
    path = tmp_path / "units.csv"
    path.write_text(f"{header}\n{row}\n")
    return path


@pytest.mark.parametrize(
    "header",
    [
        "waist,shoulder,elbow,wrist,x [m],y [m],z [m]",
        "waist,shoulder,elbow,wrist,x (m),y (m),z (m)",
        "waist,shoulder,elbow,wrist,x_m,y_m,z_m",
        "waist,shoulder,elbow,wrist,X [M],Y [M],Z [M]",
        "waist,shoulder,elbow,wrist,x [metres],y [meters],z [m]",
    ],
)
def test_a_bracketed_metre_in_the_header_is_read_as_metres(tmp_path: Path, header: str) -> None:
    # was: 'x [m]' read as millimetres anyway (0.7 mm), as docs/calibration.md promised not
    data = ck.read_measurements(_write(tmp_path, header))
    np.testing.assert_allclose(data.positions[0], [0.7, 0.2, 0.67])
    assert data.joint_names == ("waist", "shoulder", "elbow", "wrist")


def test_header_angle_units_are_read(tmp_path: Path) -> None:
    header = "waist [rad],shoulder [rad],elbow [deg],wrist (degrees),x [mm],y [mm],z [mm]"
    data = ck.read_measurements(_write(tmp_path, header, "0.1,0.2,-30,10,700,200,670"))
    np.testing.assert_allclose(data.q[0], [0.1, 0.2, np.radians(-30), np.radians(10)])
    np.testing.assert_allclose(data.positions[0], [0.7, 0.2, 0.67])
    assert data.joint_names == ("waist", "shoulder", "elbow", "wrist")  # the unit is not a name


def test_the_header_unit_wins_over_the_default_argument(tmp_path: Path) -> None:
    # The arguments give the unit of the columns that state none.
    path = _write(tmp_path, "j1 [deg],j2,j3,j4,x [m],y,z", "10,0.2,-0.3,0.1,0.7,200,670")
    data = ck.read_measurements(path, angle_unit="rad", length_unit="mm")
    np.testing.assert_allclose(data.q[0], [np.radians(10), 0.2, -0.3, 0.1])
    np.testing.assert_allclose(data.positions[0], [0.7, 0.2, 0.67])


@pytest.mark.parametrize(
    ("header", "unit"),
    [
        ("waist,shoulder,elbow,wrist,x [in],y [in],z [in]", "'in'"),
        ("waist [grad],shoulder,elbow,wrist,x,y,z", "'grad'"),
        ("waist [mm],shoulder,elbow,wrist,x,y,z", "'mm'"),  # a length on an angle column
    ],
)
def test_an_unknown_header_unit_is_refused(tmp_path: Path, header: str, unit: str) -> None:
    with pytest.raises(
        ck.InvalidArgumentError, match=r"^path: expected a (angle|length) unit"
    ) as e:
        ck.read_measurements(_write(tmp_path, header))
    assert unit in str(e.value)


def test_a_hostile_header_cell_is_read_in_linear_time(tmp_path: Path) -> None:
    # A first version of the unit parser was a regex that backtracked quadratically:
    # a 130 000-character cell of ' [' took minutes. Run in a child with a timeout.
    import subprocess

    path = tmp_path / "hostile.csv"
    cell = "a" + " [" * 65_000 + "b"
    path.write_text(f"{cell},j2,j3,j4,x,y,z\n1,2,-3,4,700,200,670\n")
    code = (
        "import cukekin as ck, sys\n"
        f"data = ck.read_measurements({str(path)!r})\n"
        "sys.exit(0 if data.joint_names[1] == 'j2' else 1)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], timeout=60, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-2000:]
