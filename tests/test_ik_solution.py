"""IKSolution and IKStatus: the codes are the core's, rows by index, sealed through pickle."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import cukekin as ck
from cukekin import _ik_core


def test_status_codes_are_the_cores() -> None:
    exported = {k[7:]: getattr(_ik_core, k) for k in dir(_ik_core) if k.startswith("STATUS_")}
    assert {code.name: int(code) for code in ck.IKStatus} == exported


def test_len_and_rows_of_a_batch(arm: ck.CucumberArm) -> None:
    targets = np.array([[0.7, 0.2, 0.67], [5.0, 0.0, 0.0], [0.6, -0.1, 0.7]])
    solution = arm.ik(targets)
    assert len(solution) == 3
    for k in range(3):
        row = solution[k]
        assert type(row) is ck.IKSolution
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
        solution[0.5]
    with pytest.raises(ck.InvalidArgumentError, match=r"^index"):
        solution[True]
    with pytest.raises(TypeError, match="single target"):
        len(arm.ik([0.7, 0.2, 0.67]))


def test_repr_names_its_class(arm: ck.CucumberArm) -> None:
    assert repr(arm.ik([0.7, 0.2, 0.67])).startswith("IKSolution(status=OK")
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
        ck.solve_ik(arm, [[5.0, 0.0, 0.0], [0.7, 0.2, 0.67]], restarts=1),
    ):
        data = pickle.dumps(solution) if clone is pickle.loads else solution
        again = clone(data)  # type: ignore[operator]
        assert type(again) is type(solution) and _readonly(again)
        np.testing.assert_array_equal(again.q, solution.q)
        np.testing.assert_array_equal(again.status, solution.status)
        np.testing.assert_array_equal(again.residual, solution.residual)
        with pytest.raises(ValueError, match="read-only"):
            again.status[...] = 0


def test_numeric_rows_keep_their_effort(arm: ck.CucumberArm) -> None:
    solution = ck.solve_ik(arm, [[5.0, 0.0, 0.0], [0.7, 0.2, 0.67]], restarts=2)
    row = solution[0]
    assert type(row) is ck.NumericIKSolution
    assert row.attempts == solution.attempts[0] == 3
    assert row.iterations == solution.iterations[0] and row.error == solution.error[0]
