"""Every reader of a user's file goes through the one capped reader (issue 34, item 7).

Before: ``read_measurements`` (and so ``cukekin calibrate``) read ``/dev/zero`` to
3.4 GB then raised a bare ``MemoryError``, and waited forever on a FIFO; the SRDF
reader read an 8 GB sparse file whole; ``Trajectory.load`` of a ``.csv`` FIFO
blocked. A hang is tested in a child process with a timeout.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest

import cukekin as ck
from cukekin._validate import read_bytes_capped
from cukekin.calibration._csv import MAX_MEASUREMENT_BYTES
from cukekin.collision._srdf import MAX_SRDF_BYTES, disabled_pairs

needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
needs_zero = pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")

# Each reader as the child process calls it, on the file at PATH.
READERS = {
    "read_measurements": "ck.read_measurements(PATH)",
    "cli calibrate": "sys.exit(main(['calibrate', PATH]))",
    "srdf": "ck.CollisionChecker(ck.CucumberArm(), ck.Scene(), srdf=PATH)",
    "trajectory csv": "ck.Trajectory.load(PATH)",
}


def _child(call: str, path: Path) -> subprocess.CompletedProcess[str]:
    code = (
        "import sys\n"
        "import cukekin as ck\n"
        "from cukekin.app.cli import main\n"
        f"PATH = {str(path)!r}\n"
        "try:\n"
        f"    {call}\n"
        "except ck.InvalidArgumentError as error:\n"
        "    print(error)\n"
        "    sys.exit(0)\n"
        "sys.exit(5)  # read without an error\n"
    )
    return subprocess.run(
        [sys.executable, "-c", code], timeout=60, capture_output=True, text=True, check=False
    )


@needs_fifo
@pytest.mark.parametrize("reader", sorted(READERS))
def test_a_fifo_is_refused_at_once(tmp_path: Path, reader: str) -> None:
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    run = _child(READERS[reader], fifo)  # was: blocked until the 60 s timeout
    assert run.returncode in (0, 2), (run.returncode, run.stdout, run.stderr)
    assert "not a pipe" in run.stdout + run.stderr


@needs_zero
def test_dev_zero_costs_no_more_than_the_cap(tmp_path: Path) -> None:
    # was: 3.4 GB of zeros, then a raw MemoryError
    link = tmp_path / "zero.csv"
    link.symlink_to("/dev/zero")
    tracemalloc.start()
    try:
        with pytest.raises(ck.InvalidArgumentError, match="MAX_MEASUREMENT_BYTES") as info:
            ck.read_measurements(link)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert info.value.argument == "path"
    assert peak < 3 * MAX_MEASUREMENT_BYTES


def _sparse(path: Path, size: int) -> Path:
    with path.open("wb") as stream:
        stream.truncate(size)  # no disk blocks: a hole
    return path


def test_a_huge_sparse_csv_is_refused_by_the_cap(tmp_path: Path) -> None:
    path = _sparse(tmp_path / "huge.csv", 8 * 1024**3)
    with pytest.raises(ck.InvalidArgumentError, match="MAX_MEASUREMENT_BYTES"):
        ck.read_measurements(path)


def test_a_huge_sparse_srdf_is_refused_by_the_cap(tmp_path: Path) -> None:
    # was: the 8 GB file was read whole
    path = _sparse(tmp_path / "huge.srdf", 8 * 1024**3)
    with pytest.raises(ck.InvalidArgumentError, match="MAX_SRDF_BYTES") as info:
        disabled_pairs(path)
    assert info.value.argument == "srdf"
    assert MAX_SRDF_BYTES < 8 * 1024**3


def test_a_file_just_under_the_cap_reads(tmp_path: Path) -> None:
    path = tmp_path / "small.bin"
    path.write_bytes(b"x" * 100)
    assert read_bytes_capped(path, "p", "a file", cap=100, cap_name="CAP") == b"x" * 100
    with pytest.raises(ck.InvalidArgumentError, match="at most CAP = 99 bytes"):
        read_bytes_capped(path, "p", "a file", cap=99, cap_name="CAP")


def test_cli_calibrate_on_dev_zero_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from cukekin.app.cli import main

    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    link = tmp_path / "zero.csv"
    link.symlink_to("/dev/zero")
    code = main(["calibrate", str(link), "--urdf", str(tmp_path / "out.urdf")])
    _, err = capsys.readouterr()
    assert code == 2 and err.startswith("cukekin calibrate: error: path: ")
    assert "MAX_MEASUREMENT_BYTES" in err and "Traceback" not in err


# The writers of the calibration files: into a FIFO with no reader, a write blocked for ever.
WRITERS = {
    "Calibration.save": (
        "from tests.calibration_cases import fitted\nfitted(compliance=False).save(PATH)"
    ),
    "write_measurements": (
        "ck.write_measurements(PATH, [[0.1, 0.2, -0.3, 0.1]], [[0.7, 0.2, 0.67]], "
        "('waist', 'shoulder', 'elbow', 'wrist'))"
    ),
    "cli calibrate --urdf": (
        "sys.exit(main(['calibrate', 'docs/data/measurements.csv', '--urdf', PATH]))"
    ),
}


@needs_fifo
@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_a_fifo_is_not_written_into(tmp_path: Path, writer: str) -> None:
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    body = "\n".join(f"    {line}" for line in WRITERS[writer].splitlines())
    code = (
        "import sys\n"
        "import cukekin as ck\n"
        "from cukekin.app.cli import main\n"
        f"PATH = {str(fifo)!r}\n"
        "try:\n"
        f"{body}\n"
        "except ck.InvalidArgumentError as error:\n"
        "    print(error)\n"
        "    sys.exit(0)\n"
        "sys.exit(5)\n"
    )
    root = Path(__file__).resolve().parents[1]
    run = subprocess.run(
        [sys.executable, "-c", code], timeout=120, capture_output=True, text=True, cwd=root
    )
    assert run.returncode in (0, 2), (run.returncode, run.stdout, run.stderr[-2000:])
    assert "not a regular file" in run.stdout + run.stderr or "not a pipe" in run.stdout


def test_a_save_replaces_the_file_whole(tmp_path: Path) -> None:
    path = tmp_path / "m.csv"
    path.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(path)
    ck.write_measurements(link, [[0.1, 0.2, -0.3, 0.1]], [[0.7, 0.2, 0.67]], ("a", "b", "c", "d"))
    assert path.read_text() == "old"  # the symlink is replaced, its target left alone
    assert not link.is_symlink() and ck.read_measurements(link).joint_names == ("a", "b", "c", "d")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.csv", "m.csv"]  # no temporary left


def test_a_saved_file_gets_the_mode_a_plain_write_gives(tmp_path: Path) -> None:
    # mkstemp's temporary is 0600: the saved file must not become private
    fresh = tmp_path / "fresh.csv"
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    ck.write_measurements(fresh, [[0.1, 0.2, -0.3, 0.1]], [[0.7, 0.2, 0.67]], ("a", "b", "c", "d"))
    assert fresh.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777
    os.chmod(fresh, 0o640)
    ck.write_measurements(fresh, [[0.1, 0.2, -0.3, 0.1]], [[0.7, 0.2, 0.67]], ("a", "b", "c", "d"))
    assert fresh.stat().st_mode & 0o777 == 0o640  # an existing file keeps its mode
