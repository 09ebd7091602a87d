"""The paper's closed-form IK: exact, every branch, statuses, errors."""

from __future__ import annotations

import math
import signal
import warnings
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import cukekin as ck
from cukekin import _core
from cukekin.ik._closed_form import LIMIT_TOLERANCE_MAX
from tests import reference_ik
from tests.conftest import LOWER, UPPER, constrained_q

PAPER_TARGET = np.array([0.700, 0.200, 0.670])  # m, the paper's experiment 1
PAPER_ANGLES = np.array([15.95, 55.82, -33.48, -22.34])  # deg


def test_paper_worked_example(arm: ck.CucumberArm) -> None:
    solution = arm.ik(PAPER_TARGET)
    assert solution.ok and solution.status == ck.IKStatus.OK
    np.testing.assert_allclose(np.degrees(solution.q), PAPER_ANGLES, atol=0.01)
    assert solution.residual < 1e-15


def test_paper_prints_668_but_its_angles_give_670(arm: ck.CucumberArm) -> None:
    tip = arm.tool_position(np.radians(PAPER_ANGLES))
    assert abs(tip[2] - 0.670) < 2e-4 and abs(tip[2] - 0.668) > 1.5e-3
    assert abs(math.degrees(arm.ik([0.7, 0.2, 0.668]).q[1]) - 56.09) < 0.01


@given(constrained_q())
def test_fk_of_ik_is_the_target(q: np.ndarray) -> None:
    arm = ck.CucumberArm()
    target = arm.tool_position(q)
    solution = arm.ik(target)
    assert solution.ok
    np.testing.assert_allclose(arm.tool_position(solution.q), target, rtol=0, atol=1e-12)
    assert solution.residual <= 1e-12


@given(constrained_q())
def test_ik_of_fk_is_the_configuration(q: np.ndarray) -> None:
    assume(abs(q[2]) >= 1e-3)
    arm = ck.CucumberArm()
    solution = arm.ik(arm.tool_position(q))
    np.testing.assert_allclose(solution.q, q, rtol=0, atol=1e-9)


@given(st.floats(-0.6, 0.6), st.data())
def test_pitch_is_honoured(pitch: float, data: st.DataObject) -> None:
    arm = ck.CucumberArm()
    q = data.draw(constrained_q(pitch))
    assume(arm.within_limits(q))
    target = arm.tool_position(q)
    solution = arm.ik(target, pitch=pitch)
    assert solution.ok
    assert abs(solution.q[1:].sum() - pitch) < 1e-14
    np.testing.assert_allclose(arm.tool_position(solution.q), target, atol=1e-12)
    tool_x_axis = arm.fk(solution.q)[:3, 0]
    assert abs(math.asin(tool_x_axis[2]) - pitch) < 1e-12  # tilted up by pitch


@given(constrained_q())
def test_analytic_agrees_with_numerical_ik(q: np.ndarray) -> None:
    assume(abs(q[2]) >= 1e-3)
    arm = ck.CucumberArm()
    target = arm.tool_position(q)
    analytic = arm.ik(target)
    numeric = arm.numeric_ik(target, q0=np.clip(q + 0.05, LOWER, UPPER), seed=1)
    assert numeric.converged
    np.testing.assert_allclose(numeric.q, analytic.q, rtol=0, atol=1e-8)


