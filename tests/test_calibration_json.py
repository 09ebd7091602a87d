"""A calibration as JSON: round trips of both kinds of arm, and bad files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cukekin as ck

from .calibration_cases import fitted, scenario


def test_json_round_trip(tmp_path: Path) -> None:
    result = fitted()
    path = tmp_path / "calibration.json"
    result.save(path)
    again = ck.Calibration.load(path)
    assert isinstance(again.nominal, ck.CucumberArm)
    assert again.parameters == result.parameters
    assert again.rms == result.rms and again.fixed == result.fixed
    q = scenario().q_held
    np.testing.assert_array_equal(again.predict(q), result.predict(q))
    np.testing.assert_array_equal(
        again.compensate([1.0, 1.0, 1.0]).status, result.compensate([1.0, 1.0, 1.0]).status
    )


def test_json_round_trip_of_a_plain_dh_arm(tmp_path: Path) -> None:
    case = scenario()
    result = ck.calibrate(ck.Arm(case.arm.dh), case.q, case.measured, compliance=True)
    result.save(tmp_path / "c.json")
    again = ck.Calibration.load(tmp_path / "c.json")
    assert type(again.nominal) is ck.Arm and again.compliant
    np.testing.assert_array_equal(again.predict(case.q_held), result.predict(case.q_held))


def test_bad_json_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "x.json"
    path.write_text("{}")
    with pytest.raises(ck.InvalidArgumentError, match="path: expected a JSON file of format"):
        ck.Calibration.load(path)
    path.write_text('{"format": "cukekin.calibration"}')
    with pytest.raises(ck.InvalidArgumentError, match="path: expected a complete calibration"):
        ck.Calibration.load(path)
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Calibration.load(tmp_path / "missing.json")
