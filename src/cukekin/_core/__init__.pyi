"""
The compiled core of cukekin (C++ on Pinocchio and coal), one submodule per family.
"""

from cukekin._core import (
    col as col,
    ik as ik,
    kin as kin,
    motion as motion,
    plan as plan,
    robot as robot
)


def simd_path() -> str:
    """The SIMD path the compiled kernels run: 'avx512', 'avx2' or 'scalar'."""

def simd_cpu() -> str:
    """The widest SIMD path this CPU supports."""
