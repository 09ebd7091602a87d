"""D-H tables saved to and loaded from JSON: round trips and refusals naming the field."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck

LINK = st.builds(
    lambda a, alpha, d, theta, lo, width: ck.DHLink(
        a=a, alpha=alpha, d=d, theta=theta, lower=lo, upper=min(lo + width, math.pi)
    ),
    st.floats(-2.0, 2.0),
    st.floats(-math.pi, math.pi),
    st.floats(-2.0, 2.0),
    st.floats(-math.pi, math.pi),
    st.floats(-math.pi, 3.0),
    st.floats(0.01, 6.0),
)


@settings(max_examples=30, deadline=None)
@given(st.lists(LINK, min_size=1, max_size=7), st.sampled_from(["standard", "modified"]))
def test_save_then_load_gives_the_same_table(links: list[ck.DHLink], convention: str) -> None:
    base = np.array(
        [[0.0, -1.0, 0.0, 0.1], [1.0, 0.0, 0.0, 0.2], [0.0, 0.0, 1.0, 0.3], [0, 0, 0, 1]]
    )
    table = ck.DHTable(links, convention=convention, base=base)  # type: ignore[arg-type]
    data = ck.model._dh_json.dh_table_to_dict(table)
    loaded = ck.model._dh_json.dh_table_from_dict(json.loads(json.dumps(data)))
    assert loaded.links == table.links and loaded.convention == table.convention
    np.testing.assert_array_equal(loaded.transform_dh0_to_base, table.transform_dh0_to_base)
    np.testing.assert_array_equal(loaded.transform_tool_to_dhn, table.transform_tool_to_dhn)


def test_the_file_round_trip_and_an_arm_from_it(tmp_path: Path) -> None:
    arm = ck.CucumberArm()
    path = ck.save_dh_table(arm.dh, tmp_path / "arm.json")
    assert json.loads(path.read_text())["units"] == "SI"
    again = ck.Arm.from_dh_json(path)
    q = np.array([0.2, 0.4, -0.3, -0.1])
    np.testing.assert_array_equal(again.fk(q), ck.Arm(arm.dh).fk(q))
    assert again.joint_names == arm.joint_names


def _file(tmp_path: Path, data: object) -> Path:
    path = tmp_path / "t.json"
    path.write_text(json.dumps(data))
    return path


def test_bad_files_are_refused_naming_the_field(tmp_path: Path) -> None:
    good = ck.model._dh_json.dh_table_to_dict(ck.CucumberArm().dh)
    bad_alpha = json.loads(json.dumps(good))
    bad_alpha["links"][0]["alpha"] = 90.0
    with pytest.raises(ck.InvalidArgumentError, match=r"^links\[0\]\.alpha: .*degrees") as info:
        ck.load_dh_table(_file(tmp_path, bad_alpha))
    assert info.value.argument == "links[0].alpha"
    mm = dict(good, units="mm")
    with pytest.raises(ck.InvalidArgumentError, match=r"^units:"):
        ck.load_dh_table(_file(tmp_path, mm))
    unknown = json.loads(json.dumps(good))
    unknown["links"][1]["length"] = 1.0
    with pytest.raises(ck.InvalidArgumentError, match=r"^links\[1\]: .*'length'"):
        ck.load_dh_table(_file(tmp_path, unknown))
    with pytest.raises(ck.InvalidArgumentError, match=r"^dh:"):
        ck.load_dh_table(_file(tmp_path, [1, 2]))
    no_links = {k: v for k, v in good.items() if k != "links"}
    with pytest.raises(ck.InvalidArgumentError, match=r"'links'"):
        ck.load_dh_table(_file(tmp_path, no_links))
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: expected a JSON file"):
        ck.load_dh_table(tmp_path / "x.json")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: expected a readable"):
        ck.load_dh_table(tmp_path / "missing.json")
    with pytest.raises(ck.InvalidArgumentError, match=r"^table:"):
        ck.save_dh_table("table", tmp_path / "y.json")  # type: ignore[arg-type]
