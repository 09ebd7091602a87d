"""IKSolution and IKStatus: the codes are the core's, rows by index, sealed through pickle."""

from __future__ import annotations

import copy
import pickle
from typing import Any

import numpy as np
import pytest

import cukekin as ck
from cukekin import _core


def test_status_codes_are_the_cores() -> None:
    exported = {k[7:]: getattr(_core.ik, k) for k in dir(_core.ik) if k.startswith("STATUS_")}
    assert {code.name: int(code) for code in ck.IKStatus} == exported


def test_len_and_rows_of_a_batch(arm: ck.CucumberArm) -> None:
    targets = np.array([[0.7, 0.2, 0.67], [5.0, 0.0, 0.0], [0.6, -0.1, 0.7]])
    solution = arm.ik(targets)
    assert len(solution) == 3
    for k in range(3):
        row = solution[k]
        assert type(row) is ck.CucumberIKSolution
        np.testing.assert_array_equal(row.q, solution.q[k])
        np.testing.assert_array_equal(row.target, targets[k])
        assert row.status == solution.status[k]
        assert row.residual == solution.residual[k] or np.isnan(row.residual)
    assert solution[-1].status == solution.status[2]
    assert [int(r.status) for r in solution] == solution.status.tolist()  # iteration stops


def test_rows_of_a_2d_batch_are_1d_batches(arm: ck.CucumberArm) -> None:
    solution = arm.ik(np.tile([0.7, 0.2, 0.67], (2, 5, 1)))
    assert len(solution) == 2 and len(solution[1]) == 5
    assert solution[1].q.shape == (5, 4)


def test_bad_indices_name_the_argument(arm: ck.CucumberArm) -> None:
    solution = arm.ik(np.array([[0.7, 0.2, 0.67], [0.6, -0.1, 0.7]]))
    with pytest.raises(ck.BatchIndexError, match=r"^index: expected an integer in \[-2, 2\)"):
        solution[2]
    with pytest.raises(IndexError):  # the protocol's exception too
        solution[-3]
    with pytest.raises(ck.InvalidArgumentError, match=r"^index"):
        solution[0.5]  # type: ignore[index]
    with pytest.raises(ck.InvalidArgumentError, match=r"^index"):
        solution[True]
    with pytest.raises(TypeError, match="single target"):
        len(arm.ik([0.7, 0.2, 0.67]))


def test_repr_names_its_class(arm: ck.CucumberArm) -> None:
    assert repr(arm.ik([0.7, 0.2, 0.67])).startswith("CucumberIKSolution(status=OK")
    numeric = ck.solve_ik(arm, [0.7, 0.2, 0.67])
    assert repr(numeric).startswith("NumericIKSolution(status=")
    assert repr(ck.solve_ik(arm, [[0.7, 0.2, 0.67]])).startswith("NumericIKSolution(status=[")


def _readonly(solution: ck.IKSolution) -> bool:
    return not any(a.flags.writeable for a in (solution.q, solution.status, solution.target))


@pytest.mark.parametrize("clone", [pickle.loads, copy.deepcopy], ids=["pickle", "deepcopy"])
def test_pickle_and_deepcopy_stay_sealed(arm: ck.CucumberArm, clone: object) -> None:
    for solution in (
        arm.ik([[5.0, 0.0, 0.0], [0.7, 0.2, 0.67]]),
        arm.ik([0.7, 0.2, 0.67]),
        arm.ik([[5.0, 0.0, 0.0], [0.7, 0.2, 0.67]])[1],  # a row: a 0-d batch
        ck.solve_ik(arm, [[5.0, 0.0, 0.0], [0.7, 0.2, 0.67]], restarts=1),
    ):
        data = pickle.dumps(solution) if clone is pickle.loads else solution
        again = clone(data)  # type: ignore[operator]
        assert type(again) is type(solution) and _readonly(again)
        # The same form: one target's stays one target's (it came back a 0-d batch).
        assert repr(again) == repr(solution) and again._pitch == solution._pitch
        assert again.status.shape == solution.status.shape
        np.testing.assert_array_equal(again.q, solution.q)
        np.testing.assert_array_equal(again.status, solution.status)
        np.testing.assert_array_equal(again.residual, solution.residual)
        with pytest.raises(ValueError, match="read-only"):
            again.status[...] = 0


