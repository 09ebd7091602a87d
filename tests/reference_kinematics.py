"""The numpy FK and Jacobians that the compiled kernels replaced: the tests' oracle.

Vectorised forward kinematics and Jacobians of a D-H table (formerly
cukekin/model/_kinematics.py, the batch path of :class:`cukekin.Arm`) and the
cucumber arm's closed form (formerly cukekin/cucumber/_kinematics.py), kept as
they were except that they run on the calling thread. An independent
implementation: ``tan``-based half-angle sines and cosines of summed angles
and the planar-run shortcut, none of which the kernels use. A frame is kept
as structure of arrays (three rotation columns and the origin, each entry a float or an array
over the chunk), so every ufunc call runs over thousands of configurations.
Entries that are exactly 0 or +-1 (identity base, right-angle twists) stay
Python floats and cost nothing.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from cukekin._typing import FloatArray
from cukekin.model._dh import DHTable, exact_cos_sin

__all__ = [
    "batch_fk",
    "batch_jacobian",
    "cos_sin",
    "cucumber_fk",
    "cucumber_jacobian",
    "model_configurations",
    "pinocchio_fk",
    "pinocchio_fk_jacobian",
    "pinocchio_jacobian",
]


def for_each_chunk(rows: int, kernel: Callable[[int, int], None], chunk: int = 8192) -> None:
    """``kernel(start, stop)`` over ``range(rows)`` in chunks, on this thread."""
    for start in range(0, rows, chunk):
        kernel(start, min(start + chunk, rows))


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


# The cucumber arm's closed form.
#
# The paper's arm has alpha = (90, 0, 0, -90) deg and no offsets, so its
# shoulder, elbow and wrist form a planar chain in the plane of the waist angle:
#
#     r = l2 c2 + l3 c23 + l4 c234,   z = l1 + l2 s2 + l3 s23 + l4 s234
#     p = (c1 r, s1 r, z)
#     R = [[c1 c234, -s1, -c1 s234], [s1 c234, c1, -s1 s234], [s234, 0, c234]]
#
# (c23 = cos(theta2 + theta3), ...). The Jacobian's columns are z0 x p for the
# waist and z1 x (p - o_k) = (-c1 h_k, -s1 h_k, rho_k) for the others, with
# z1 = (s1, -c1, 0) and (rho_k, h_k) the tool's radial and vertical offset from
# joint k. Four half-angle tangents and a few dozen multiply-adds per
# configuration instead of the general D-H product's link-by-link updates; the
# tests hold both to Pinocchio.


def _angles(q_t: FloatArray) -> tuple[FloatArray, ...]:
    """c1, s1, c2, s2, c23, s23, c234, s234 of a joint-major chunk (4, m)."""
    t23 = np.add(q_t[1], q_t[2])
    t234 = np.add(t23, q_t[3])
    c1, s1 = cos_sin(q_t[0])
    c2, s2 = cos_sin(q_t[1])
    c23, s23 = cos_sin(t23)
    c234, s234 = cos_sin(t234)
    return c1, s1, c2, s2, c23, s23, c234, s234


def cucumber_fk(lengths: tuple[float, float, float, float], q: FloatArray) -> FloatArray:
    """Base-to-tool transforms, shape ``(..., 4, 4)``, of ``q`` ``(..., 4)`` [rad]."""
    l1, l2, l3, l4 = lengths
    batch = q.shape[:-1]
    flat = q.reshape(-1, 4)
    out = np.empty((flat.shape[0], 4, 4))
    out[:, 3, :3] = 0.0
    out[:, 3, 3] = 1.0
    out[:, 2, 1] = 0.0

    def kernel(lo: int, hi: int) -> None:
        c1, s1, c2, s2, c23, s23, c234, s234 = _angles(np.ascontiguousarray(flat[lo:hi].T))
        block = out[lo:hi]
        r = c2 * l2
        r += c23 * l3
        r += c234 * l4
        z = s2 * l2
        z += s23 * l3
        z += s234 * l4
        z += l1
        np.multiply(c1, r, out=block[:, 0, 3])
        np.multiply(s1, r, out=block[:, 1, 3])
        block[:, 2, 3] = z
        np.multiply(c1, c234, out=block[:, 0, 0])
        np.multiply(s1, c234, out=block[:, 1, 0])
        block[:, 2, 0] = s234
        np.negative(s1, out=block[:, 0, 1])
        block[:, 1, 1] = c1
        np.multiply(c1, s234, out=block[:, 0, 2])
        np.negative(block[:, 0, 2], out=block[:, 0, 2])
        np.multiply(s1, s234, out=block[:, 1, 2])
        np.negative(block[:, 1, 2], out=block[:, 1, 2])
        block[:, 2, 2] = c234

    for_each_chunk(flat.shape[0], kernel)
    return out.reshape(*batch, 4, 4)


def cucumber_jacobian(lengths: tuple[float, float, float, float], q: FloatArray) -> FloatArray:
    """Tool-point Jacobians, shape ``(..., 6, 4)``, rows [v; w] in base-frame axes."""
    _, l2, l3, l4 = lengths  # the base height does not move the tool
    batch = q.shape[:-1]
    flat = q.reshape(-1, 4)
    out = np.empty((flat.shape[0], 6, 4))
    out[:, 2, 0] = 0.0  # the waist moves the tool horizontally
    out[:, 3:5, 0] = 0.0
    out[:, 5, 0] = 1.0  # about z0
    out[:, 5, 1:] = 0.0

    def kernel(lo: int, hi: int) -> None:
        c1, s1, c2, s2, c23, s23, c234, s234 = _angles(np.ascontiguousarray(flat[lo:hi].T))
        block = out[lo:hi]
        rho4 = c234 * l4  # tool from the wrist
        h4 = s234 * l4
        rho3 = c23 * l3
        rho3 += rho4  # from the elbow
        h3 = s23 * l3
        h3 += h4
        rho2 = c2 * l2
        rho2 += rho3  # from the shoulder: r
        h2 = s2 * l2
        h2 += h3
        np.multiply(s1, rho2, out=block[:, 0, 0])  # z0 x p = (-y, x, 0)
        np.negative(block[:, 0, 0], out=block[:, 0, 0])
        np.multiply(c1, rho2, out=block[:, 1, 0])
        for k, (rho, h) in enumerate(((rho2, h2), (rho3, h3), (rho4, h4)), start=1):
            np.multiply(c1, h, out=block[:, 0, k])
            np.negative(block[:, 0, k], out=block[:, 0, k])
            np.multiply(s1, h, out=block[:, 1, k])
            np.negative(block[:, 1, k], out=block[:, 1, k])
            block[:, 2, k] = rho
            block[:, 3, k] = s1
            np.negative(c1, out=block[:, 4, k])

    for_each_chunk(flat.shape[0], kernel)
    return out.reshape(*batch, 6, 4)


def pinocchio_fk(arm: Any, q: FloatArray) -> FloatArray:
    """Pinocchio's tool placement, ``(..., 4, 4)``, one configuration at a time."""
    model, data, frame = arm.model, arm.model.createData(), arm.tool_frame_id
    flat = np.asarray(q, dtype=np.float64).reshape(-1, arm.n)
    out = np.empty((flat.shape[0], 4, 4))
    for i, row in enumerate(flat):
        pin.forwardKinematics(model, data, row)
        out[i] = pin.updateFramePlacement(model, data, frame).homogeneous
    return out.reshape(*np.shape(q)[:-1], 4, 4)


