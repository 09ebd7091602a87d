"""The IK solvers as objects: IKOptions, NumericIK, the cucumber arm's ClosedFormIK.

Also what left the generic Arm for the cucumber arm (pitch, takes_pitch, pitch_of,
ik_is_closed_form, approach_column, IKSolution.pitch) and its deprecated read paths,
and the single-call IK path (each form reaches the batch kernel without re-probing).
"""

from __future__ import annotations

import contextlib
import dataclasses
import inspect
import math
import pickle
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin._core import robot as _pin_core
from tests.robots import UR5_URDF, robot_file

POINT = [0.7, 0.2, 0.67]


@pytest.fixture(scope="module")
def arm() -> ck.CucumberArm:
    return ck.CucumberArm()


@pytest.fixture(scope="module")
def ur5() -> ck.Arm:
    return ck.Arm.from_urdf(robot_file(UR5_URDF), "tool0")


# --- IKOptions ---------------------------------------------------------------------------


def test_options_defaults_are_the_cores() -> None:
    core = _pin_core.IKOptions()
    options = ck.IKOptions()
    assert options.tolerance == core.tolerance == ck.IK_DEFAULTS["tolerance"]
    assert options.damping == core.damping == ck.IK_DEFAULTS["damping"]
    assert options.max_iterations == core.max_iterations == ck.IK_DEFAULTS["max_iterations"]
    assert options.restarts == core.restarts == ck.IK_DEFAULTS["restarts"]
    assert options.seed == 0 and options.equality is None
    np.testing.assert_array_equal(options.weights, np.ones(6))
    assert not options.weights.flags.writeable


