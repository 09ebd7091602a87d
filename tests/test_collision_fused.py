"""The checker's edge entry (``first_not_free``) and its fused kernel (collision/fused.hpp).

The fused kernel (FK and the sphere tests of 8 configurations at once) proves rows free
or leaves them to the exact path, so every answer of ``free``, ``free_one`` and
``first_not_free`` equals coal on every pair (``PRUNE_NONE``), the path without the kernel
(``PRUNE_UNFUSED``) and the first row coal finds not free, whatever the margins, the
per-row extra margins, the rows' count (block tails), non-finite rows and the SIMD path.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin import _core
from cukekin._core.col import (
    FUSED_FREE,
    FUSED_HIT,
    FUSED_LANES,
    FUSED_OPEN,
    PRUNE_CAPSULES,
    PRUNE_FUSED,
    PRUNE_NONE,
    PRUNE_SPHERES,
    PRUNE_UNFUSED,
)
from tests.panda_scene import shared_panda_checker, shared_row_checker
from tests.robots import PANDA_URDF, robot_file
from tests.sigint import interrupt_script

CONFIGS = 10_000


_panda, _cucumber = shared_panda_checker, shared_row_checker


def _checker(scene: str) -> ck.CollisionChecker:
    return _panda() if scene == "panda" else _cucumber()


def _configs(checker: ck.CollisionChecker, count: int, seed: int = 0) -> np.ndarray:
    arm = checker.arm
    return np.random.default_rng(seed).uniform(arm.lower, arm.upper, (count, arm.n))


def _none(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    return checker._free(q, margin, PRUNE_NONE)


def _first(answers: np.ndarray) -> int:
    """The index of the first False in ``answers`` (its length when there is none)."""
    bad = np.flatnonzero(~answers)
    return int(bad[0]) if len(bad) else len(answers)


def _empty() -> np.ndarray:
    return np.zeros(0)


def _verdicts(
    checker: ck.CollisionChecker, q: np.ndarray, margin: float, self: bool = True
) -> np.ndarray:
    """The fused kernel's verdict of each row of ``q`` (FUSED_FREE, FUSED_OPEN, FUSED_HIT)."""
    out = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q), margin, self, out)
    return out


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_first_not_free_of_single_rows_equals_coal(scene: str) -> None:
    checker = _checker(scene)
    q = _configs(checker, CONFIGS, seed=11)
    expected = _none(checker, q, checker.margin)
    core = checker._core
    got = np.array(
        [
            core.first_not_free(row[None], checker.margin, checker.self_collision, _empty()) == 1
            for row in q
        ]
    )
    assert np.array_equal(got, expected)
    assert 0.05 < expected.mean() < 0.98


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
@pytest.mark.parametrize("margin", [0.0, 0.02])
def test_first_not_free_along_edges_is_the_first_row_coal_finds_not_free(
    scene: str, margin: float
) -> None:
    checker = _checker(scene)
    rng = np.random.default_rng(12)
    ends = _configs(checker, 2 * 150, seed=13).reshape(150, 2, -1)
    core = checker._core
    for a, b in ends:
        n = int(rng.integers(1, 40))
        t = np.linspace(0.0, 1.0, n)[:, None]
        q = np.ascontiguousarray(a + t * (b - a))
        expected = _first(_none(checker, q, margin))
        assert core.first_not_free(q, margin, checker.self_collision, _empty()) == expected


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_first_not_free_with_extra_margins_equals_free_extra(scene: str) -> None:
    checker = _checker(scene)
    q = _configs(checker, 3000, seed=14)
    width = len(checker.shapes) + len(checker.self_pairs)
    extra = np.random.default_rng(15).uniform(0.0, 0.04, (len(q), width))
    expected = checker._free_extra(q, extra)
    core = checker._core
    for lo in range(0, len(q), 25):
        block = slice(lo, lo + 25)
        got = core.first_not_free(q[block], checker.margin, checker.self_collision, extra[block])
        assert got == _first(expected[block])
    # One extra margin everywhere: coal on every pair at the larger margin decides.
    grown = _none(checker, q[:512], checker.margin + 0.03)
    for lo in range(0, 512, 8):
        rows = q[lo : lo + 8]
        got = core.first_not_free(
            rows, checker.margin, checker.self_collision, np.full((len(rows), width), 0.03)
        )
        assert got == _first(grown[lo : lo + 8])


