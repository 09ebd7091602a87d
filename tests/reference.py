"""Independent reference kinematics for the tests: a plain D-H matrix product."""

from __future__ import annotations

import math

import numpy as np

import cukekin as ck


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def dh_product(table: ck.DHTable, q: np.ndarray) -> np.ndarray:
    """Base-to-tool transform by multiplying the link matrices one by one."""
    m = table.transform_dh0_to_base.copy()
    for link, qi in zip(table.links, q, strict=True):
        theta = float(qi) + link.theta
        if table.convention == "standard":
            m = m @ rot_z(theta) @ trans(0, 0, link.d) @ trans(link.a, 0, 0) @ rot_x(link.alpha)
        else:
            m = m @ rot_x(link.alpha) @ trans(link.a, 0, 0) @ rot_z(theta) @ trans(0, 0, link.d)
    return m @ table.transform_tool_to_dhn


def to_modified(table: ck.DHTable) -> ck.DHTable:
    """The same arm in Craig's modified convention (Tx, Rx commute)."""
    assert table.convention == "standard"
    links = table.links
    out = []
    for i, link in enumerate(links):
        prev_a = links[i - 1].a if i else 0.0
        prev_alpha = links[i - 1].alpha if i else 0.0
        out.append(
            ck.DHLink(
                a=prev_a,
                alpha=prev_alpha,
                d=link.d,
                theta=link.theta,
                lower=link.lower,
                upper=link.upper,
                name=link.name,
            )
        )
    last = links[-1]
    tool = trans(last.a, 0, 0) @ rot_x(last.alpha) @ table.transform_tool_to_dhn
    return ck.DHTable(tuple(out), "modified", base=table.transform_dh0_to_base, tool=tool)


def random_transform(rng: np.random.Generator) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    m = np.eye(4)
    m[:3, :3] = q
    m[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    return m


def random_table(
    rng: np.random.Generator, n: int, convention: str = "standard", base_tool: bool = True
) -> ck.DHTable:
    links = tuple(
        ck.DHLink(
            a=float(rng.uniform(-0.5, 0.5)),
            alpha=float(rng.choice([0.0, math.pi / 2, -math.pi / 2, rng.uniform(-3, 3)])),
            d=float(rng.uniform(-0.5, 0.5)),
            theta=float(rng.choice([0.0, rng.uniform(-3, 3)])),
            lower=-3.0,
            upper=3.0,
            name=f"j{i}",
        )
        for i in range(n)
    )
    base = random_transform(rng) if base_tool else None
    tool = random_transform(rng) if base_tool else None
    return ck.DHTable(links, convention, base=base, tool=tool)  # type: ignore[arg-type]