def test_options_are_frozen_and_listed_once() -> None:
    options = ck.IKOptions(restarts=3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.restarts = 4  # type: ignore[misc]
    names = [f.name for f in dataclasses.fields(ck.IKOptions)]
    assert names == [
        "weights",
        "equality",
        "tolerance",
        "damping",
        "max_iterations",
        "restarts",
        "seed",
        "seed_bank",
    ]
    # solve_ik and Arm.ik take them as keywords, not as a second list of parameters.
    assert "restarts" not in inspect.signature(ck.solve_ik).parameters
    assert "restarts" not in inspect.signature(ck.Arm.ik).parameters
    changed = options.replace(seed=5)
    assert (changed.restarts, changed.seed, options.seed) == (3, 5, 0)


@pytest.mark.parametrize(
    ("name", "bad"),
    [
        ("tolerance", 0.0),
        ("tolerance", -1e-9),
        ("tolerance", math.nan),
        ("tolerance", math.inf),
        ("tolerance", 2e-3),
        ("damping", 0.0),
        ("damping", math.nan),
        ("max_iterations", -1),
        ("max_iterations", 1.5),
        ("max_iterations", True),
        ("max_iterations", 2**21),
        ("restarts", 2**64),
        ("restarts", "3"),
        ("seed", -1),
        ("seed", 2**64),
        ("seed", 1.0),
        ("weights", [1.0, -1.0, 1.0]),
        ("weights", [0.0] * 6),
        ("weights", [1.0, 1e-9, 1.0, 1.0, 1.0, 1.0]),
        ("weights", [math.nan] * 6),
        ("weights", "ones"),
        ("equality", ([[0.0, 1.0, 1.0, 1.0]], [math.nan])),
        ("equality", "rows"),
        ("equality", ([[0.0, 1.0]] * 65, [0.0] * 65)),
    ],
)
def test_bad_options_name_the_field(name: str, bad: Any) -> None:
    with pytest.raises(ck.CukekinError, match=rf"^{name}"):
        ck.IKOptions(**{name: bad})


def test_wrong_shapes_are_shape_errors() -> None:
    with pytest.raises(ck.ShapeError, match=r"^weights"):
        ck.IKOptions(weights=np.ones(5))
    with pytest.raises(ck.ShapeError, match=r"^equality"):
        ck.IKOptions(equality=([0.0, 1.0, 1.0, 1.0], [0.0]))
    with pytest.raises(ck.ShapeError, match=r"^equality"):
        ck.IKOptions(equality=([[0.0, 1.0, 1.0, 1.0]], [0.0, 1.0]))


def test_an_unknown_option_is_named(ur5: ck.Arm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^restart: expected a numerical IK option"):
        ck.solve_ik(ur5, [0.3, 0.2, 0.4], restart=3)
    with pytest.raises(ck.InvalidArgumentError, match=r"^tolerence"):
        ur5.ik([0.3, 0.2, 0.4], tolerence=1e-9)


def test_options_copy_the_callers_arrays() -> None:
    weights = np.ones(6)[::1]
    a = np.array([[0.0, 1.0, 1.0, 1.0]])
    options = ck.IKOptions(weights=weights, equality=(a, [0.1]))
    weights[0] = 5.0
    a[0, 0] = 5.0
    assert options.weights[0] == 1.0 and options.equality[0][0, 0] == 0.0
    strided = ck.IKOptions(weights=np.ones(12)[::2])  # non-contiguous: read as values
    np.testing.assert_array_equal(strided.weights, np.ones(6))


# --- NumericIK ---------------------------------------------------------------------------


def test_numeric_ik_is_what_solve_ik_and_arm_ik_run(ur5: ck.Arm) -> None:
    targets = [[0.3, 0.2, 0.4], [0.4, -0.1, 0.3]]
    solver = ck.NumericIK(ur5, ck.IKOptions(restarts=5, seed=2))
    mine = solver.solve(targets)
    for other in (
        ck.solve_ik(ur5, targets, restarts=5, seed=2),
        ur5.ik(targets, restarts=5, seed=2),
    ):
        np.testing.assert_array_equal(other.q, mine.q)
        np.testing.assert_array_equal(other.status, mine.status)
    assert isinstance(ur5.ik_solver, ck.NumericIK) and ur5.ik_solver.arm is ur5
    assert ur5.ik_solver.options.restarts == ck.IK_DEFAULTS["restarts"]
    assert not ck.NumericIK.closed_form
    assert "NumericIK(" in repr(solver) and "restarts=5" in repr(solver)


def test_numeric_ik_checks_its_arguments(ur5: ck.Arm, arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm"):
        ck.NumericIK("ur5")  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^options"):
        ck.NumericIK(ur5, {"restarts": 3})  # type: ignore[arg-type]
    with pytest.raises(ck.ShapeError, match=r"^equality"):
        ck.NumericIK(ur5, ck.IKOptions(equality=([[0.0, 1.0, 1.0, 1.0]], [0.0])))
    with pytest.raises(ck.ShapeError, match=r"^weights"):
        ck.NumericIK(ur5, ck.IKOptions(weights=[1, 1, 1])).solve(np.eye(4))
    # 3 weights suit positions: the rotation rows get 0.
    solved = ck.NumericIK(arm, ck.IKOptions(weights=[1, 1, 1])).solve(POINT)
    assert solved.all_ok


def test_numeric_ik_takes_odd_arrays(ur5: ck.Arm) -> None:
    solver = ck.NumericIK(ur5, ck.IKOptions(restarts=3))
    empty = solver.solve(np.zeros((0, 3)))
    assert empty.q.shape == (0, 6) and empty.all_ok
    bad = solver.solve([[math.nan, 0.0, 0.3], [math.inf, 0.0, 0.3]])
    assert list(bad.status_names) == ["NON_FINITE", "NON_FINITE"]
    assert np.isnan(bad.q).all()
    strided = np.array([[0.3, 0.0, 0.2, 0.0, 0.4, 0.0]])[:, ::2]
    np.testing.assert_array_equal(solver.solve(strided).q, solver.solve([[0.3, 0.2, 0.4]]).q)
    as32 = np.array([[0.3, 0.2, 0.4]], np.float32)
    np.testing.assert_array_equal(solver.solve(as32).q, solver.solve(as32.astype(float)).q)
    with pytest.raises(ck.ShapeError, match=r"^target"):
        solver.solve(np.zeros((2, 5)))


def test_a_solver_pickles(ur5: ck.Arm) -> None:
    solver = ck.NumericIK(ur5, ck.IKOptions(restarts=2, weights=[1, 1, 1, 0, 0, 0]))
    again = pickle.loads(pickle.dumps(solver))
    target = [[0.3, 0.2, 0.4]]
    np.testing.assert_array_equal(again.solve(target).q, solver.solve(target).q)
    np.testing.assert_array_equal(again.options.weights, solver.options.weights)


def test_a_solver_is_shared_by_threads(ur5: ck.Arm) -> None:
    from concurrent.futures import ThreadPoolExecutor

    solver = ck.NumericIK(ur5, ck.IKOptions(restarts=2))
    targets = np.array([[0.3, 0.2, 0.4], [0.4, -0.1, 0.3], [0.2, 0.3, 0.5]])
    alone = solver.solve(targets).q
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: solver.solve(targets).q, range(8)))
    for q in results:
        np.testing.assert_array_equal(q, alone)


# --- the cucumber arm's closed form ----------------------------------------------------


def test_the_cucumber_arm_forwards_to_its_closed_form(arm: ck.CucumberArm) -> None:
    solver = arm.ik_solver
    assert isinstance(solver, ck.ClosedFormIK) and solver.closed_form
    assert solver.lengths == arm.lengths
    targets = np.array([POINT, [5.0, 0.0, 0.0]])
    pitch = np.array([0.1, 0.0])
    mine = solver.solve(targets, pitch)
    theirs = arm.ik(targets, pitch=pitch)
    np.testing.assert_array_equal(mine.q, theirs.q)
    assert isinstance(theirs, ck.CucumberIKSolution)
    np.testing.assert_array_equal(theirs.pitch, pitch)
    with pytest.raises(ck.UnreachableTarget):
        solver.solve(targets, strict=True)
    assert solver.pitch_of(np.array(mine.q[0])) == pytest.approx(0.1, abs=1e-12)


def test_numerical_options_are_refused_by_the_closed_form(arm: ck.CucumberArm) -> None:
    for name, value in (("restarts", 3), ("tolerance", 1e-9), ("seed", 2), ("weights", [1] * 6)):
        with pytest.raises(ck.InvalidArgumentError, match=rf"^{name}: .*closed form"):
            arm.ik(POINT, **{name: value})  # type: ignore[arg-type]
    # None and seed 0 are "not given", as before.
    assert arm.ik(POINT, restarts=None, seed=0).all_ok


# --- what left the generic Arm ---------------------------------------------------------


@pytest.mark.parametrize("name", ["takes_pitch", "ik_is_closed_form", "approach_column"])
def test_the_generic_arms_paper_notions_are_deprecated(ur5: ck.Arm, name: str) -> None:
    with pytest.warns(DeprecationWarning, match=name):
        getattr(ur5, name)


def test_generic_pitch_of_is_deprecated_and_zero(ur5: ck.Arm) -> None:
    with pytest.warns(DeprecationWarning, match="pitch_of"):
        assert ur5.pitch_of(np.zeros(6)) == 0.0
    with pytest.warns(DeprecationWarning, match="ik_is_closed_form"):
        assert ur5.ik_is_closed_form is False


def test_the_cucumber_arms_own_notions_do_not_warn(arm: ck.CucumberArm) -> None:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert arm.takes_pitch and arm.approach_column == 0
        assert arm.pitch_of([0.1, 0.5, -0.2, 0.05]) == pytest.approx(0.35, abs=1e-15)
        assert arm.ik(POINT).pitch == 0.0
        assert arm.ik(np.array([POINT]), pitch=0.2).pitch == 0.2
        assert ck.approach_column(arm) == 0


def test_generic_ik_solution_pitch_is_deprecated(ur5: ck.Arm) -> None:
    solution = ur5.ik([0.3, 0.2, 0.4], restarts=5)
    with pytest.warns(DeprecationWarning, match=r"IKSolution\.pitch"):
        assert solution.pitch == 0.0
    plain = ck.IKSolution((0.1, 0.2, 0.3), (0.0, 0.0, 0.0, 0.0), 0, 0.5)
    with pytest.warns(DeprecationWarning, match=r"IKSolution\.pitch"):
        assert plain.pitch == 0.5


def test_ik_solution_pickles_keep_the_cucumber_type(arm: ck.CucumberArm) -> None:
    for solution in (arm.ik(POINT, pitch=0.1), arm.ik(np.array([POINT]) * 0.9)):
        again = pickle.loads(pickle.dumps(solution))
        assert type(again) is ck.CucumberIKSolution
        assert np.array_equal(np.asarray(again.pitch), np.asarray(solution.pitch))


def test_the_checker_hook_is_public(arm: ck.CucumberArm, ur5: ck.Arm) -> None:
    assert arm.paper_gripper and not ur5.paper_gripper
    assert ck.approach_column(ur5) == 2
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm"):
        ck.approach_column("ur5")  # type: ignore[arg-type]


# --- Arm is one class, its kernels chosen once ---------------------------------------


@pytest.mark.parametrize(
    "name", ["as_yourdfpy", "fk_se3", "joint_velocity", "fk", "jacobian", "ik", "ik_solver"]
)
def test_arm_methods_are_its_own(name: str) -> None:
    member = inspect.getattr_static(ck.Arm, name)
    function = getattr(member, "func", getattr(member, "fget", member))
    assert function.__qualname__ == f"Arm.{name}"
    assert function.__module__ == "cukekin.model._arm"


def test_no_arm_like_protocol() -> None:
    from pathlib import Path

    import cukekin.model

    assert not (Path(cukekin.model.__file__).parent / "_arm_like.py").exists()


def test_kinematics_are_chosen_once(arm: ck.CucumberArm, ur5: ck.Arm) -> None:
    dh = ck.Arm(arm.dh)
    for robot in (arm, ur5, dh):
        chosen = robot._kinematics
        q = np.zeros(robot.n)
        robot.fk(q)
        robot.jacobian(np.zeros((2, robot.n)))
        assert robot._kinematics is chosen
    np.testing.assert_allclose(dh.fk(np.zeros(4)), arm.fk(np.zeros(4)), atol=1e-15)
    np.testing.assert_allclose(dh.jacobian(np.zeros(4)), arm.jacobian(np.zeros(4)), atol=1e-15)


# --- the single-call path --------------------------------------------------------------


class _Counting:
    """The closed form's kernel, counting the entry points called."""

    def __init__(self, core: Any) -> None:
        self.core = core
        self.calls: list[str] = []

    def __getattr__(self, name: str) -> Any:
        method = getattr(self.core, name)

        def counted(*args: Any) -> Any:
            self.calls.append(name)
            return method(*args)

        return counted


@pytest.mark.parametrize(
    ("form", "pitch", "near"),
    [
        (np.array([POINT, POINT]), 0.0, None),
        ([1, 0, 1], 0.0, None),
        (POINT, 1, None),
        (np.array(POINT, np.float32), 0.0, None),
        (POINT, 0.0, [0.0, 0.0, 0.0, 0.0]),
        (np.array([POINT]), np.array([0.1]), None),
    ],
)
def test_each_form_reaches_the_kernel_once(form: Any, pitch: Any, near: Any) -> None:
    arm = ck.CucumberArm()
    counting = _Counting(arm.ik_solver._core)
    arm.ik_solver._core = counting  # type: ignore[assignment]
    point = arm.ik_solver.solve_point

    def counted_point(target: Any, pitch: Any) -> Any:
        counting.calls.append("solve_point")  # the point function: one kernel call
        return point(target, pitch)

    arm._point = counted_point
    solution = arm.ik(form, pitch=pitch, q_near=near)
    assert counting.calls.count("solve_point") <= 1
    if form is POINT and near is None:  # a plain point (an int pitch too): one kernel call
        assert counting.calls == ["solve_point"]
    elif type(pitch) is float and near is None and getattr(form, "dtype", None) == np.float64:
        assert counting.calls == ["solve_point", "solve_plain"]  # a plain batch: one call
    else:
        assert counting.calls[-1] == "solve" and counting.calls.count("solve") == 1
    reference = ck.CucumberArm().ik(np.reshape(np.asarray(form, float), (-1, 3)), pitch=pitch)
    if near is None:
        np.testing.assert_array_equal(np.reshape(solution.q, (-1, 4)), reference.q)


def test_an_int_pitch_takes_the_one_target_path(arm: ck.CucumberArm) -> None:
    one = arm.ik(POINT, pitch=1)
    assert type(one.pitch) is float and one.pitch == 1.0
    assert one._code >= 0  # the one-target form: built of the kernel's numbers
    np.testing.assert_array_equal(one.q, arm.ik(np.array([POINT]), pitch=1.0).q[0])
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch"):
        arm.ik(POINT, pitch=10**400)
    assert not arm.ik(POINT, pitch=2**60).ok  # a huge int: the checked path, no solution


def test_the_closed_form_uses_four_kernel_entry_points() -> None:
    arm = ck.CucumberArm()
    counting = _Counting(arm.ik_solver._core)
    arm.ik_solver._core = counting  # type: ignore[assignment]
    wide_solver = ck._core.ik.Solver(*arm.lengths, (-9.0,) * 4, (9.0,) * 4)
    arm.ik_solver._wide = _Counting(wide_solver)  # type: ignore[assignment]
    calls: list[Callable[[], object]] = [
        lambda: arm.ik(np.array([POINT])),
        lambda: arm.ik(POINT, q_near=np.zeros(4)),
        lambda: arm.ik_all(POINT),
        lambda: arm.ik([0.6, 0.1, 0.4], strict=True),
    ]
    for call in calls:
        with contextlib.suppress(ck.UnreachableTarget):
            call()
    wide = arm.ik_solver._wide
    assert isinstance(wide, _Counting)
    assert set(counting.calls) | set(wide.calls) <= {
        "point_function",
        "solve_plain",
        "solve",
        "solve_all",
    }


@settings(deadline=None, max_examples=40)
@given(
    st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3),
    st.floats(-1.0, 1.0),
    st.sampled_from(["list", "int pitch", "float32", "near"]),
)
def test_every_single_form_equals_the_batch_row(
    point: list[float], pitch: float, form: str
) -> None:
    arm = ck.CucumberArm()
    if form == "int pitch":
        pitch = float(round(pitch))
        one = arm.ik(point, pitch=int(pitch))
    elif form == "float32":
        point = np.array(point, np.float32).astype(float).tolist()
        one = arm.ik(np.array(point, np.float32), pitch=pitch)
    elif form == "near":
        one = arm.ik(point, pitch=pitch, q_near=np.zeros(4))
    else:
        one = arm.ik(point, pitch=pitch)
    row = arm.ik(np.array([point]), pitch=pitch, q_near=np.zeros(4) if form == "near" else None)
    np.testing.assert_array_equal(one.q, row.q[0])
    assert int(one.status) == int(row.status[0])
    assert np.shape(one.q) == (4,) and np.shape(one.status) == ()
    if one.all_ok:
        assert float(one.residual) < 1e-9