@pytest.mark.parametrize("shape", [(1,), (7,), (3, 5), (70_001,)])
def test_batch_equals_single(arm: ck.CucumberArm, shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(3)
    n = int(np.prod(shape))
    q = np.column_stack(
        [rng.uniform(LOWER[0], UPPER[0], n), rng.uniform(0, 1.5, n), rng.uniform(-1.5, 0, n)]
    )
    q = np.column_stack([q, -(q[:, 1] + q[:, 2])])
    targets = arm.tool_position(q).reshape(*shape, 3)
    targets.reshape(-1, 3)[::97] = [2.0, 0.0, 0.0]  # some unreachable rows
    batch = arm.ik(targets)
    assert batch.q.shape == (*shape, 4) and batch.status.shape == shape
    flat_t, flat_q, flat_s = targets.reshape(-1, 3), batch.q.reshape(-1, 4), batch.status.ravel()
    for i in range(0, n, max(1, n // 200)):
        single = arm.ik(flat_t[i])
        assert single.status == flat_s[i]
        # numpy's SIMD atan2 and libm's may differ in the last bit
        np.testing.assert_allclose(flat_q[i], single.q, rtol=0, atol=4e-16)


def test_scalar_target_shapes(arm: ck.CucumberArm) -> None:
    for target in (PAPER_TARGET, PAPER_TARGET.tolist(), tuple(PAPER_TARGET), PAPER_TARGET[None]):
        solution = arm.ik(target)
        assert solution.q.shape == (*np.shape(target)[:-1], 4)
        np.testing.assert_allclose(solution.q.reshape(-1)[:4], arm.ik(PAPER_TARGET).q, atol=4e-16)


@pytest.mark.parametrize(
    ("target", "status"),
    [
        ([2.0, 0.0, 0.3], ck.IKStatus.OUT_OF_REACH),
        ([0.9, 0.0, 0.27], ck.IKStatus.OUT_OF_REACH),
        ([-0.6, 0.1, 0.5], ck.IKStatus.JOINT_LIMIT),  # behind the waist's +-90 deg
        ([0.3, 0.0, 1.3], ck.IKStatus.OUT_OF_REACH),
        ([0.5, 0.0, -0.3], ck.IKStatus.JOINT_LIMIT),  # needs the shoulder below 0
        ([math.nan, 0.0, 0.5], ck.IKStatus.NON_FINITE),
        ([0.5, math.inf, 0.5], ck.IKStatus.NON_FINITE),
        ([1e300, 1e300, 1e300], ck.IKStatus.OUT_OF_REACH),
    ],
)
def test_unsolvable_targets_are_never_ok(
    arm: ck.CucumberArm, target: list[float], status: ck.IKStatus
) -> None:
    for solution in (arm.ik(np.array(target)), arm.ik([target, PAPER_TARGET])):
        first = np.asarray(solution.status).reshape(-1)[0]
        assert first == status
        assert not np.asarray(solution.ok).reshape(-1)[0]
        assert np.isnan(solution.q.reshape(-1, 4)[0]).all()
        assert np.isnan(np.asarray(solution.residual).reshape(-1)[0])
    assert arm.ik([target, PAPER_TARGET]).ok[1]  # a bad row does not spoil the batch


def test_strict_names_the_joint_and_limit(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.UnreachableTarget) as info:
        arm.ik([0.5, 0.0, -0.3], strict=True)
    assert info.value.joint == "shoulder"
    assert info.value.limit == (0.0, math.pi / 2)
    assert "shoulder" in str(info.value)
    with pytest.raises(ck.UnreachableTarget, match="annulus"):
        arm.ik([[0.7, 0.2, 0.67], [3.0, 0.0, 0.0]], strict=True)
    with pytest.raises(ck.UnreachableTarget, match="not finite"):
        arm.ik([math.nan, 0, 0], strict=True)
    assert arm.ik(PAPER_TARGET, strict=True).ok


def test_joint_limit_rows_are_not_clipped(arm: ck.CucumberArm) -> None:
    q = np.radians([0.0, -5.0, -20.0, 25.0])  # shoulder below its limit
    solution = arm.ik(arm.tool_position(q))
    assert solution.status == ck.IKStatus.JOINT_LIMIT
    assert np.isnan(solution.q).all()


NEAR_TARGET = np.array([0.25, 0.1, 0.6])  # close enough for all four branches


def test_all_branches(arm: ck.CucumberArm) -> None:
    wide = ck.CucumberArm(lower=(-2 * math.pi,) * 4, upper=(2 * math.pi,) * 4)
    branches = wide.ik_all(NEAR_TARGET)
    assert branches.q.shape == (4, 4) and branches.status.shape == (4,)
    assert branches.ok.all()
    for k, (waist, elbow) in enumerate(ck.IK_BRANCHES):
        q = branches.q[k]
        np.testing.assert_allclose(wide.tool_position(q), NEAR_TARGET, atol=1e-12)
        assert np.sign(q[2]) == elbow
        assert abs(q[1:].sum()) < 1e-14
        assert (abs(q[0]) < math.pi / 2) == (waist > 0)
    assert len({tuple(np.round(q, 6)) for q in branches.q}) == 4
    limited = arm.ik_all(PAPER_TARGET)  # the back branches cannot stretch that far
    np.testing.assert_array_equal(
        limited.status, [ck.IKStatus.OK, ck.IKStatus.JOINT_LIMIT] + [ck.IKStatus.OUT_OF_REACH] * 2
    )


def test_q_near_picks_the_nearest_valid_branch() -> None:
    wide = ck.CucumberArm(lower=(-2 * math.pi,) * 4, upper=(2 * math.pi,) * 4)
    branches = wide.ik_all(NEAR_TARGET).q
    for k in range(4):
        near = branches[k] + 0.01
        np.testing.assert_allclose(wide.ik(NEAR_TARGET, q_near=near).q, branches[k], atol=1e-15)
        batch = wide.ik(np.tile(NEAR_TARGET, (3, 1)), q_near=near)
        np.testing.assert_allclose(batch.q, np.tile(branches[k], (3, 1)), atol=4e-16)


def test_base_axis_is_singular_with_a_defined_waist() -> None:
    arm = ck.CucumberArm(
        lower=(-math.pi / 2, -math.pi, -math.pi, -math.pi),
        upper=(math.pi / 2, math.pi, math.pi, math.pi),
    )
    target = np.array([0.0, -0.0, 0.6])
    for solution in (arm.ik(target), arm.ik(target[None])):
        assert (solution.status == ck.IKStatus.SINGULAR).all() and solution.ok.all()
        assert (solution.q[..., 0] == 0.0).all()
        assert (solution.residual < 1e-15).all()
    near = arm.ik(target, q_near=[0.4, 0.0, 0.0, 0.0])
    assert near.q[0] == 0.4 and near.status == ck.IKStatus.SINGULAR
    near_batch = arm.ik(target[None], q_near=[[0.4, 0.0, 0.0, 0.0]])
    assert near_batch.q[0, 0] == 0.4


@given(st.floats(LOWER[0], UPPER[0]), st.floats(0.0, math.pi / 2))
def test_straight_elbow_on_the_boundary_is_reached(t1: float, t2: float) -> None:
    arm = ck.CucumberArm()
    q = np.array([t1, t2, 0.0, -t2])
    target = arm.tool_position(q)
    for solution in (arm.ik(target), arm.ik(target[None])):
        assert solution.ok.all()
        assert (solution.residual <= 1e-12).all()
        np.testing.assert_allclose(solution.q.reshape(4), q, atol=1e-7)  # sqrt(eps) conditioning


def test_limits_exactly_and_rounding_beyond(arm: ck.CucumberArm) -> None:
    q = np.array([UPPER[0], 0.5, LOWER[2] + 0.6, -(0.5 + LOWER[2] + 0.6)])
    solution = arm.ik(arm.tool_position(q))
    assert solution.ok and arm.within_limits(solution.q)


def test_solution_is_read_only(arm: ck.CucumberArm) -> None:
    solution = arm.ik(np.tile(PAPER_TARGET, (2, 1)))
    with pytest.raises(ValueError, match="read-only"):
        solution.q[0, 0] = 1.0
    with pytest.raises(AttributeError):
        solution.pitch = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"target": [1.0, 2.0]}, "target", ck.ShapeError),
        ({"target": "abc"}, "target", ck.InvalidArgumentError),
        ({"target": [[1.0, 2.0, 3.0], [1.0]]}, "target", ck.InvalidArgumentError),
        ({"target": [1 + 1j, 0, 0]}, "target", ck.InvalidArgumentError),
        ({"target": PAPER_TARGET, "pitch": math.nan}, "pitch", ck.NonFiniteError),
        ({"target": PAPER_TARGET, "pitch": "up"}, "pitch", ck.InvalidArgumentError),
        ({"target": PAPER_TARGET, "q_near": [0.0, 0.0]}, "q_near", ck.ShapeError),
        (
            {"target": np.zeros((2, 3)), "q_near": np.zeros((3, 4))},
            "q_near",
            ck.InvalidArgumentError,
        ),
    ],
)
def test_bad_input(
    arm: ck.CucumberArm, kwargs: dict[str, object], argument: str, error: type
) -> None:
    with pytest.raises(error) as info:
        arm.ik(**kwargs)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