def test_negative_margins_on_primitives_equal_coal() -> None:
    # A negative margin on primitives is a penetration depth. The balls bound a shape's
    # distance but not its penetration (each ball may need a different way out): before
    # they counted a negative margin as 0, hundreds of these rows were free by the balls
    # and colliding by coal (the test fails on that build).
    scene = ck.Scene()
    scene.add_box((0.5, 0.0, 0.4), (0.6, 0.6, 0.6))
    scene.add_sphere((0.3, -0.4, 0.5), 0.2)
    scene.add_capsule((0.2, 0.5, 0.0), (0.4, 0.5, 0.9), 0.1)
    checker = ck.CollisionChecker(ck.CucumberArm(), scene)
    q = _configs(checker, 4000, seed=21)
    width = len(checker.shapes) + len(checker.self_pairs)
    for margin in (-0.2, -0.05, -0.01, -1e-4):
        coal = _none(checker, q, margin)
        assert 0.05 < coal.mean() < 0.95
        for prune in (PRUNE_SPHERES, PRUNE_UNFUSED, PRUNE_FUSED):
            assert np.array_equal(checker._free(q, margin, prune), coal), (margin, prune)
        core = checker._core
        for lo in range(0, 800, 8):
            rows = q[lo : lo + 8]
            got = core.first_not_free(rows, 0.0, True, np.full((len(rows), width), margin))
            assert got == _first(coal[lo : lo + 8])


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 20), bad=st.integers(0, 19))
def test_first_not_free_stops_at_a_non_finite_row(seed: int, n: int, bad: int) -> None:
    checker = _panda()
    q = _configs(checker, n, seed=seed)
    expected = _first(_none(checker, q, checker.margin)) if n else 0
    core = checker._core
    assert core.first_not_free(q, checker.margin, True, _empty()) == expected
    if n:
        q[bad % n, 0] = np.nan
        got = core.first_not_free(q, checker.margin, True, _empty())
        assert got == min(expected, bad % n)


def test_first_not_free_refuses_bad_sizes() -> None:
    core = _cucumber()._core
    with pytest.raises(ValueError, match="q"):
        core.first_not_free(np.zeros(core.nq + 1), 0.0, True, _empty())
    with pytest.raises(ValueError, match="extra"):
        core.first_not_free(np.zeros((2, core.nq)), 0.0, True, np.zeros(3))
    assert core.first_not_free(np.zeros((0, core.nq)), 0.0, True, _empty()) == 0
    # NaN margins: refused; negative ones where there are meshes (coal cannot take them).
    for checker, bad in ((_cucumber(), np.nan), (_panda(), -1e-3), (_panda(), np.nan)):
        core = checker._core
        q = np.zeros((2, core.nq))
        extra = np.zeros((2, core.arm_count + core.pair_count))
        extra[1, 0] = bad
        with pytest.raises(ValueError, match="extra"):
            core.first_not_free(q, 0.0, True, extra)
        with pytest.raises(ValueError, match="extra"):
            core.free_extra(q, 0.0, True, extra, np.empty(2, np.uint8))
        with pytest.raises(ValueError, match="margin"):
            core.first_not_free(q, bad, True, _empty())
    # On primitives a negative margin is a penetration depth: -1 m leaves pairs out.
    checker = _cucumber()
    q = _configs(checker, 200, seed=42)
    width = len(checker.shapes) + len(checker.self_pairs)
    pairs_only = np.full((len(q), width), -1.0)
    pairs_only[:, len(checker.shapes) :] = 0.0
    expected = checker._free_extra(q, pairs_only)
    got = [
        checker._core.first_not_free(r[None], 0.0, True, e[None]) == 1
        for r, e in zip(q, pairs_only, strict=True)
    ]
    assert np.array_equal(got, expected)


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_the_fused_batch_equals_coal_and_the_unfused_path(scene: str) -> None:
    checker = _checker(scene)
    assert checker._core.fused and FUSED_LANES == 8
    q = _configs(checker, CONFIGS + 3, seed=21)  # a block tail of 3 rows
    fused = checker._free(q, checker.margin, PRUNE_FUSED)  # the kernel on every block
    assert np.array_equal(fused, _none(checker, q, checker.margin))
    assert np.array_equal(fused, checker._free(q, checker.margin, PRUNE_UNFUSED))
    assert np.array_equal(fused, checker._free(q, checker.margin, PRUNE_SPHERES))
    one = np.array([checker._core.free_one(row, checker.margin, True) for row in q[:2000]])
    assert np.array_equal(one, fused[:2000])
    verdicts = _verdicts(checker, q, checker.margin)
    # The balls clear only free rows and prove only colliding ones, and do both.
    assert fused[verdicts == FUSED_FREE].all() and not fused[verdicts == FUSED_HIT].any()
    assert (verdicts == FUSED_FREE).any() and (verdicts == FUSED_HIT).any()


