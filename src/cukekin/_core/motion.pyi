"""
Compiled time-optimal motions of cukekin: via-point plans, paths, retargets.
"""

from collections.abc import Callable
from typing import Annotated

import numpy
from numpy.typing import NDArray


PLAN_OK: int = 0

PLAN_INFEASIBLE: int = 1

PLAN_TOO_LONG: int = 2

PLAN_NO_SCALE: int = 3

PLAN_OVERFLOW: int = 4

PLAN_STOPPED: int = 5

def via_plan(knots: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], vmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], amax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], jmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None, period: float, grid_points: int, max_samples: float) -> tuple[int, NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64]]:
    """
    Time-optimal motion along the clamped cubic spline through knots (K, J), on the clock: (status, q, dq, ddq (N, J), the knots' passage times (K,)); a PLAN_* status.
    """

def path_plan(s: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], q_s: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], q_ss: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], vmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], amax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], jmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None, period: float, max_samples: float, joints: Callable[[NDArray[numpy.float64]], tuple[NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64]]]) -> tuple[int, NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64]]:
    """
    Time-optimal motion along a path given on the grid s (N,) by dq/ds and d2q/ds2 (N, J), on the clock; joints(s) -> (q, q_s, q_ss) gives the path at the samples: (status, s (n,), q, dq, ddq (n, J)); a PLAN_* status.
    """

def stop_profiles(q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], dq: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], ddq: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], goal: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], vmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], amax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], jmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], period: float, max_samples: float) -> tuple[int, NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64]]:
    """
    Every joint on its time-optimal jerk-limited stop at goal (J,), sampled on the clock: (status, q, dq, ddq (N, J)); a PLAN_* status.
    """
