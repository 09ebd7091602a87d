"""
Compiled forward kinematics, Jacobians and cycloidal trajectories of cukekin.
"""

from collections.abc import Sequence
from typing import Annotated, overload

import numpy
from numpy.typing import NDArray


SINCOS_VECTOR_BOUND: float = 1048576.0

STREAM_BYTES: int = 8388608

def streams_into(out: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu')]) -> bool:
    """
    Whether a batch kernel writes out with streaming stores: at least STREAM_BYTES, and memory written before (a fresh array takes ordinary stores; common/stream.hpp).
    """

def output(shape: Sequence[int]) -> NDArray[numpy.float64]:
    """
    An uninitialised C-contiguous float64 array of shape on the output pool's memory (mapped 2 MB aligned, huge-page eligible; given back to the pool when its last view dies). MemoryError when the system has no memory for it.
    """

def output_pool() -> tuple[int, int, int]:
    """
    The output pool's kept blocks, their bytes and its cap [bytes] (CUKEKIN_OUTPUT_CACHE_MB, read at each call).
    """

OUTPUT_POOL_ENTRIES: int = 8

OUTPUT_ALIGN: int = 2097152

class CucumberKernel:
    """The cucumber arm's closed-form FK and Jacobian (lengths l1..l4 [m])."""

    def __init__(self, l1: float, l2: float, l3: float, l4: float) -> None: ...

    def fk(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')]) -> int:
        """
        Transforms of q (rows, 4) [rad] into out (rows, 4, 4); the first non-finite row of q, or -1.
        """

    def position(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu')]) -> int:
        """
        Tool positions of q (rows, 4) [rad] into out (rows, 3) [m]; the first non-finite row, or -1.
        """

    def jacobian(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')]) -> int:
        """
        Jacobians of q (rows, 4) [rad] into out (rows, 6, 4); the first non-finite row, or -1.
        """

    def fk1(self, q: object | None) -> NDArray[numpy.float64] | None:
        """
        One transform (4, 4) of a plain q; None if q is not plain or not finite.
        """

    def position1(self, q: object | None) -> NDArray[numpy.float64] | None:
        """One tool position (3,) [m] of a plain q, else None."""

    def jacobian1(self, q: object | None) -> NDArray[numpy.float64] | None:
        """One Jacobian (6, 4) of a plain q, else None."""

class DHKernel:
    """FK and Jacobian of a revolute D-H chain, standard or modified."""

    def __init__(self, modified: bool, a: Sequence[float], d: Sequence[float], cos_alpha: Sequence[float], sin_alpha: Sequence[float], cos_theta: Sequence[float], sin_theta: Sequence[float], base: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], tool: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)]) -> None: ...

    @property
    def n(self) -> int: ...

    def fk(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')]) -> int:
        """
        Transforms of q (rows, n) [rad] into out (rows, 4, 4); the first non-finite row, or -1.
        """

    def jacobian(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')]) -> int:
        """
        Jacobians of q (rows, n) [rad] into out (rows, 6, n); the first non-finite row, or -1.
        """

    def fk1(self, q: object | None) -> NDArray[numpy.float64] | None:
        """
        One transform (4, 4) of a plain q (n,); None if not plain or not finite.
        """

    def jacobian1(self, q: object | None) -> NDArray[numpy.float64] | None:
        """One Jacobian (6, n) of a plain q (n,), else None."""

@overload
def cycloid(t: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], t0: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], duration: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], q0: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], step: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], qf: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], rate: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], accel: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], q: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')], dq: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')], ddq: Annotated[NDArray[numpy.float64], dict(shape=(None, None, None), order='C', device='cpu')]) -> None:
    """
    Cycloidal samples of B moves x J joints at N times into (B, J, N) outputs.
    """

@overload
def cycloid(t: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], t0: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], duration: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], q0: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], step: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], qf: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], rate: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], accel: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='C', device='cpu', writable=False)], q: Annotated[NDArray[numpy.float32], dict(shape=(None, None, None), order='C', device='cpu')], dq: Annotated[NDArray[numpy.float32], dict(shape=(None, None, None), order='C', device='cpu')], ddq: Annotated[NDArray[numpy.float32], dict(shape=(None, None, None), order='C', device='cpu')]) -> None: ...