@pytest.mark.parametrize("margin", [0.01, 0.05])
def test_the_fused_batch_with_margins_equals_coal(margin: float) -> None:
    for checker in (_panda(), _cucumber()):
        q = _configs(checker, 1500, seed=22)
        fused = checker._free(q, margin, PRUNE_FUSED)
        assert np.array_equal(fused, _none(checker, q, margin))
        width = len(checker.shapes) + len(checker.self_pairs)
        extra = np.random.default_rng(23).uniform(0.0, 0.03, (len(q), width))
        grown = checker._free_extra(q, extra)
        unfused = np.array(
            [
                checker._core.first_not_free(row[None], 0.0, True, e[None]) == 1
                for row, e in zip(q, extra, strict=True)
            ]
        )
        assert np.array_equal(grown, unfused)


def test_non_finite_rows_of_a_batch_are_not_free() -> None:
    checker = _panda()
    q = _configs(checker, 40, seed=24)
    expected = _none(checker, q, checker.margin)
    for bad in (np.nan, np.inf, -np.inf, 1e300):
        rows = q.copy()
        rows[::5, 2] = bad
        out = np.empty(len(rows), np.uint8)
        checker._core.free(rows, checker.margin, True, out, PRUNE_FUSED)
        want = expected.copy()
        if not np.isfinite(bad):
            want[::5] = False
        else:  # finite: checked, whatever the joints' wrap
            want[::5] = _none(checker, rows[::5], checker.margin)
        assert np.array_equal(out.astype(bool), want)
        assert checker._core.first_not_free(rows, checker.margin, True, _empty()) == _first(want)


PATHS_SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    sys.path.insert(0, sys.argv[2])
    import cukekin as ck
    from tests.panda_scene import panda_checker
    out = {}
    for name, checker in (
        ("panda", panda_checker()),
        ("cucumber", ck.CollisionChecker(
            ck.CucumberArm(), ck.plant_row(plants=7, fruit_per_plant=3, seed=0).scene)),
    ):
        arm = checker.arm
        q = np.random.default_rng(31).uniform(arm.lower, arm.upper, (3001, arm.n))
        out[name] = checker._free(q, checker.margin, 4)  # PRUNE_FUSED
        out[name + "_margin"] = checker._free(q, 0.03, 4)
        for margin in (0.0, 0.003, 0.03):  # the kernel's own verdicts (free, open, hit)
            verdicts = np.empty(len(q), np.uint8)
            checker._core.fused_verdicts(q, margin, True, verdicts)
            out[f"{name}_verdicts_{margin}"] = verdicts
            one = np.empty(1, np.uint8)  # one row a call: the one-lane path
            single = np.empty(600, np.uint8)
            for i in range(600):
                checker._core.fused_verdicts(q[i : i + 1], margin, True, one)
                single[i] = one[0]
            if not np.array_equal(single, verdicts[:600]):
                raise AssertionError(f"{name}: one-row verdicts differ from the blocks'")
            out[f"{name}_single_verdicts_{margin}"] = single
        t = np.linspace(0.0, 1.0, 23)[:, None]
        out[name + "_edges"] = np.array([
            checker._core.first_not_free(
                np.ascontiguousarray(a + t * (b - a)), checker.margin, True, np.zeros(0))
            for a, b in q[:600].reshape(300, 2, -1)
        ])
    np.savez(sys.argv[1], path=ck.simd_path(), **out)
    """
)


def test_every_simd_path_gives_the_same_answers(tmp_path: Path) -> None:
    order = ["scalar", "avx2", "avx512"]
    paths = order[: order.index(_core.simd_cpu()) + 1]
    root = str(Path(__file__).resolve().parents[1])
    results = {}
    for path in paths:
        target = tmp_path / f"{path}.npz"
        env = {**os.environ, "CUKEKIN_SIMD": path}
        subprocess.run([sys.executable, "-c", PATHS_SCRIPT, str(target), root], env=env, check=True)
        results[path] = dict(np.load(target))
        assert str(results[path].pop("path")) == path
    first = results[paths[0]]
    for path in paths[1:]:
        for key, value in first.items():
            assert np.array_equal(results[path][key], value), (path, key)


def test_threads_share_a_checker_with_the_same_answers() -> None:
    checker = _panda()
    core = checker._core
    t = np.linspace(0.0, 1.0, 30)[:, None]
    edges = [
        np.ascontiguousarray(a + t * (b - a))
        for a, b in _configs(checker, 2 * 60, seed=41).reshape(60, 2, -1)
    ]

    def firsts() -> list[int]:
        return [core.first_not_free(e, checker.margin, True, _empty()) for e in edges]

    alone = firsts()
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda _: firsts(), range(4)))
    assert all(result == alone for result in together)


_SPIN = """
import sys, time, numpy as np, cukekin as ck
arm = ck.CucumberArm()
checker = ck.CollisionChecker(arm, ck.plant_row(plants=4, fruit_per_plant=2, seed=1).scene)
q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (64, arm.n))
q = np.ascontiguousarray(np.tile(q[checker.free(q)], (2**16, 1)))  # free rows: none stops it
print("ready", flush=True)
try:
    for _ in range(100):
        checker._core.first_not_free(q, 0.0, True, np.zeros(0))