# --- The compiled kernel against the numpy oracle (tests/reference_ik.py) ---------

WIDE = ck.CucumberArm(lower=(-2 * math.pi,) * 4, upper=(2 * math.pi,) * 4)
SPECIAL = [0.0, -0.0, math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, 1e154, 5e-324]
COORD = st.one_of(
    st.floats(-1.3, 1.3), st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True)
)
ROW = st.tuples(COORD, COORD, COORD)
NEAR = st.one_of(st.floats(-7.0, 7.0), st.sampled_from([1e154, -1e200, 1e300, 0.0]))


def _close(kernel: np.ndarray, reference: np.ndarray) -> bool:
    """Equal NaNs, and angles within 8 ulp of the larger of |angle| and 1 rad."""
    both_nan = np.isnan(kernel) & np.isnan(reference)
    with np.errstate(invalid="ignore"):
        near = np.abs(kernel - reference) <= 8 * np.spacing(np.maximum(np.abs(reference), 1.0))
    return bool((both_nan | near).all())


@given(
    st.lists(ROW, min_size=1, max_size=40),
    st.sampled_from([ck.CucumberArm(), WIDE]),
    st.one_of(st.just(0.0), st.floats(-1.0, 1.0)),
    st.booleans(),
    st.one_of(st.none(), st.tuples(NEAR, NEAR, NEAR, NEAR)),
    st.booleans(),
)
def test_kernel_matches_the_numpy_reference(
    rows: list[tuple[float, float, float]],
    arm: ck.CucumberArm,
    pitch: float,
    per_target_pitch: bool,
    near: tuple[float, ...] | None,
    per_row_near: bool,
) -> None:
    targets = np.array(rows)
    n = targets.shape[0]
    pitches = np.full(n, pitch)
    if per_target_pitch:
        pitches = pitches + np.linspace(0.0, 0.3, n)
    q_near = None if near is None else np.tile(near, (n, 1))
    if q_near is not None and per_row_near:
        q_near = q_near + np.arange(n)[:, None] * 0.1
    solution = arm.ik(targets, pitch=pitches if per_target_pitch else pitch, q_near=q_near)
    ref_q, ref_status = reference_ik.solve(arm, targets, pitches, q_near)
    np.testing.assert_array_equal(solution.status, ref_status)
    assert _close(solution.q, ref_q)
    every = arm.ik_all(targets, pitch=pitches if per_target_pitch else pitch)
    all_q, all_status = reference_ik.all_branches(arm, targets, pitches)
    np.testing.assert_array_equal(every.status, all_status)
    assert _close(every.q, all_q)
    for i in range(n):  # one target at a time: the batch's bits
        one = arm.ik(
            tuple(float(v) for v in targets[i]),
            pitch=float(pitches[i]),
            q_near=None if q_near is None else q_near[i],
        )
        assert one.status == solution.status[i]
        np.testing.assert_array_equal(one.q, solution.q[i])


