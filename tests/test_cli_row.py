"""``cukekin row``: the plan from a fruit CSV, a scene and a rail, printed and written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.app.cli import main

pytest.importorskip("scipy")
Capture = pytest.CaptureFixture[str]


def _files(
    tmp_path: Path, fruit: int = 10, unit: str = "mm"
) -> tuple[Path, Path, list[str], ck.Rail]:
    row, rail = ck.rail_row(fruit, seed=5)
    scene = tmp_path / "row.json"
    row.scene.save(scene)
    csv = tmp_path / "fruit.csv"
    scale = 1000.0 if unit == "mm" else 1.0
    lines = [f"name,x [{unit}],y [{unit}],z [{unit}]  # the vision system's fruit"]
    lines += [
        f"{n},{float(x * scale)!r},{float(y * scale)!r},{float(z * scale)!r}"
        for n, (x, y, z) in zip(row.fruit_names, row.fruit_centers, strict=True)
    ]
    csv.write_text("\n".join(lines) + "\n")
    ends = rail.points * 1000.0
    return csv, scene, [str(v) for v in ends.reshape(-1)], rail


def test_row_prints_the_plan_and_writes_it(tmp_path: Path, capsys: Capture) -> None:
    csv, scene, rail_mm, rail = _files(tmp_path)
    output = tmp_path / "plan.json"
    code = main(
        ["row", str(csv), "--scene", str(scene), "--rail", *rail_mm, "--output", str(output)]
    )
    out, err = capsys.readouterr()
    assert code == 0, err
    assert out.splitlines()[1] == "stop,s [mm],fruit,cycle [s],order"
    assert "fruit/h" in out.splitlines()[0] and f"plan written to {output}" in out
    plan = ck.RowPlan.load(output, ck.CucumberArm())
    assert plan.harvested == 10 and not plan.unreachable
    np.testing.assert_allclose(plan.rail.points, rail.points)
    # The API plans the same row the same way.
    row, _ = ck.rail_row(10, seed=5)
    api = ck.plan_row(
        ck.CucumberArm(), rail, row.fruit_centers, scene=row.scene, names=row.fruit_names
    )
    assert [sorted(s.fruit) for s in api.stops] == [sorted(s.fruit) for s in plan.stops]
    assert api.total_time == pytest.approx(plan.total_time, rel=1e-9)  # a tour either way round


def test_si_and_json(tmp_path: Path, capsys: Capture) -> None:
    csv, scene, rail_mm, _ = _files(tmp_path, 6, unit="m")
    rail_m = [str(float(v) / 1000.0) for v in rail_mm]
    output = tmp_path / "plan.json"
    code = main(
        [
            "row",
            str(csv),
            "--scene",
            str(scene),
            "--rail",
            *rail_m,
            "--si",
            "--json",
            "-o",
            str(output),
            "--objective",
            "stops",
        ]
    )
    out, _ = capsys.readouterr()
    document = json.loads(out)
    assert code == 0 and document["status"] == "OK" and document["units"]["s"] == "m"
    assert sum(len(s["fruit"]) for s in document["stops"]) == 6


def test_unreachable_fruit_exit_1_with_their_reasons(tmp_path: Path, capsys: Capture) -> None:
    csv, scene, rail_mm, _ = _files(tmp_path, 6)
    with open(csv, "a") as handle:
        handle.write("fruit0_0,9000,0,500\n")  # the name is known, the place far from the rail
    code = main(
        ["row", str(csv), "--scene", str(scene), "--rail", *rail_mm, "-o", str(tmp_path / "p.json")]
    )
    out, _ = capsys.readouterr()
    assert code == 1 and "unreachable: fruit 6 (fruit0_0): out of reach" in out


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("x,y,z\n", "empty row"),
        ("", "empty row"),
        ("a,b,c\n1,2,3\n", "header"),
        ("x,y,z\n700,0\n", "3 fields"),
        ("x,y,z\n700,0,nan\n", "decimal"),
        ("x,y,z,dx\n700,0,500,1\n", "dx, dy and dz"),
    ],
)
def test_bad_fruit_files(tmp_path: Path, capsys: Capture, content: str, message: str) -> None:
    csv = tmp_path / "fruit.csv"
    csv.write_text(content)
    code = main(["row", str(csv), "--rail", "0", "0", "0", "0", "1000", "0"])
    _, err = capsys.readouterr()
    assert code == 2 and message in err


def test_bad_rails_and_files(tmp_path: Path, capsys: Capture) -> None:
    csv = tmp_path / "fruit.csv"
    csv.write_text("x,y,z\n700,200,670\n")
    assert main(["row", str(csv), "--rail", "0", "0", "0", "0", "1000"]) == 2
    assert "two or more points" in capsys.readouterr().err
    assert main(["row", str(csv), "--rail", "0", "0", "0", "0", "0", "1000"]) == 2  # vertical
    assert "vertical" in capsys.readouterr().err
    assert main(["row", str(tmp_path / "none.csv"), "--rail", "0", "0", "0", "0", "1", "0"]) == 2
    named = tmp_path / "named.csv"
    named.write_text("name,x,y,z\nf,700,200,670\n")
    assert main(["row", str(named), "--rail", "0", "-1000", "0", "0", "1000", "0"]) == 2
    assert "no --scene" in capsys.readouterr().err
    out = tmp_path / "plan.json"
    assert (
        main(["row", str(csv), "--rail", "0", "-1000", "0", "0", "1000", "0", "-o", str(out)]) == 0
    )
    assert out.exists()


def test_check_plans_and_checks_every_stop(tmp_path: Path, capsys: Capture) -> None:
    csv, scene, rail_mm, _ = _files(tmp_path, 6)
    out = tmp_path / "p.json"
    code = main(
        ["row", str(csv), "--scene", str(scene), "--rail", *rail_mm, "-o", str(out), "--check"]
    )
    assert code == 0 and "checked: every stop's cycle is free" in capsys.readouterr().out
    csv2 = tmp_path / "plain.csv"
    csv2.write_text("x,y,z\n700,200,670\n")
    assert (
        main(
            [
                "row",
                str(csv2),
                "--rail",
                "0",
                "-1000",
                "0",
                "0",
                "1000",
                "0",
                "--check",
                "-o",
                str(out),
            ]
        )
        == 2
    )
    assert "--check needs a --scene" in capsys.readouterr().err


def test_check_without_scene_is_refused_before_planning(
    tmp_path: Path, capsys: Capture, monkeypatch: pytest.MonkeyPatch
) -> None:
    from cukekin.app import _row

    def no_planning(*args: object, **kwargs: object) -> None:
        raise AssertionError("planned before the options were checked")

    monkeypatch.setattr(_row, "plan_row", no_planning)
    csv = tmp_path / "plain.csv"
    csv.write_text("x,y,z\n700,200,670\n")
    rail = ["0", "-1000", "0", "0", "1000", "0"]
    assert main(["row", str(csv), "--rail", *rail, "--check", "-o", str(tmp_path / "o")]) == 2
    assert "--check needs a --scene" in capsys.readouterr().err