def test_numeric_rows_keep_their_effort(arm: ck.CucumberArm) -> None:
    # Out of reach but inside the reach bound: every start runs.
    solution = ck.solve_ik(arm, [[0.95, 0.0, 0.27], [0.7, 0.2, 0.67]], restarts=2)
    row = solution[0]
    assert type(row) is ck.NumericIKSolution
    assert row.attempts == solution.attempts[0] == 3
    assert row.iterations == solution.iterations[0] and row.error == solution.error[0]


# The review of 18 Dec: a caller's arrays are copied and checked, however sealed they look.
def _sealed_view(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    view = array.view()
    view.flags.writeable = False
    return view


def test_a_callers_read_only_arrays_are_checked_and_copied() -> None:
    status = _sealed_view(np.zeros(1, np.int8))
    with pytest.raises(ck.NonFiniteError, match=r"^q: "):
        ck.IKSolution(np.zeros((1, 3)), _sealed_view(np.full((1, 4), np.nan)), status)
    owner = np.zeros((1, 4))
    solution = ck.IKSolution(np.zeros((1, 3)), _sealed_view(owner), status.copy())
    owner.flags.writeable = True
    owner[0] = np.nan
    assert np.isfinite(solution.q).all() and not np.shares_memory(solution.q, owner)


def test_the_one_target_form_checks_its_numbers() -> None:
    with pytest.raises(ck.NonFiniteError, match=r"^q: "):
        ck.IKSolution((0.1, 0.2, 0.3), (float("nan"),) * 4, 0, 0.0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^status: "):
        ck.IKSolution(("a", "b", "c"), (1.0, 2.0, 3.0, 4.0), 0, 0.0)
    unsolved = ck.IKSolution(
        (0.1, 0.2, 0.3), (float("nan"),) * 4, int(ck.IKStatus.OUT_OF_REACH), 0.0
    )
    assert not unsolved.all_ok


def test_pitch_and_target_must_fit_the_batch() -> None:
    q, status = np.zeros((2, 4)), np.zeros(2, np.int8)
    with pytest.raises(ck.ShapeError, match=r"^target: "):
        ck.IKSolution(np.zeros((5, 3)), q, status)
    with pytest.raises(ck.ShapeError, match=r"^pitch: "):
        ck.IKSolution(np.zeros((2, 3)), q, status, pitch=np.zeros(1))
    with pytest.raises(ck.NonFiniteError, match=r"^pitch: "):
        ck.IKSolution(np.zeros((2, 3)), q, status, pitch=np.array([0.0, np.nan]))


def test_ok_is_read_only() -> None:
    arm = ck.CucumberArm()
    for solution in (arm.ik([0.7, 0.2, 0.67]), arm.ik([[0.7, 0.2, 0.67], [5.0, 0.0, 0.0]])):
        with pytest.raises(ValueError, match="read-only"):
            np.asarray(solution.ok)[...] = False


@pytest.mark.parametrize("arm", [None, "arm", 3, object()])
def test_solve_ik_names_an_arm_that_is_none(arm: object) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm: expected a cukekin\.Arm"):
        ck.solve_ik(arm, [0.1, 0.1, 0.1])  # type: ignore[arg-type]


def test_a_numpy_zero_is_the_default() -> None:
    arm = ck.CucumberArm()
    target = [0.7, 0.2, 0.67]
    zero: Any = np.int64(0)  # what a loop over np.arange hands over
    assert arm.ik(target, seed=zero).all_ok
    general = ck.Arm(arm.dh)
    small_zero: Any = np.uint8(0)
    assert general.ik(target, pitch=np.float32(0.0), seed=small_zero).status.shape == ()