def test_kernel_atan2_is_within_two_ulp_of_libm() -> None:
    rng = np.random.default_rng(7)
    n = 200_000
    y = rng.normal(size=n) * 10.0 ** rng.uniform(-300, 300, n)
    x = rng.normal(size=n) * 10.0 ** rng.uniform(-300, 300, n)
    y[:1000], x[:1000] = rng.uniform(-1, 1, 1000), rng.uniform(-1, 1, 1000)
    y[1000:1010], x[1000:1010] = 0.0, [1, -1, 2, -2, 1e-300, -1e-300, 5e-324, -5e-324, 3, -3]
    y[1005:1010] *= -1.0
    out = np.empty(n)
    _core.ik.atan2(y, x, out)
    exact = np.array([math.atan2(a, b) for a, b in zip(y.tolist(), x.tolist(), strict=True)])
    ulps = np.abs(out - exact) / np.spacing(np.abs(exact))
    assert ulps.max() <= 2.0
    assert (np.signbit(out) == np.signbit(exact)).all()


def _on_limits(n: int, seed: int, straightest: float = 1e-3) -> np.ndarray:
    """In-limit configurations on the wrist constraint, with joints exactly on limits.

    The elbow is at least ``straightest`` [rad] from straight (log-uniform).
    """
    rng = np.random.default_rng(seed)
    q = np.empty((n, 4))
    q[:, 0] = rng.uniform(LOWER[0], UPPER[0], n)
    q[:, 1] = rng.uniform(LOWER[1], UPPER[1], n)
    q[:, 2] = -np.exp(rng.uniform(math.log(straightest), math.log(-LOWER[2]), n))
    pick = rng.integers(0, 6, n)
    q[pick == 0, 0] = UPPER[0]
    q[pick == 1, 0] = LOWER[0]
    q[pick == 2, 1] = LOWER[1]
    q[pick == 3, 1] = UPPER[1]
    q[pick == 4, 2] = LOWER[2]
    q[:, 3] = -(q[:, 1] + q[:, 2])
    wrist_low = q[:, 3] < LOWER[3]
    q[wrist_low, 2] = LOWER[3] - q[wrist_low, 1]  # the wrist then sits on its lower limit
    q[wrist_low, 3] = -(q[wrist_low, 1] + q[wrist_low, 2])
    keep: np.ndarray = q[(q[:, 3] >= LOWER[3]) & (q[:, 3] <= UPPER[3]) & (q[:, 2] <= -straightest)]
    return keep


