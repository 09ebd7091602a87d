"""A calibration as JSON: round trips of both kinds of arm, and bad files."""

from __future__ import annotations

import json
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
        again.compensate([1.0, 1.0, 1.0], frame="base").status,
        result.compensate([1.0, 1.0, 1.0], frame="base").status,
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


def _edited(tmp_path: Path, edit: object) -> Path:
    path = tmp_path / "c.json"
    fitted().save(path)
    document = json.loads(path.read_text())
    edit(document)  # type: ignore[operator]
    path.write_text(json.dumps(document))
    return path


@pytest.mark.parametrize(
    ("key", "value", "named"),
    [
        ("compliant", "false", "compliant"),  # was: bool("false") -> True, loaded as compliant
        ("rank", "5", "rank"),  # was: int("5") accepted
        ("rank", 5.7, "rank"),  # was: truncated to 5
        ("iterations", 1e400, "iterations"),  # was: OverflowError leaked (inf to int)
    ],
)
def test_wrongly_typed_fields_are_refused(
    tmp_path: Path, key: str, value: object, named: str
) -> None:
    path = _edited(tmp_path, lambda d: d.__setitem__(key, value))
    with pytest.raises(ck.InvalidArgumentError, match=f"^path: .*\\({named}: expected"):
        ck.Calibration.load(path)


def test_a_bad_nominal_kind_or_link_count_is_refused(tmp_path: Path) -> None:
    # was: any kind read as a plain D-H arm; 3 links of a "cucumber" arm leaked IndexError
    path = _edited(tmp_path, lambda d: d["nominal"].__setitem__("kind", "bogus"))
    with pytest.raises(ck.InvalidArgumentError, match=r"nominal.kind: expected 'cucumber' or"):
        ck.Calibration.load(path)
    path = _edited(tmp_path, lambda d: d["nominal"]["table"]["links"].pop())
    with pytest.raises(ck.InvalidArgumentError, match=r"nominal.table: expected the 4 links"):
        ck.Calibration.load(path)


def test_deeply_nested_json_is_our_error(tmp_path: Path) -> None:
    # was: RecursionError leaked
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: expected a readable calibration"):
        ck.Calibration.load(path)
