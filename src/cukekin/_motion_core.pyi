"""
Compiled time-optimal motions of cukekin: via-point plans and retargets.
"""

from typing import Annotated

import numpy
from numpy.typing import NDArray


PLAN_OK: int = 0

PLAN_INFEASIBLE: int = 1

PLAN_TOO_LONG: int = 2

PLAN_NO_SCALE: int = 3

PLAN_OVERFLOW: int = 4

def via_plan(knots: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], vmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], amax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], jmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)] | None, period: float, grid_points: int, max_samples: float) -> tuple[int, NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64]]:
    """
    Time-optimal motion along the clamped cubic spline through knots (K, J), on the clock: (status, q, dq, ddq (N, J), the knots' passage times (K,)); a PLAN_* status.
    """

def stop_profiles(q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], dq: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], ddq: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], goal: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], vmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], amax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], jmax: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], period: float, max_samples: float) -> tuple[int, NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64]]:
    """
    Every joint on its time-optimal jerk-limited stop at goal (J,), sampled on the clock: (status, q, dq, ddq (N, J)); a PLAN_* status.
    """
