"""``cukekin calibrate``: fit the arm to measured tool positions and write the calibrated URDF."""

from __future__ import annotations

import argparse
import math
import os
import stat
import sys
from pathlib import Path

from .. import (
    Calibration,
    CalibrationParameter,
    InvalidArgumentError,
    calibrate,
    read_measurements,
)
from ._common import dump, make_arm
from ._units import CliError, Units

__all__ = ["cmd_calibrate", "default_urdf_path"]


def default_urdf_path(csv: str, output: str | None = None) -> Path:
    """``measurements.csv`` -> ``OUTPUT/measurements_calibrated.urdf`` (the working folder).

    Never beside the measurements by default: they often sit in a source tree or
    a read-only share.
    """
    return Path("." if output is None else output) / f"{Path(csv).stem}_calibrated.urdf"


def _scale(parameter: CalibrationParameter, units: Units) -> tuple[float, str]:
    """Factor and unit name of a parameter in the active units."""
    unit = parameter.unit
    if unit == "m":
        return units.metre, units.length
    if unit == "rad":
        return units.radian, units.angle
    return units.radian, f"{units.angle}/(N m)"


def _decimals(unit: str) -> int:
    """Decimals that show a standard error: 4 in mm and deg, 7 in m and rad (0.1 um)."""
    places = 4 if unit.split("/")[0] in ("mm", "deg") else 7
    return places + 2 if unit.endswith("/(N m)") else places


def _table(calibration: Calibration, units: Units) -> list[str]:
    lines = [
        f"{'parameter':<10} {'nominal':>12} {'calibrated':>12} {'change':>10} "
        f"{'std error':>10}  unit"
    ]
    for p in calibration.parameters:
        if not p.identified:
            continue
        factor, unit = _scale(p, units)
        k = _decimals(unit)
        lines.append(
            f"{p.name:<10} {p.nominal * factor:12.{k}f} {p.value * factor:12.{k}f} "
            f"{p.change * factor:+10.{k}f} {p.standard_error * factor:10.{k}f}  {unit}"
        )
    return lines


def _special(path: Path) -> bool:
    """Whether ``path`` exists and is no regular file (a FIFO, socket, device or folder)."""
    try:
        return not stat.S_ISREG(os.stat(path).st_mode)
    except OSError:  # missing (it will be created) or unreadable (the write says why)
        return False


def _same_file(one: Path, other: Path) -> bool:
    try:
        return one.resolve() == other.resolve()
    except (OSError, RuntimeError):  # a symlink loop: not the measurements file
        return False


def cmd_calibrate(args: argparse.Namespace, units: Units) -> int:
    """Read the CSV, calibrate, print the table and RMS, write the URDF (and the JSON)."""
    for option, value in (("--urdf", args.urdf), ("--save", args.save)):
        if value and _same_file(Path(value), Path(args.measurements)):
            raise CliError(f"{option}: {value} is the measurements file; give another path")
    if args.output is not None and not Path(args.output).is_dir():
        raise CliError(f"--output: expected an existing folder, got {args.output!r}")
    arm = make_arm(args, units)
    # A unit the CSV's header states is read; the active units are those of the other columns.
    data = read_measurements(args.measurements, angle_unit=units.angle, length_unit=units.length)
    if len(data.joint_names) != arm.n:
        raise CliError(
            f"{args.measurements}: expected {arm.n} joint columns "
            f"({', '.join(arm.joint_names)}) before x, y, z, got {len(data.joint_names)}"
        )
    result = calibrate(arm, data.q, data.positions, compliance=args.compliance)
    urdf = Path(args.urdf) if args.urdf else default_urdf_path(args.measurements, args.output)
    if _special(urdf):  # a FIFO with no reader would block the write for ever
        option = "--urdf" if args.urdf else "--output"
        raise CliError(
            f"{option}: cannot write {urdf}: not a regular file (a folder, pipe, socket or device)"
        )
    try:
        urdf.write_text(result.arm.urdf)
    except OSError as error:
        option = "--urdf" if args.urdf else "--output"  # the default folder: the current one
        raise CliError(f"{option}: cannot write {urdf}: {error.strerror}") from None
    if args.save:
        try:
            result.save(args.save)
        except InvalidArgumentError as error:
            raise CliError(f"--save: expected a writable file, got {error.got}") from None
    before, after = result.rms_nominal * units.metre, result.rms * units.metre
    if args.json:
        rows = []
        for p in result.parameters:
            factor, unit = _scale(p, units)
            rows.append(
                {
                    "name": p.name,
                    "unit": unit,
                    "nominal": p.nominal * factor,
                    "value": p.value * factor,
                    "standard_error": p.standard_error * factor,
                    "identified": p.identified,
                }
            )
        dump(
            {
                "measurements": int(result.q.shape[0]),
                "parameters": rows,
                "fixed": list(result.fixed),
                "condition": result.condition if math.isfinite(result.condition) else None,
                "rms_before": before,
                "rms_after": after,
                "urdf": str(urdf),
                "units": {"rms": units.length},
            }
        )
        return 0
    out = sys.stdout
    identified = len(result.identified)
    out.write(
        f"{result.q.shape[0]} measurements; {identified} of {len(result.parameters)} "
        f"parameters identified (condition {result.condition:.3g})"
        f"{', joint compliance included' if args.compliance else ''}\n"
    )
    out.write("\n".join(_table(result, units)) + "\n")
    out.write(f"fixed (not identifiable from these data): {', '.join(result.fixed)}\n")
    k = _decimals(units.length)
    out.write(f"RMS before: {before:.{k}f} {units.length}   after: {after:.{k}f} {units.length}\n")
    out.write(f"wrote {urdf} (the calibrated geometry; the instrument frame")
    out.write(
        " and compliances are in --save's JSON)\n"
        if not args.save
        else f" and compliances are in {args.save})\n"
    )
    return 0