except KeyboardInterrupt:
    print(f"interrupted {time.monotonic():.6f}", flush=True)
    sys.exit(3)
sys.exit(0)
"""


def test_ctrl_c_stops_an_edge_promptly() -> None:
    code, out, err, sent = interrupt_script(_SPIN)
    assert code == 3, err
    assert out.startswith("interrupted") and float(out.split()[1]) - sent < 1.0, out


@pytest.mark.parametrize("scale", [1e3, 1e8, 1e155, 1e200, 1e300])
def test_shapes_placed_far_away_are_coal_s_answer(scale: float) -> None:
    # A prismatic joint at 1e155 m and beyond: the balls' and bounds' squares overflow to
    # inf (read as apart) and their rounding exceeds their slack; coal decides there.
    from tests.robots import prismatic_urdf

    arm = ck.Arm.from_urdf(prismatic_urdf())
    scene = ck.Scene()
    scene.add_sphere((0.3, 0.1, 0.2), 0.05, name="ball")
    checker = ck.CollisionChecker(arm, scene)
    q = np.random.default_rng(51).uniform(arm.lower, arm.upper, (64, arm.n))
    q[:, 1] = np.linspace(-1.0, 1.0, len(q)) * scale  # the prismatic joint p1
    expected = _none(checker, q, checker.margin)
    for prune in (PRUNE_FUSED, PRUNE_UNFUSED, PRUNE_SPHERES, PRUNE_CAPSULES):
        assert np.array_equal(checker._free(q, checker.margin, prune), expected), prune
    assert np.array_equal(checker.free(q), expected)
    # Beyond kFarPlaced (1e4 m) the kernel proves nothing either way: coal decides.
    verdicts = _verdicts(checker, q, checker.margin)
    far = np.abs(q[:, 1]) > 1e5  # its shapes beyond 1e4 m on some axis
    assert (verdicts[far] == FUSED_OPEN).all()
    assert expected[verdicts == FUSED_FREE].all() and not expected[verdicts == FUSED_HIT].any()
    assert [bool(checker.free(row)) for row in q] == expected.tolist()
    core = checker._core
    got = [core.first_not_free(row[None], checker.margin, True, _empty()) == 1 for row in q]
    assert got == expected.tolist()
    assert core.first_not_free(q, checker.margin, True, _empty()) == _first(expected)


def _continuous_urdf() -> str:
    """Two continuous joints (one on an oblique axis) between two revolute ones."""
    box = '<geometry><box size="0.25 0.05 0.04"/></geometry>'

    def link(name: str) -> str:
        return (
            f'<link name="{name}"><collision><origin xyz="0.12 0 0.01" rpy="0.1 0.2 0"/>'
            f"{box}</collision></link>"
        )

    def joint(name: str, kind: str, parent: str, child: str, axis: str) -> str:
        bounds = 'lower="-1.5" upper="1.5" ' if kind == "revolute" else ""
        return (
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0.25 0.03 0.05" rpy="0.1 0 0.2"/><axis xyz="{axis}"/>'
            f'<limit {bounds}velocity="1" effort="1"/></joint>'
        )

    return (
        '<robot name="c"><link name="base"/>'
        + "".join(link(n) for n in "abcd")
        + joint("c0", "continuous", "base", "a", "0 0 1")
        + joint("r1", "revolute", "a", "b", "0 1 0")
        + joint("c2", "continuous", "b", "c", "1 1 0")
        + joint("r3", "revolute", "c", "d", "0 1 1")
        + "</robot>"
    )


NEAR_ARMS = ("mimic", "prismatic", "continuous", "cucumber-locked")


def _angles(arm: ck.Arm, rng: np.random.Generator, count: int) -> np.ndarray:
    """Random joint values, a continuous joint's angle in its cos column (see _q)."""
    lo = np.where(np.isfinite(arm.lower), arm.lower, -np.pi)
    hi = np.where(np.isfinite(arm.upper), arm.upper, np.pi)
    return rng.uniform(lo, hi, (count, arm.n))


