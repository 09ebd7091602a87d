"""cukekin.read_fruit: a row's fruit from a CSV, its units, hostile files."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck


def test_columns_in_any_order_with_units_names_and_directions(tmp_path: Path) -> None:
    path = tmp_path / "fruit.csv"
    path.write_text(
        "\ufeffname, z [m], x, y, dx, dy, dz   # a spreadsheet's export\n"
        "\n"
        "f1, 0.67, 700, 200, 1, 0, 0\n"
        "f2, 0.5, 650, -100, 2, 0, 0.1\n"
    )
    got = ck.read_fruit(path)
    np.testing.assert_allclose(got.positions, [[0.7, 0.2, 0.67], [0.65, -0.1, 0.5]])
    assert got.names == ("f1", "f2")
    assert got.directions is not None and got.directions.shape == (2, 3)
    si = ck.read_fruit(path, unit="m")  # the bracketed unit wins over the default
    np.testing.assert_allclose(si.positions[:, 2], [0.67, 0.5])
    np.testing.assert_allclose(si.positions[:, 0], [700.0, 650.0])


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ("", "empty row"),
        ("x,y,z\n# none\n", "empty row"),
        ("x,y\n1,2\n", "x, y and z"),
        ("x,x,y,z\n1,1,2,3\n", "x, y and z"),
        ("x [km],y,z\n1,2,3\n", "header"),
        ("x,y,z\n1,2\n", "3 fields"),
        ("x,y,z\n1,2,inf\n", "decimal"),
        ("x,y,z\n1,2,1e999\n", "finite"),
        ("x,y,z\n1,2,٣\n", "decimal"),
        ("x,y,z,dx,dy\n1,2,3,4,5\n", "together"),
    ],
)
def test_bad_files(tmp_path: Path, content: str, match: str) -> None:
    path = tmp_path / "fruit.csv"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(ck.InvalidArgumentError, match=match) as info:
        ck.read_fruit(path)
    assert info.value.argument == "path"


def test_hostile_paths(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(ck.InvalidArgumentError, match="pipe"):
        ck.read_fruit(fifo)
    big = tmp_path / "big.csv"
    with open(big, "wb") as handle:
        handle.truncate(ck.MAX_FRUIT_BYTES + 1)
    with pytest.raises(ck.InvalidArgumentError, match="MAX_FRUIT_BYTES"):
        ck.read_fruit(big)
    with pytest.raises(ck.InvalidArgumentError):
        ck.read_fruit(tmp_path)
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.read_fruit(tmp_path / "f.csv", unit="km")  # type: ignore[arg-type]
    assert info.value.argument == "unit"
