"""
The cucumber arm's closed-form IK: the compiled kernel behind cukekin.CucumberArm.ik.
"""

from collections.abc import Callable, Sequence
from typing import Annotated

import numpy
import numpy.typing
from numpy.typing import NDArray


STATUS_OK: int = 0

STATUS_SINGULAR: int = 1

STATUS_OUT_OF_REACH: int = 2

STATUS_JOINT_LIMIT: int = 3

STATUS_NON_FINITE: int = 4

LIMIT_TOLERANCE: float = 3.552713678800501e-15

LIMIT_TOLERANCE_MAX: float = 9.313225746154785e-10

REACH_TOLERANCE: float = 1.7763568394002505e-15

class PointState:
    """
    What a Solver's point function holds: the Solver, the result class, its FK.
    """

class Solver:
    """Closed-form IK of one geometry (lengths [m], limits [rad])."""

    def __init__(self, l1: float, l2: float, l3: float, l4: float, lower: Sequence[float], upper: Sequence[float]) -> None: ...

    def solve(self, target: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], pitch: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], q_near: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)] | None, q: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu')], status: Annotated[NDArray[numpy.int8], dict(shape=(None,), order='C', device='cpu')], target_copy: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu')] | None) -> None:
        """
        Solve rows of target (n, 3) [m] into q (n, 4) [rad] and status (n,); pitch and q_near
        hold one row for all or one per row; with q_near the nearest valid branch is chosen.
        target_copy (n, 3), if given, receives a copy of target in the same pass.
        """

    def solve_all(self, target: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], pitch: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], q: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')], status: Annotated[NDArray[numpy.int8], dict(shape=(None, None), order='C', device='cpu')]) -> None:
        """Every branch: q (n, 4, 4) [rad] (branch, joint) and status (n, 4)."""

    def point_function(self, cls: type, fk_position: object) -> Callable[[object, object], object | None]:
        """
        The one-target entry: point(target, pitch), a builtin function that returns a new
        instance of cls (an IKSolution class: its slots set as _fill sets them, fk_position
        its residual's FK) for a target given plainly and a finite float (or exact int)
        pitch, the batch's row bits; None for any other target or pitch.
        """

    def solve_plain(self, target: object | None, pitch: object | None) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int8]] | None:
        """
        A batch given plainly (a C-contiguous float64 array of shape (..., 3), one row or
        more) and a finite float pitch, in one call: (target, q, status), new read-only
        arrays of shapes (..., 3) [m], (..., 4) [rad] and (...), the rows of solve; None for
        any other target or pitch.
        """

def atan2(y: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], x: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu')]) -> None:
    """The kernel's polynomial atan2 [rad], for its accuracy test."""

def worker_count() -> int:
    """Threads a batch is split over."""

def parallel_rows(out: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu')], fail_row: int) -> None:
    """
    Writes each row's index into out over worker_count() threads, row fail_row throwing (the test of parallel_for's exception path).
    """
