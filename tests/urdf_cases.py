"""Random URDF chains for property tests (hypothesis strategies)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import strategies as st

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")


def _vector(draw: Any, low: float, high: float) -> list[float]:
    return [draw(st.floats(low, high)) for _ in range(3)]


@st.composite
def random_urdfs(draw: Any) -> str:
    """A serial chain of 1-6 joints of Pinocchio's URDF joint types, ending in link 'tool'."""
    count = draw(st.integers(1, 6))
    links = ['<link name="base"/>']
    joints = []
    parent = "base"
    for k in range(count):
        kind = draw(st.sampled_from(JOINT_TYPES))
        child = "tool" if k == count - 1 else f"link{k}"
        links.append(f'<link name="{child}"/>')
        xyz, rpy = _vector(draw, -0.5, 0.5), _vector(draw, -math.pi, math.pi)
        axis = np.array(_vector(draw, -1.0, 1.0))
        axis = axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 0.1 else np.array([0.0, 0, 1])
        axis_text = " ".join(repr(float(v)) for v in axis)
        lower = draw(st.floats(-3.0, 0.0))
        upper = lower + draw(st.floats(0.1, 3.0))
        limit = (
            f'<limit lower="{lower!r}" upper="{upper!r}" effort="1" velocity="2"/>'
            if kind in ("revolute", "prismatic")
            else ""
        )
        joints.append(
            f'<joint name="j{k}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{" ".join(map(repr, xyz))}" '
            f'rpy="{" ".join(map(repr, rpy))}"/><axis xyz="{axis_text}"/>'
            f"{limit}</joint>"
        )
        parent = child
    return f'<robot name="random">{"".join(links)}{"".join(joints)}</robot>'