def _q(arm: ck.Arm, x: np.ndarray) -> np.ndarray:
    """The configurations of _angles' rows: a continuous joint's (cos, sin) of its angle."""
    q = np.array(x, dtype=np.float64).reshape(-1, arm.n)
    for start, _, _ in arm.unit_spans:
        angle = q[:, start].copy()
        q[:, start], q[:, start + 1] = np.cos(angle), np.sin(angle)
    return np.ascontiguousarray(q)


def near_checker(name: str, margin: float) -> ck.CollisionChecker:
    """An arm of NEAR_ARMS among 12 obstacles of every kind placed where it reaches."""
    from tests.robots import mimic_urdf, prismatic_urdf

    urdf = {"mimic": mimic_urdf, "prismatic": prismatic_urdf, "continuous": _continuous_urdf}
    if name == "cucumber-locked":
        arm: ck.Arm = ck.CucumberArm().locked({"shoulder": 0.5})
    else:
        arm = ck.Arm.from_urdf(urdf[name]())
    rng = np.random.default_rng(NEAR_ARMS.index(name))
    reach = np.array([arm.fk(row)[:3, 3] for row in _q(arm, _angles(arm, rng, 30))])
    scene = ck.Scene()
    for k in range(12):
        c = reach[rng.integers(len(reach))] + rng.normal(0.0, 0.05, 3)
        if k % 4 == 0:
            scene.add_sphere(c, 0.03, name=f"s{k}")
        elif k % 4 == 1:
            scene.add_box(c, (0.05, 0.08, 0.04), np.eye(3), name=f"b{k}")
        elif k % 4 == 2:
            scene.add_capsule(c, c + rng.normal(0.0, 0.1, 3), 0.02, name=f"c{k}")
        else:
            scene.add_points(c + rng.normal(0.0, 0.03, (20, 3)), 0.01, name=f"p{k}")
    end_effector = ck.default_end_effector(arm) if name == "cucumber-locked" else None
    return ck.CollisionChecker(arm, scene, margin=margin, end_effector=end_effector)


def _near_contact(checker: ck.CollisionChecker, pairs: int = 16) -> np.ndarray:
    """Configurations about coal's free/not-free boundary: bisected, then 1e-13 to 1e-3 off."""
    arm, margin = checker.arm, checker.margin
    rng = np.random.default_rng(61)
    a, b = _angles(arm, rng, 300), _angles(arm, rng, 300)
    free_a, free_b = (_none(checker, _q(arm, x), margin) for x in (a, b))
    rows = []
    for i in np.flatnonzero(free_a != free_b)[:pairs]:
        lo, hi = (a[i], b[i]) if free_a[i] else (b[i], a[i])
        for _ in range(44):
            mid = 0.5 * (lo + hi)
            if _none(checker, _q(arm, mid), margin)[0]:
                lo = mid
            else:
                hi = mid
        step = (hi - lo) / np.linalg.norm(hi - lo)
        rows += [lo + t * step for t in (-1e-3, -1e-6, -1e-9, 0.0, 1e-13, 1e-9, 1e-6, 1e-3)]
    return _q(arm, np.array(rows))


