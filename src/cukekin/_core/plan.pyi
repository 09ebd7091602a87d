from typing import Annotated

import numpy
from numpy.typing import NDArray

import cukekin._core.col


def plan_path(checker: cukekin._core.col.Checker, start: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], goal: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], limit_lower: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], limit_upper: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], lower: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], upper: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], weights: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], margin: float, self_collision: bool, seed: int, step: float, shortcuts: int, search_seconds: float, seconds: float, lazy: bool) -> tuple[int, NDArray[numpy.float64], NDArray[numpy.float64], tuple[float, float, float, float, int, int, int, bool]]:
    """
    RRT-Connect from start to goal (n,) in the box [lower, upper], then shortcuts: (status 0 solved / 1 no path / 2 cancelled / 3 unverified / 4 start collides / 5 goal collides / 6 an end outside [limit_lower, limit_upper] or +-1e6, path (K, n), refused (R, n), (first_solution, seconds, shortcut_seconds, verify_seconds, iterations, checks, nodes, verified)). weights (arm_count + pair_count, n): the sweep bounds; lazy: the trees check nodes only and a path's segments are proven once found.
    """
