"""Review (rev-ik3): an IK result's arrays cannot be made writable again through ``.base``.

A read-only view of an array that owns its data is only half sealed: the owner, reached
through ``view.base``, takes ``setflags(write=True)`` and then writes through every view
of it, the cached residual (the result's own certificate) included. Every array an IK
result hands out, however it was made (the closed form's one-target builtin, its plain
batch, its general path, the constructor, a row, a pickled copy, every branch), must end
its ``.base`` chain in an immutable owner.
"""

from __future__ import annotations

import copy
import pickle
from collections.abc import Callable

import numpy as np
import pytest

import cukekin as ck
from cukekin.model._ik_solution import IKSolution

ARM = ck.CucumberArm()
Q0 = np.array([0.2, 0.5, 0.6, -0.9])
TARGET = [float(v) for v in ARM.tool_position(Q0)]
PITCH = float(Q0[1:].sum())
FAR = [5.0, 0.0, 0.0]


def _reopenable(array: np.ndarray) -> list[str]:
    """The arrays along ``array``'s ``.base`` chain that take ``setflags(write=True)``."""
    found = []
    link: object = array
    depth = 0
    while isinstance(link, np.ndarray):
        if not link.flags.writeable:
            try:
                link.setflags(write=True)
            except ValueError:
                pass
            else:
                link.setflags(write=False)
                found.append(f"base^{depth} {link.shape}")
        else:
            found.append(f"base^{depth} {link.shape} (writable)")
        link = link.base
        depth += 1
    return found


SOLUTIONS: dict[str, Callable[[], IKSolution]] = {
    "point builtin": lambda: ARM.ik(TARGET, pitch=PITCH),
    "point builtin, failed": lambda: ARM.ik(FAR),
    "general single (int target)": lambda: ARM.ik([0, 0, 1]),
    "general single (q_near)": lambda: ARM.ik(TARGET, pitch=PITCH, q_near=Q0),
    "plain batch": lambda: ARM.ik(np.array([TARGET, FAR]), pitch=PITCH),
    "general batch (q_near)": lambda: ARM.ik(np.array([TARGET, FAR]), pitch=PITCH, q_near=Q0),
    "general batch (list)": lambda: ARM.ik([TARGET, FAR], pitch=PITCH),
    "every branch": lambda: ARM.ik_all(np.array([TARGET, FAR]), pitch=PITCH),
    "constructor batch": lambda: IKSolution(
        np.zeros((2, 3)), np.zeros((2, 4)), np.zeros(2, np.int8), 0.0, ARM.tool_position
    ),
    "constructor single": lambda: IKSolution(
        (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 0, 0.0, ARM.tool_position
    ),
    "row of a batch": lambda: ARM.ik(np.array([TARGET, FAR]), pitch=PITCH)[0],
    "pickled point": lambda: pickle.loads(pickle.dumps(ARM.ik(TARGET, pitch=PITCH))),
    "deep-copied batch": lambda: copy.deepcopy(ARM.ik(np.array([TARGET, FAR]), pitch=PITCH)),
}
_DH = ck.Arm(ARM.dh)


def _numeric() -> IKSolution:
    return ck.solve_ik(_DH, np.array([TARGET, FAR]), max_iterations=5, restarts=1)


SOLUTIONS["numeric"] = _numeric
SOLUTIONS["numeric row"] = lambda: _numeric()[0]
SOLUTIONS["numeric pickled"] = lambda: pickle.loads(pickle.dumps(_numeric()))
ATTRIBUTES = ["target", "q", "status", "residual"]
NUMERIC_ATTRIBUTES = ["error", "iterations", "attempts", "residual"]


@pytest.mark.parametrize("attribute", ATTRIBUTES)
@pytest.mark.parametrize("made", list(SOLUTIONS))
def test_no_array_of_a_result_can_be_reopened(made: str, attribute: str) -> None:
    solution = SOLUTIONS[made]()
    array = getattr(solution, attribute)
    assert not array.flags.writeable
    assert _reopenable(array) == []


@pytest.mark.parametrize("made", ["point builtin", "plain batch", "general batch (q_near)"])
def test_the_cached_residual_cannot_be_rewritten(made: str) -> None:
    solution = SOLUTIONS[made]()
    before = solution.residual.copy()
    link: object = solution.residual
    while isinstance(link, np.ndarray):  # every owner along the chain: none takes a write
        with pytest.raises(ValueError, match="WRITEABLE"):
            link.setflags(write=True)
        link = link.base
    np.testing.assert_array_equal(solution.residual, before)


def test_sealed_arrays_keep_values_shapes_and_dtypes() -> None:
    one = ARM.ik(TARGET, pitch=PITCH)
    assert one.q.shape == (4,) and one.q.dtype == np.float64
    assert one.status.shape == () and one.status.dtype == np.int8
    assert one.target.tolist() == TARGET
    assert one.residual.shape == () and float(one.residual) < 1e-12
    batch = ARM.ik(np.zeros((0, 3)))
    assert batch.q.shape == (0, 4) and batch.residual.shape == (0,)
    assert _reopenable(batch.q) == [] and _reopenable(batch.residual) == []


@pytest.mark.parametrize("attribute", NUMERIC_ATTRIBUTES)
@pytest.mark.parametrize("made", ["numeric", "numeric row", "numeric pickled"])
def test_no_array_of_a_numeric_result_can_be_reopened(made: str, attribute: str) -> None:
    """The error per target is the numerical result's certificate (its residual)."""
    solution = SOLUTIONS[made]()
    array = getattr(solution, attribute)
    assert not array.flags.writeable
    assert _reopenable(array) == []