def test_fk_images_of_configurations_on_a_limit_are_solved(arm: ck.CucumberArm) -> None:
    q = _on_limits(200_000, 11, straightest=1e-5)
    assert q.shape[0] > 150_000
    solution = arm.ik(arm.tool_position(q))
    assert solution.all_ok, np.flatnonzero(~solution.ok)[:5]
    assert bool(arm.within_limits(solution.q).all())
    bent = q[:, 2] <= -1e-2
    assert float(solution.residual[bent].max()) <= 1e-12
    # Nearer straight the angles are sqrt(eps)-conditioned; a clip still keeps the tool
    # within the tolerance cap times the arm's reach.
    assert float(solution.residual.max()) <= LIMIT_TOLERANCE_MAX * sum(arm.lengths)


def test_every_ok_row_is_within_limits_exactly_and_equals_the_single_path(
    arm: ck.CucumberArm,
) -> None:
    issue = [0.4030296164491003, -0.7224978412421115, 0.05370359925245118]
    q = _on_limits(100_000, 12)
    rng = np.random.default_rng(13)
    targets = arm.tool_position(q + rng.normal(scale=1e-13, size=q.shape))
    targets = np.vstack([targets, issue])
    solution = arm.ik(targets)
    assert bool(arm.within_limits(solution.q[solution.ok]).all())
    assert solution.ok[-1] and solution.q[-1, 1] == 0.0
    for i in range(0, targets.shape[0], 997):
        one = arm.ik(targets[i])
        assert one.status == solution.status[i]
        np.testing.assert_array_equal(one.q, solution.q[i])


def test_q_near_of_the_wrong_shape_or_huge() -> None:
    arm = ck.CucumberArm()
    with pytest.raises(ck.ShapeError) as info:
        arm.ik(PAPER_TARGET, q_near=np.zeros((3, 4)))
    assert str(info.value).startswith("q_near")
    with pytest.raises(ck.ShapeError):
        arm.ik(np.tile(PAPER_TARGET, (2, 1)), q_near=np.zeros((5, 4)))
    expected = arm.ik(PAPER_TARGET)
    for huge in (1e154, 1e200, -1e300, 2.0**1000):
        for target in (PAPER_TARGET, [PAPER_TARGET]):
            solution = arm.ik(target, q_near=[huge] * 4)
            assert solution.all_ok
            np.testing.assert_array_equal(solution.q.reshape(4), expected.q)


