"""
Batched kinematics and numerical IK of any Pinocchio model (Pinocchio's C++ library).
"""

from collections.abc import Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray


PINOCCHIO_VERSION: str = '4.1.0'

IK_TOLERANCE: float = 1e-12

IK_DAMPING: float = 1e-12

IK_MAX_ITERATIONS: int = 30

IK_RESTARTS: int = 50

IK_SEED_BANK: int = 4096

SEED_BANK_STARTS: int = 16

class IKOptions:
    """The numerical IK's options (src/core/pinocchio/arm.hpp)."""

    def __init__(self) -> None: ...

    @property
    def weights(self) -> list[float]:
        """Six weights of the error rows [v; w]."""

    @weights.setter
    def weights(self, arg: Sequence[float], /) -> None: ...

    @property
    def tolerance(self) -> float:
        """On the weighted error norm [m, rad]."""

    @tolerance.setter
    def tolerance(self, arg: float, /) -> None: ...

    @property
    def damping(self) -> float:
        """Floor of the LM damping."""

    @damping.setter
    def damping(self, arg: float, /) -> None: ...

    @property
    def max_iterations(self) -> int:
        """Iterations per start."""

    @max_iterations.setter
    def max_iterations(self, arg: int, /) -> None: ...

    @property
    def restarts(self) -> int:
        """Random starts after the first."""

    @restarts.setter
    def restarts(self, arg: int, /) -> None: ...

    @property
    def seed(self) -> int:
        """Seed of the random starts and of the seed bank."""

    @seed.setter
    def seed(self, arg: int, /) -> None: ...

    @property
    def seed_bank(self) -> int:
        """
        Configurations in the seed bank whose nearest poses start a target (0: none).
        """

    @seed_bank.setter
    def seed_bank(self, arg: int, /) -> None: ...

class Geometry:
    """
    The arm's collision shapes that its Robot keeps (Robot.keep_geometry): read-only, shared by every CollisionChecker of the arm. The arrays are new copies.
    """

    @property
    def count(self) -> int: ...

    @property
    def names(self) -> list[str]: ...

    @property
    def links(self) -> list[str]: ...

    @property
    def kinds(self) -> NDArray[numpy.int32]:
        """Shape codes (n,) (_core.col.SHAPE_...)."""

    @property
    def params(self) -> NDArray[numpy.float64]:
        """Sizes [m] (n, 3); a mesh's: its vertex and triangle counts, 0."""

    @property
    def placements(self) -> NDArray[numpy.float64]:
        """
        Shape-to-joint placements (n, 12): the rotation row-major, the translation.
        """

    @property
    def joints(self) -> NDArray[numpy.int32]:
        """Pinocchio joint indices (n,)."""

    @property
    def vertices(self) -> NDArray[numpy.float64]:
        """The mesh shapes' vertices [m] (V, 3), in the order of the mesh shapes."""

    @property
    def triangles(self) -> NDArray[numpy.int32]:
        """Their triangles (T, 3), vertex indices within their mesh."""

    @property
    def inner_balls(self) -> list[list[float]] | None:
        """
        The links' inner balls (rows x, y, z, radius [m] per shape, in its frame) that the arm's first CollisionChecker computed and every later one reuses; None before.
        """

class Robot:
    """
    A Pinocchio model held in C++ (read-only, shared by threads): the one copy that the kinematics, the numerical IK and the collision Checker share.
    """

    @staticmethod
    def from_urdf_xml(xml: str, mimic: bool = True) -> Robot:
        """
        Parse URDF text with pinocchio::urdf::buildModelFromXML (mimic: honour <mimic>).
        """

    @staticmethod
    def from_serialized(text: str) -> Robot:
        """
        Load the text of pinocchio.Model.saveToString() (a model built in Python).
        """

    def geometry(self, key: str) -> Geometry | None:
        """The collision geometry kept under key, or None."""

    def keep_geometry(self, key: str, names: Sequence[str], links: Sequence[str], kinds: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], params: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], placements: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], joints: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], vertices: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], triangles: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)]) -> Geometry:
        """
        Keep the arm's collision shapes under key (names, links, kinds, joints (n,), params (n, 3), placements (n, 12), vertices (V, 3), triangles (T, 3)) unless some are kept there already; returns the Geometry kept (the first wins). ValueError for sizes that do not fit or a joint that is not the model's.
        """

    @property
    def nq(self) -> int: ...

    @property
    def nv(self) -> int: ...

    def frame_names(self) -> list[str]: ...

    def has_chain(self, frame: int) -> bool:
        """
        Whether fk and jacobian of the frame run the chain kernels, not Pinocchio's.
        """

    def joint_names(self) -> list[str]: ...

    def lower(self) -> list[float]: ...

    def upper(self) -> list[float]: ...

    def velocity_limit(self) -> list[float]: ...

    def neutral(self) -> list[float]: ...

    def bounded(self) -> list[int]: ...

    def joint_reads(self) -> list[tuple[str, int, int, float, float]]:
        """
        Per joint, the universe first: (the shortname of its motion, a mimic joint's that of the joint it copies; its first q entry; how many; scaling; offset): the joint's value is scaling * q[first] + offset.
        """

    def fk(self, frame: int, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu')]) -> int:
        """
        Frame-to-base transforms of n configurations into out (n, 4, 4); returns the first row of q holding a NaN or an infinity, or -1.
        """

    def jacobian(self, frame: int, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu')]) -> int:
        """
        LOCAL_WORLD_ALIGNED frame Jacobians (rows [v; w]) into out (n, 6, nv); returns the first row of q holding a NaN or an infinity, or -1.
        """

    def fk1(self, frame: int, q: object | None) -> NDArray[numpy.float64] | None:
        """
        One transform (4, 4) of a plain q (nq,); None if q is not plain or not finite.
        """

    def jacobian1(self, frame: int, q: object | None) -> NDArray[numpy.float64] | None:
        """
        One Jacobian (6, nv) of a plain q (nq,); None if q is not plain or not finite.
        """

    def ik(self, frame: int, targets: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], pose: bool, seeds: object | None, options: IKOptions, eq_a: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], eq_b: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], q_out: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu')], status: Annotated[NDArray[numpy.int8], dict(order='C', device='cpu')], error: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu')], iterations: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu')], attempts: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu')]) -> None:
        """
        Batched Levenberg-Marquardt IK with options (an IKOptions) into q_out (n, nq),
        status, error, iterations, attempts (n); pose: targets are (n, 4, 4), else (n, 3).
        """