def near_answers(checker: ck.CollisionChecker, q: np.ndarray) -> dict[str, np.ndarray]:
    """free on every pruning, free_one, first_not_free row by row and along q, with extra."""
    core, margin = checker._core, checker.margin
    extra = np.random.default_rng(62).uniform(0.0, 0.01, (len(q), core.arm_count + core.pair_count))
    prunes = {"fused": PRUNE_FUSED, "unfused": PRUNE_UNFUSED, "spheres": PRUNE_SPHERES}
    out = {key: checker._free(q, margin, prune) for key, prune in prunes.items()}
    out["one"] = np.array([core.free_one(row, margin, True) for row in q], dtype=bool)
    out["first"] = np.array(
        [core.first_not_free(row[None], margin, True, _empty()) == 1 for row in q]
    )
    out["edges"] = np.array(
        [core.first_not_free(q[k : k + 8], margin, True, _empty()) for k in range(0, len(q), 8)]
    )
    out["extra"] = checker._free_extra(q, extra)
    out["verdicts"] = np.empty(len(q), np.uint8)
    core.fused_verdicts(q, margin, True, out["verdicts"])
    out["first_extra"] = np.array(
        [
            core.first_not_free(r[None], margin, True, e[None]) == 1
            for r, e in zip(q, extra, strict=True)
        ]
    )
    return out