def test_per_target_pitch_equals_each_scalar_pitch(arm: ck.CucumberArm) -> None:
    rng = np.random.default_rng(5)
    targets = rng.uniform((0.3, -0.5, 0.0), (0.9, 0.5, 0.9), (500, 3))
    pitches = rng.uniform(-0.5, 0.5, 500)
    batch = arm.ik(targets, pitch=pitches)
    assert np.shape(batch.pitch) == (500,)
    for i in range(0, 500, 7):
        one = arm.ik(targets[i], pitch=float(pitches[i]))
        assert one.status == batch.status[i]
        np.testing.assert_array_equal(one.q, batch.q[i])
    grid = arm.ik(targets.reshape(50, 10, 3), pitch=pitches[:10])  # broadcast over rows
    np.testing.assert_array_equal(grid.q[3], arm.ik(targets[30:40], pitch=pitches[:10]).q)
    with pytest.raises(ck.ShapeError, match=r"^pitch"):
        arm.ik(targets, pitch=pitches[:7])
    with pytest.raises(ck.NonFiniteError, match=r"^pitch"):
        arm.ik(targets, pitch=np.full(500, math.nan))


def test_solutions_own_their_data(arm: ck.CucumberArm) -> None:
    buffer = np.tile(PAPER_TARGET, (3, 1))
    solution = arm.ik(buffer)
    residual = solution.residual.copy()
    buffer[:] = 5.0
    np.testing.assert_array_equal(solution.target, np.tile(PAPER_TARGET, (3, 1)))
    np.testing.assert_array_equal(solution.residual, residual)
    single = arm.ik(PAPER_TARGET)
    other = arm.ik(PAPER_TARGET)
    assert single.status is not other.status
    for array in (single.status, single.q, single.target, solution.q, solution.status):
        with pytest.raises(ValueError, match=r"WRITEABLE|writeable|read-only"):
            array.setflags(write=True)
    assert arm.ik([2.0, 0.0, 0.0]).status == ck.IKStatus.OUT_OF_REACH
    assert other.status == ck.IKStatus.OK and single.ok


def test_statuses_by_name(arm: ck.CucumberArm) -> None:
    solution = arm.ik([PAPER_TARGET, [2.0, 0.0, 0.0], [math.nan, 0.0, 0.0]])
    assert solution.status_names.tolist() == ["OK", "OUT_OF_REACH", "NON_FINITE"]
    assert "OUT_OF_REACH" in repr(solution) and "NON_FINITE" in repr(solution)
    single = arm.ik(PAPER_TARGET)
    assert single.status_names == "OK" and "status=OK" in repr(single)
    assert arm.ik_all(PAPER_TARGET).status_names.tolist() == [
        "OK",
        "JOINT_LIMIT",
        "OUT_OF_REACH",
        "OUT_OF_REACH",
    ]


def test_ik_in_a_signal_handler_during_a_big_batch(arm: ck.CucumberArm) -> None:
    q = _on_limits(40_000, 14)
    targets = arm.tool_position(q)
    expected = arm.ik(targets)
    probe = np.array([0.55, -0.25, 0.8])
    probe_q = arm.ik(probe).q.copy()
    wrong: list[str] = []

    def handler(signum: int, frame: object) -> None:
        if not np.array_equal(arm.ik(probe).q, probe_q):
            wrong.append("handler")
        if not np.array_equal(arm.ik(targets[:100]).q, expected.q[:100]):
            wrong.append("handler batch")

    previous = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, 1e-3, 1e-3)
    try:
        for _ in range(20):
            solution = arm.ik(targets)
            if not np.array_equal(solution.q, expected.q, equal_nan=True):
                wrong.append("batch")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    assert not wrong, wrong[:5]


def test_solution_constructor_validates_and_copies() -> None:
    q = np.zeros((2, 4))
    solution = ck.IKSolution(np.zeros((2, 3)), q, np.zeros(2, dtype=np.int8))
    q[0, 0] = 1.0
    assert solution.q[0, 0] == 0.0 and solution.all_ok
    with pytest.raises(ck.InvalidArgumentError, match=r"^status"):
        ck.IKSolution(np.zeros((2, 3)), q, np.full(2, 9))
    with pytest.raises(AttributeError):
        solution.residual  # noqa: B018  (built without an arm)


@pytest.mark.parametrize("status", [np.array(0.5), np.array([True, False]), ["0", "1"], 2.7])
def test_solution_refuses_status_that_is_not_integer_codes(status: object) -> None:
    # A float, bool or string status was once rounded into a code: 0.5 became OK.
    with pytest.raises(ck.InvalidArgumentError, match=r"^status: expected integer IKStatus"):
        ck.IKSolution(np.zeros((2, 3)), np.zeros((2, 4)), status)