def pinocchio_jacobian(arm: Any, q: FloatArray) -> FloatArray:
    """Pinocchio's LOCAL_WORLD_ALIGNED tool Jacobian, ``(..., 6, n)``."""
    model, data, frame = arm.model, arm.model.createData(), arm.tool_frame_id
    flat = np.asarray(q, dtype=np.float64).reshape(-1, arm.n)
    out = np.empty((flat.shape[0], 6, arm.n))
    for i, row in enumerate(flat):
        jac = pin.computeFrameJacobian(model, data, row, frame, pin.LOCAL_WORLD_ALIGNED)
        out[i] = np.asarray(jac).reshape(6, arm.n)
    return out.reshape(*np.shape(q)[:-1], 6, arm.n)


def model_configurations(model: Any, count: int, seed: int) -> np.ndarray:
    """Valid configurations (unit cos/sin pairs for continuous joints) inside the limits."""
    rng = np.random.default_rng(seed)
    lower = np.array(model.lowerPositionLimit)
    upper = np.array(model.upperPositionLimit)
    bounded = np.array(list(model.hasConfigurationLimit()), dtype=bool)
    rows = []
    for _ in range(count):
        q = np.array(pin.integrate(model, pin.neutral(model), rng.uniform(-3, 3, model.nv)))
        q[bounded] = rng.uniform(lower[bounded], upper[bounded])
        rows.append(q)
    return np.array(rows).reshape(count, model.nq)


def pinocchio_fk_jacobian(model: Any, q: np.ndarray, frame: int) -> tuple[Any, Any]:
    """Pinocchio's frame poses and LOCAL_WORLD_ALIGNED Jacobians of ``frame``, row by row."""
    data = model.createData()
    poses, jacobians = [], []
    for row in q:
        pin.framesForwardKinematics(model, data, row)
        poses.append(data.oMf[frame].homogeneous.copy())
        jac = pin.computeFrameJacobian(model, data, row, frame, pin.LOCAL_WORLD_ALIGNED)
        jacobians.append(np.array(jac).reshape(6, model.nv))
    return np.array(poses), np.array(jacobians)
