"""Vectorised forward kinematics and Jacobians of a D-H table.

The batch path of :class:`cukekin.Arm`. A frame is kept as structure of
arrays (three rotation columns and the origin, each entry a float or an array
over the chunk), so every ufunc call runs over thousands of configurations.
Entries that are exactly 0 or +-1 (identity base, right-angle twists) stay
Python floats and cost nothing.
"""

from __future__ import annotations

import numpy as np

from .._parallel import for_each_chunk
from .._typing import FloatArray
from ._dh import DHTable, exact_cos_sin

__all__ = ["batch_fk", "batch_jacobian", "cos_sin"]

Val = float | FloatArray
Vec = list[Val]


def _mul(a: Val, b: Val) -> Val:
    for x, y in ((a, b), (b, a)):
        if isinstance(x, float):
            if x == 0.0:
                return 0.0
            if x == 1.0:
                return y
            if x == -1.0:
                return -y
    return a * b


def _add(a: Val, b: Val) -> Val:
    if isinstance(a, float) and a == 0.0:
        return b
    if isinstance(b, float) and b == 0.0:
        return a
    return a + b


def _sub(a: Val, b: Val) -> Val:
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, float) and a == 0.0:
        return -b
    return a - b


def cos_sin(angle: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Cosine and sine of joint angles from one tangent of the half angle.

    numpy's SIMD ``tan`` is several times faster than its ``sin`` and ``cos``
    of float64 here; with h = tan(angle / 2), cos = (1 - h^2) / (1 + h^2) and
    sin = 2h / (1 + h^2), within a few ulp of the direct values (h stays below
    2e16 for finite angles, so h^2 cannot overflow).
    """
    h = np.multiply(angle, 0.5)
    np.tan(h, out=h)
    h2 = np.multiply(h, h)
    d = np.add(h2, 1.0)
    np.reciprocal(d, out=d)
    np.subtract(1.0, h2, out=h2)
    np.multiply(h2, d, out=h2)  # cos
    np.add(h, h, out=h)
    np.multiply(h, d, out=h)  # sin
    return h2, h


def _lin(ca: Val, x: Vec, cb: Val, y: Vec) -> Vec:
    """``ca * x + cb * y`` for 3-vectors."""
    return [_add(_mul(ca, x[k]), _mul(cb, y[k])) for k in range(3)]


def _cross(a: Vec, b: Vec) -> Vec:
    return [
        _sub(_mul(a[1], b[2]), _mul(a[2], b[1])),
        _sub(_mul(a[2], b[0]), _mul(a[0], b[2])),
        _sub(_mul(a[0], b[1]), _mul(a[1], b[0])),
    ]


def _chain(
    table: DHTable, q_t: FloatArray, axes: list[tuple[Vec, Vec]] | None
) -> tuple[Vec, Vec, Vec, Vec]:
    """Base-to-tool frame for a chunk of configurations.

    Args:
        table: The arm.
        q_t: Joint values, shape ``(n, m)`` (joint-major) [rad].
        axes: If a list, each joint's ``(axis, point)`` in the base frame is
            appended to it.

    Returns:
        Rotation columns ``x, y, z`` and origin ``p`` of the tool frame.
    """
    base = table.transform_dh0_to_base
    cols: list[Vec] = [[float(base[k, j]) for k in range(3)] for j in range(3)]
    p: Vec = [float(base[k, 3]) for k in range(3)]
    standard = table.convention == "standard"
    links = table.links
    i = 0
    while i < len(links):
        link = links[i]
        angle = q_t[i] if link.theta == 0.0 else q_t[i] + link.theta
        x, y, z = cols
        run = i
        if standard and axes is None:
            while run < len(links) - 1 and exact_cos_sin(links[run].alpha) == (1.0, 0.0):
                run += 1
        if run > i:
            # Parallel joints (alpha = 0 between them) form a planar chain:
            # Tz(sum d) Rz(phi_1) Tx(a_1) ... Rz(phi_k) Tx(a_k), phi partial sums.
            # One frame update for the run instead of one per link.
            c, s = cos_sin(angle)
            dx: Val = _mul(link.a, c)
            dy: Val = _mul(link.a, s)
            dz = link.d
            phi = angle
            for k in range(i + 1, run + 1):
                nxt = links[k]
                phi = phi + (q_t[k] if nxt.theta == 0.0 else q_t[k] + nxt.theta)
                c, s = cos_sin(phi)
                dx = _add(dx, _mul(nxt.a, c))
                dy = _add(dy, _mul(nxt.a, s))
                dz += nxt.d
            p = [
                _add(_add(_add(p[k], _mul(dx, x[k])), _mul(dy, y[k])), _mul(dz, z[k]))
                for k in range(3)
            ]
            ca, sa = exact_cos_sin(links[run].alpha)
            u = _lin(c, x, s, y)
            v = _lin(c, y, -s, x)
            cols = [u, _lin(ca, v, sa, z), _lin(ca, z, -sa, v)]
            i = run + 1
            continue
        c, s = cos_sin(angle)
        ca, sa = exact_cos_sin(link.alpha)
        if standard:
            # Eq. (1): A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha); joint i turns about z_{i-1}.
            if axes is not None:
                axes.append((z, p))
            u = _lin(c, x, s, y)
            v = _lin(c, y, -s, x)
            p = [_add(_add(p[k], _mul(link.a, u[k])), _mul(link.d, z[k])) for k in range(3)]
            cols = [u, _lin(ca, v, sa, z), _lin(ca, z, -sa, v)]
        else:
            # Craig: A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d); joint i turns about z_i.
            p = [_add(p[k], _mul(link.a, x[k])) for k in range(3)]
            y1 = _lin(ca, y, sa, z)
            z1 = _lin(ca, z, -sa, y)
            if axes is not None:
                axes.append((z1, p))
            cols = [_lin(c, x, s, y1), _lin(c, y1, -s, x), z1]
            p = [_add(p[k], _mul(link.d, z1[k])) for k in range(3)]
        i += 1
    tool = table.transform_tool_to_dhn
    x, y, z = cols
    tool_cols = [
        [
            _add(
                _add(_mul(x[k], float(tool[0, j])), _mul(y[k], float(tool[1, j]))),
                _mul(z[k], float(tool[2, j])),
            )
            for k in range(3)
        ]
        for j in range(4)
    ]
    p = [_add(p[k], tool_cols[3][k]) for k in range(3)]
    return tool_cols[0], tool_cols[1], tool_cols[2], p


def _rows(table: DHTable, q: FloatArray) -> tuple[FloatArray, tuple[int, ...]]:
    batch = q.shape[:-1]
    return q.reshape(-1, table.n), batch


def batch_fk(table: DHTable, q: FloatArray) -> FloatArray:
    """Base-to-tool transforms of a batch.

    Args:
        table: The arm.
        q: Joint values [rad], shape ``(..., n)``, finite.

    Returns:
        Transforms, shape ``(..., 4, 4)``.
    """
    flat, batch = _rows(table, q)
    out = np.empty((flat.shape[0], 4, 4))
    out[:, 3, :3] = 0.0
    out[:, 3, 3] = 1.0

    def kernel(lo: int, hi: int) -> None:
        q_t = np.ascontiguousarray(flat[lo:hi].T)
        x, y, z, p = _chain(table, q_t, None)
        block = out[lo:hi]
        for j, col in enumerate((x, y, z, p)):
            for k in range(3):
                block[:, k, j] = col[k]

    for_each_chunk(flat.shape[0], kernel)
    return out.reshape(*batch, 4, 4)


def batch_jacobian(table: DHTable, q: FloatArray) -> FloatArray:
    """Tool-point Jacobians of a batch, in base-frame axes.

    Args:
        table: The arm.
        q: Joint values [rad], shape ``(..., n)``, finite.

    Returns:
        Jacobians, shape ``(..., 6, n)``: rows are the linear velocity of the
        tool point, then the angular velocity, both in base-frame axes
        (Pinocchio's LOCAL_WORLD_ALIGNED).
    """
    flat, batch = _rows(table, q)
    n = table.n
    out = np.empty((flat.shape[0], 6, n))

    def kernel(lo: int, hi: int) -> None:
        q_t = np.ascontiguousarray(flat[lo:hi].T)
        axes: list[tuple[Vec, Vec]] = []
        _, _, _, p = _chain(table, q_t, axes)
        block = out[lo:hi]
        for i, (axis, point) in enumerate(axes):
            linear = _cross(axis, [_sub(p[k], point[k]) for k in range(3)])
            for k in range(3):
                block[:, k, i] = linear[k]
                block[:, 3 + k, i] = axis[k]

    for_each_chunk(flat.shape[0], kernel)
    return out.reshape(*batch, 6, n)