def test_solution_refuses_non_finite_or_complex_q_in_solved_rows() -> None:
    q = np.zeros((2, 4))
    q[1] = np.nan
    failed = np.array([0, 2], dtype=np.int8)
    assert np.isnan(ck.IKSolution(np.zeros((2, 3)), q, failed).q[1]).all()  # a failed row: NaN
    with pytest.raises(ck.NonFiniteError, match=r"^q: .*at index \(1,\)"):
        ck.IKSolution(np.zeros((2, 3)), q, np.zeros(2, dtype=np.int8))
    with pytest.raises(ck.InvalidArgumentError, match=r"^q: "):
        ck.IKSolution(np.zeros((2, 3)), q.astype(complex) + 1j, failed)
    with pytest.raises(ck.ShapeError, match=r"^q: "):
        ck.IKSolution(np.zeros((2, 3)), np.zeros(4), failed)


def test_the_target_recorded_is_the_one_solved_while_another_thread_writes(
    arm: ck.CucumberArm,
) -> None:
    """Issue 24 rel 5: the kernel read each target twice (to solve, to copy)."""
    import threading

    rng = np.random.default_rng(5)
    q = rng.uniform(LOWER, UPPER, (2, 4))
    q[:, 3] = -q[:, 1] - q[:, 2]
    a, b = (np.tile(p, (200_000, 1)) for p in arm.tool_position(q))
    buffer = a.copy()
    done = threading.Event()

    def flip() -> None:
        while not done.is_set():
            np.copyto(buffer, b)
            np.copyto(buffer, a)

    writer = threading.Thread(target=flip)
    writer.start()
    try:
        for _ in range(5):
            solution = arm.ik(buffer)
            ok = np.asarray(solution.ok)
            error = np.abs(arm.tool_position(solution.q[ok]) - solution.target[ok]).max()
            assert error < 1e-9
    finally:
        done.set()
        writer.join()


def test_unreachable_refuses_what_it_cannot_explain() -> None:
    # A solved solution got a made-up reason (the elbow's -33.48 deg "outside [-90, 0]"), an
    # empty one numpy's ValueError, anything else an AttributeError.
    solver = ck.CucumberArm().ik_solver
    solved = solver.solve(np.array([[0.7, 0.2, 0.67]]), 0.0)
    for unsolved_none in (solved, solved[0], solver.solve(np.empty((0, 3)), 0.0)):
        with pytest.raises(ck.InvalidArgumentError, match=r"^solution: .*unsolved target"):
            solver.unreachable(unsolved_none)
    with pytest.raises(ck.InvalidArgumentError, match=r"^solution: expected an IKSolution"):
        solver.unreachable("not a solution")  # type: ignore[arg-type]


def test_a_joint_limit_row_out_of_reach_is_explained_by_the_annulus() -> None:
    # A generic solution may say JOINT_LIMIT for a target out of reach: the paper's branch
    # without limits has no angles there (the reason read "waist = nan deg").
    solver = ck.CucumberArm().ik_solver
    claimed = ck.IKSolution(
        np.array([[5.0, 0.0, 0.0]]), np.full((1, 4), np.nan), np.array([ck.IKStatus.JOINT_LIMIT])
    )
    reason = str(solver.unreachable(claimed))
    assert "annulus" in reason and "nan" not in reason


def test_unreachable_leaves_the_warning_filters_alone() -> None:
    # It read a generic solution's deprecated pitch inside warnings.catch_warnings, which
    # changes the process's filters (every thread's) while it runs.
    seen: list[list[Any]] = []

    class Spy(ck.IKSolution):
        @property
        def pitch(self) -> Any:
            seen.append(list(warnings.filters))
            return 0.0

    before = list(warnings.filters)
    spy = Spy(np.array([[5.0, 0.0, 0.0]]), np.full((1, 4), np.nan), np.array([2]))
    assert "annulus" in str(ck.CucumberArm().ik_solver.unreachable(spy))
    assert all(filters == before for filters in seen)
    assert list(warnings.filters) == before