NEAR_SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    sys.path.insert(0, sys.argv[3])
    import cukekin as ck
    from tests.test_collision_fused import near_answers, near_checker
    rows = dict(np.load(sys.argv[2]))
    out = {}
    for key, q in rows.items():
        name, margin = key.rsplit("@", 1)
        for part, value in near_answers(near_checker(name, float(margin)), q).items():
            out[key + "/" + part] = value
    np.savez(sys.argv[1], path=ck.simd_path(), **out)
    """
)


def test_near_contact_every_path_and_simd_path_gives_coal_s_answers(tmp_path: Path) -> None:
    # Mimic, prismatic and continuous joints, a locked arm; margins 0 and 15 mm.
    rows: dict[str, Any] = {}
    here: dict[str, np.ndarray] = {}
    near_distance: dict[str, np.ndarray] = {}
    for name in NEAR_ARMS:
        for margin in (0.0, 0.015):
            checker = near_checker(name, margin)
            q = _near_contact(checker)
            assert len(q) >= 8 * 8, name
            key = f"{name}@{margin}"
            rows[key] = q
            answers = near_answers(checker, q)
            for part in ("unfused", "spheres", "one", "first"):
                assert np.array_equal(answers[part], answers["fused"]), (key, part)
            # About contact the kernel proves rows either way only as coal decides them.
            verdicts = answers["verdicts"]
            assert answers["fused"][verdicts == FUSED_FREE].all(), key
            assert not answers["fused"][verdicts == FUSED_HIT].any(), key
            assert np.array_equal(answers["first_extra"], answers["extra"]), key
            want = [_first(answers["fused"][k : k + 8]) for k in range(0, len(q), 8)]
            assert answers["edges"].tolist() == want, key
            # Coal on every pair differs only where a pair lies within GJK's 1e-6 m of the
            # margin (collide's tolerance, where the bounds are exact: docs/collisions.md).
            differ = answers["fused"] != _none(checker, q, margin)
            if differ.any():
                distance, _, _ = checker._clearance(np.ascontiguousarray(q[differ]))
                assert (np.abs(distance - margin) <= 1.1e-6).all(), key
            here.update({f"{key}/{part}": value for part, value in answers.items()})
            near_distance[key] = checker._clearance(np.ascontiguousarray(q))[0]
    np.savez(tmp_path / "rows.npz", **rows)
    order = ["scalar", "avx2", "avx512"]
    root = str(Path(__file__).resolve().parents[1])
    paths = order[: order.index(_core.simd_cpu()) + 1]
    answers_of: dict[str, dict[str, np.ndarray]] = {}
    for path in paths:
        target = tmp_path / f"{path}.npz"
        env = {**os.environ, "CUKEKIN_SIMD": path}
        script = [sys.executable, "-c", NEAR_SCRIPT, str(target), str(tmp_path / "rows.npz"), root]
        subprocess.run(script, env=env, check=True)
        got = dict(np.load(target))
        assert str(got.pop("path")) == path
        assert got.keys() == here.keys()
        answers_of[path] = got
    # Every SIMD path, each in a fresh process, gives the same bits.
    for path in paths:
        for key, value in answers_of[paths[-1]].items():
            assert np.array_equal(answers_of[path][key], value), (path, key)
    # This process gives them too, but for rows with a pair within GJK's tolerance of the
    # margin: there coal's own answer (coal::distance's sign at a touching pair of boxes)
    # depends on what the process ran before, as it does called from Pinocchio.
    for key, value in here.items():
        rows_key, part = key.split("/")
        margin = float(rows_key.rsplit("@", 1)[1])
        distance = near_distance[rows_key]
        near = np.abs(distance - margin) <= 1.1e-6
        fresh = answers_of[paths[-1]][key]
        if part == "verdicts":  # the balls alone: no coal
            assert np.array_equal(fresh, value), key
        elif part == "edges":
            blocks = near.reshape(-1, 8).any(axis=1)
            assert np.array_equal(fresh[~blocks], value[~blocks]), key
        else:
            assert np.array_equal(fresh[~near], value[~near]), key


@pytest.mark.parametrize("margin", [-0.5, -1.0, -3.0])
def test_negative_margins_inside_a_box_are_coal_s_answer(margin: float) -> None:
    # Inside a box the balls' distance bound was 0 (no lower bound for a negative
    # margin, a penetration depth): the kernel called free what coal finds 3.8 m deep.
    from tests.robots import prismatic_urdf

    arm = ck.Arm.from_urdf(prismatic_urdf())
    scene = ck.Scene()
    scene.add_box((0.3, 0.0, 0.4), (8.0, 8.0, 8.0), np.eye(3), name="room")
    checker = ck.CollisionChecker(arm, scene, self_collision=False)
    q = np.random.default_rng(71).uniform(arm.lower, arm.upper, (64, arm.n))
    core = checker._core
    expected = _none(checker, q, margin)
    assert not expected.any()  # every shape lies deeper than 3 m
    for prune in (PRUNE_FUSED, PRUNE_UNFUSED, PRUNE_SPHERES, PRUNE_CAPSULES):
        assert np.array_equal(checker._free(q, margin, prune), expected), prune
    assert core.first_not_free(q, margin, False, _empty()) == 0
    extra = np.full((len(q), core.arm_count + core.pair_count), margin)
    assert not checker._free_extra(q, extra).any()
    verdicts = _verdicts(checker, q, margin, False)
    assert not (verdicts == FUSED_FREE).any() and (verdicts == FUSED_HIT).any()
    # Deeper than every shape lies: free, on every path.
    assert checker._free(q, -4.5, PRUNE_FUSED).all() and _none(checker, q, -4.5).all()


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_obstacles_at_the_edge_of_the_arms_reach_are_coal_s_answer(scene: str) -> None:
    """Balls just inside and beyond the outstretched arm's reach, rows reaching for them.

    The kernel skips a scene shape that a shape's chain cannot reach (fused_of's reach
    bound); too short a bound would call the rows that touch these balls free.
    """
    base = _checker(scene)
    arm = base.arm
    rng = np.random.default_rng(7)
    stretched = rng.uniform(arm.lower, arm.upper, (60, arm.n))
    if scene == "cucumber":
        stretched[:, 2] = 0.0  # elbow straight: the arm at its full length
    tips = arm.fk(stretched)[:, :3, 3]
    outward = tips / np.linalg.norm(tips, axis=1, keepdims=True)  # from the base's origin
    balls = ck.Scene()
    for k, (tip, out) in enumerate(zip(tips, outward, strict=True)):
        balls.add_sphere(tip + out * rng.uniform(-0.05, 0.1), 0.01, name=f"edge{k}")
    if scene == "panda":
        urdf = robot_file(PANDA_URDF)
        checker = ck.CollisionChecker(
            arm,
            balls,
            package_dirs=[urdf.parents[4]],
            srdf=robot_file("panda_description/srdf/panda.srdf"),
        )
    else:
        checker = ck.CollisionChecker(arm, balls)
    q = np.repeat(stretched, 20, axis=0) + rng.normal(0.0, 0.05, (20 * len(stretched), arm.n))
    q = np.clip(q, arm.lower, arm.upper)
    for margin in (0.0, checker.margin):
        expected = _none(checker, q, margin)
        assert 0 < expected.sum() < len(q)  # some rows touch the balls, some do not
        assert np.array_equal(checker._free(q, margin, PRUNE_FUSED), expected)
        verdicts = _verdicts(checker, q, margin)
        assert expected[verdicts == FUSED_FREE].all()
        assert not expected[verdicts == FUSED_HIT].any()


@pytest.mark.parametrize("margin", [0.0, 0.015])
@pytest.mark.parametrize("name", NEAR_ARMS)
def test_a_rows_answer_does_not_depend_on_the_rows_before_it(name: str, margin: float) -> None:
    # The pair that collided last on a thread was tested first and in place of the bounds
    # that would have proven it apart: about contact (within GJK's tolerance of the margin)
    # a row's answer then depended on the rows checked before it.
    checker = near_checker(name, margin)
    q = _near_contact(checker)
    want = checker.free(q)
    rng = np.random.default_rng(5)
    for _ in range(16):
        order = rng.permutation(len(q))
        got = np.empty_like(want)
        got[order] = checker.free(q[order])
        assert np.array_equal(got, want), name
        one = [checker._core.free_one(row, margin, True) for row in q[order]]
        got[order] = one
        assert np.array_equal(got, want), name


def _single_verdicts(
    checker: ck.CollisionChecker, q: np.ndarray, margin: float, self: bool
) -> np.ndarray:
    """The kernel's verdict of each row of ``q`` asked one row a call (its one-lane path)."""
    out = np.empty(1, np.uint8)
    got = np.empty(len(q), np.uint8)
    for i, row in enumerate(q):
        checker._core.fused_verdicts(np.ascontiguousarray(row[None]), margin, self, out)
        got[i] = out[0]
    return got


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
@pytest.mark.parametrize("margin", [0.0, 0.003, 0.03])
@pytest.mark.parametrize("self", [True, False])
def test_one_row_verdicts_equal_the_blocks_in_any_order(
    scene: str, margin: float, self: bool
) -> None:
    # The one-lane path tries the pair of the thread's last proven hit first and scans the
    # pairs through bit masks: neither may change a verdict, whatever the rows before.
    checker = _checker(scene)
    q = _configs(checker, 1500, seed=41)
    want = _verdicts(checker, q, margin, self)
    assert (want == FUSED_HIT).any()  # (at 3 cm every Panda row: its base on the table)
    rng = np.random.default_rng(42)
    hits = np.flatnonzero(want == FUSED_HIT)
    orders = [np.arange(len(q)), rng.permutation(len(q))]
    # Every hit row right after each other kind of row, and hits in a run.
    orders.append(np.concatenate([hits, np.flatnonzero(want != FUSED_HIT), hits[::-1]]))
    for order in orders:
        got = np.empty_like(want)
        got[order[: len(q)]] = _single_verdicts(checker, q[order[: len(q)]], margin, self)
        assert np.array_equal(got, want)
        if len(order) > len(q):
            again = _single_verdicts(checker, q[order[len(q) :]], margin, self)
            assert np.array_equal(again, want[order[len(q) :]])


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_free_of_one_row_equals_the_batch_in_any_order(scene: str) -> None:
    checker = _checker(scene)
    q = _configs(checker, 1500, seed=43)
    want = checker.free(q)
    order = np.random.default_rng(44).permutation(len(q))
    got = np.empty_like(want)
    got[order] = [bool(checker.free(row)) for row in q[order]]
    assert np.array_equal(got, want)
    # The planner's form: one row with extra margins per shape and pair (first_not_free).
    width = len(checker.shapes) + len(checker.self_pairs)
    extra = np.random.default_rng(45).uniform(0.0, 0.04, (len(q), width))
    expected = checker._free_extra(q, extra)
    core = checker._core
    for i in order[:500]:
        got_one = core.first_not_free(q[i : i + 1], checker.margin, True, extra[i : i + 1])
        assert (got_one == 1) == expected[i]
