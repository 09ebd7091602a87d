"""The identification model: tool positions in the instrument frame and their Jacobian.

The measured point of measurement k is

    p_k = R_F (T_base A_1(q_1 + dtheta_1 + c_1 tau_1) ... A_n(...) t) + t_F

with A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) (standard D-H, the paper's), t the
tool point in the last D-H frame, (R_F, t_F) the transform from the robot's
base to the instrument, and tau_i the torque gravity puts on joint i (from
Pinocchio, on the arm's URDF masses), which turns a compliant joint by
c_i tau_i. The Jacobian columns are the classical ones: with o_i, x_i, z_i the
origin and axes of D-H frame i in the base frame,

    d p / d theta_i = z_{i-1} x (p - o_{i-1})     d p / d d_i     = z_{i-1}
    d p / d a_i     = x_i                         d p / d alpha_i = x_i x (p - o_i)
    d p / d t       = R_n                         d p / d c_i     = tau_i dp/dtheta_i

rotated into the instrument frame, and for the frame a left increment
(v, w): p <- exp([w]) p + v, so d p / d v = I and d p / d w = -[p]x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._typing import FloatArray
from ..model._arm import Arm
from ..model._dh import DHLink, DHTable

__all__ = [
    "GEOMETRY",
    "Parameters",
    "deflected_torque",
    "exp_rotation",
    "gravity_torque",
    "jacobian",
    "joint_angles",
    "names",
    "positions",
    "rotation_vector",
]

GEOMETRY = ("theta", "d", "a", "alpha")
"""The D-H parameters of each link, in the order of the parameter vector."""


def exp_rotation(w: FloatArray) -> FloatArray:
    """Rotation matrix of a rotation vector [rad], shape ``(3,)`` -> ``(3, 3)`` (Rodrigues)."""
    angle = float(np.linalg.norm(w))
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if angle < 1e-8:  # second-order series: exact to float precision here
        small: FloatArray = np.eye(3) + k + 0.5 * k @ k
        return small
    sine, versine = math.sin(angle) / angle, (1.0 - math.cos(angle)) / angle**2
    rotation: FloatArray = np.eye(3) + sine * k + versine * k @ k
    return rotation


def rotation_vector(rotation: FloatArray) -> FloatArray:
    """The rotation vector [rad] of a rotation matrix (its log), shape ``(3,)``."""
    quaternion = pin.Quaternion(np.asarray(rotation, dtype=np.float64))
    quaternion.normalize()
    vector: FloatArray = np.array(pin.log3(quaternion.toRotationMatrix()), dtype=np.float64)
    return vector


@dataclass(frozen=True, eq=False)
class Parameters:
    """The full state of the identification model (values, not corrections).

    Attributes:
        theta: Joint zeros [rad], ``(n,)``: the joint angle is ``q + theta``.
        d: Link offsets [m], ``(n,)``.
        a: Link lengths [m], ``(n,)``.
        alpha: Link twists [rad], ``(n,)``.
        tool: Tool point in the last D-H frame [m], ``(3,)``.
        frame: ``transform_base_to_instrument``, ``(4, 4)``.
        compliance: Joint compliances [rad/(N m)], ``(n,)``.
    """

    theta: FloatArray
    d: FloatArray
    a: FloatArray
    alpha: FloatArray
    tool: FloatArray
    frame: FloatArray
    compliance: FloatArray

    @classmethod
    def of_table(cls, table: DHTable, frame: FloatArray) -> Parameters:
        """The parameters of a D-H table (no compliance) seen from ``frame``."""
        links = table.links
        return cls(
            np.array([link.theta for link in links]),
            np.array([link.d for link in links]),
            np.array([link.a for link in links]),
            np.array([link.alpha for link in links]),
            np.array(table.transform_tool_to_dhn[:3, 3]),
            np.array(frame, dtype=np.float64),
            np.zeros(table.n),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.theta.size)

    def vector(self) -> FloatArray:
        """The additive part as one vector: per link (theta, d, a, alpha), tool, compliance."""
        links = np.column_stack([self.theta, self.d, self.a, self.alpha]).reshape(-1)
        return np.concatenate([links, self.tool, self.compliance])

    def stepped(self, step: FloatArray) -> Parameters:
        """These parameters moved by a full step (layout of :func:`names`)."""
        n = self.n
        frame_step, rest = step[:6], step[6:]
        links = rest[: 4 * n].reshape(n, 4)
        tool = rest[4 * n : 4 * n + 3]
        compliance = rest[4 * n + 3 :]
        moved = np.eye(4)
        rotation = exp_rotation(frame_step[3:])
        moved[:3, :3] = rotation @ self.frame[:3, :3]
        moved[:3, 3] = rotation @ self.frame[:3, 3] + frame_step[:3]
        return Parameters(
            self.theta + links[:, 0],
            self.d + links[:, 1],
            self.a + links[:, 2],
            self.alpha + links[:, 3],
            self.tool + tool,
            moved,
            self.compliance + compliance,
        )

    def table(self, nominal: DHTable) -> DHTable:
        """The D-H table of these parameters, with ``nominal``'s limits, names and base."""
        links = tuple(
            DHLink(
                a=float(self.a[i]),
                alpha=float(self.alpha[i]),
                d=float(self.d[i]),
                theta=float(self.theta[i]),
                lower=link.lower,
                upper=link.upper,
                name=link.name,
                velocity=link.velocity,
                effort=link.effort,
                acceleration=link.acceleration,
            )
            for i, link in enumerate(nominal.links)
        )
        tool = np.array(nominal.transform_tool_to_dhn)
        tool[:3, 3] = self.tool
        return DHTable(links, nominal.convention, nominal.transform_dh0_to_base, tool)


def names(n: int) -> tuple[str, ...]:
    """Names of the full step vector: frame (x, y, z, rx, ry, rz), links, tool, compliance."""
    frame = ("frame_x", "frame_y", "frame_z", "frame_rx", "frame_ry", "frame_rz")
    links = tuple(f"{kind}{i + 1}" for i in range(n) for kind in GEOMETRY)
    tool = ("tool_x", "tool_y", "tool_z")
    compliance = tuple(f"c{i + 1}" for i in range(n))
    return frame + links + tool + compliance


def _frames(params: Parameters, base: FloatArray, angles: FloatArray) -> FloatArray:
    """D-H frames 0..n in the base frame, ``(N, n + 1, 4, 4)``, at joint angles ``(N, n)``."""
    count, n = angles.shape
    frames = np.empty((count, n + 1, 4, 4))
    frames[:, 0] = base
    ca, sa = np.cos(params.alpha), np.sin(params.alpha)
    for i in range(n):
        theta = angles[:, i] + params.theta[i]
        ct, st = np.cos(theta), np.sin(theta)
        link = np.zeros((count, 4, 4))
        link[:, 0, 0], link[:, 0, 1], link[:, 0, 2] = ct, -st * ca[i], st * sa[i]
        link[:, 1, 0], link[:, 1, 1], link[:, 1, 2] = st, ct * ca[i], -ct * sa[i]
        link[:, 2, 1], link[:, 2, 2] = sa[i], ca[i]
        link[:, 0, 3], link[:, 1, 3], link[:, 2, 3] = (
            params.a[i] * ct,
            params.a[i] * st,
            params.d[i],
        )
        link[:, 3, 3] = 1.0
        frames[:, i + 1] = frames[:, i] @ link
    return frames


def gravity_torque(arm: Arm, angles: FloatArray) -> FloatArray:
    """Torque gravity puts on each joint [N m], ``(N, n)``, at URDF joint values ``(N, n)``.

    Pinocchio's generalized gravity g(q) is the torque the motors hold against
    gravity; the torque gravity applies is its negative, ``-g(q)``. No checks:
    :func:`cukekin.gravity_torque` is the validating front.
    """
    data = arm.data()
    model = arm.model
    out = np.empty(angles.shape)
    for k, q in enumerate(angles):
        out[k] = 0.0 - np.asarray(pin.computeGeneralizedGravity(model, data, q))  # never -0.0
    return out


def deflected_torque(
    arm: Arm, params: Parameters, q: FloatArray, iterations: int = 8
) -> FloatArray:
    """Gravity torques at the deflected configuration (a fixed point), ``(N, n)`` [N m].

    The masses are ``arm``'s (its URDF), evaluated at the joint values the
    links take, ``q + (theta - theta_nominal) + c tau``: the zero errors and the
    deflection itself move the links; the few-millimetre length errors are
    left out (they change the torques by parts in a thousand).
    """
    nominal = np.array([link.theta for link in arm.dh.links])
    shift = params.theta - nominal
    torque = gravity_torque(arm, q + shift)
    if not params.compliance.any() or torque.size == 0:
        return torque
    for _ in range(iterations):
        again = gravity_torque(arm, q + shift + params.compliance * torque)
        done = np.abs(again - torque).max() <= 1e-12 * max(1.0, float(np.abs(again).max()))
        torque = again
        if done:
            break
    return torque


def joint_angles(params: Parameters, q: FloatArray, torque: FloatArray) -> FloatArray:
    """Joint values the D-H product takes: encoder angles plus deflection, ``(N, n)``."""
    angles: FloatArray = q + params.compliance * torque
    return angles


def positions(
    params: Parameters, base: FloatArray, q: FloatArray, torque: FloatArray
) -> FloatArray:
    """Tool points in the instrument frame [m], ``(N, 3)``.

    Args:
        params: The model.
        base: The table's ``transform_dh0_to_base``, ``(4, 4)``.
        q: Encoder angles [rad], ``(N, n)``.
        torque: Gravity torques [N m], ``(N, n)`` (zeros for a rigid arm).
    """
    frames = _frames(params, base, joint_angles(params, q, torque))
    last = frames[:, -1]
    point = np.einsum("kij,j->ki", last[:, :3, :3], params.tool) + last[:, :3, 3]
    rotation, shift = params.frame[:3, :3], params.frame[:3, 3]
    moved: FloatArray = point @ rotation.T + shift
    return moved


def jacobian(params: Parameters, base: FloatArray, q: FloatArray, torque: FloatArray) -> FloatArray:
    """Jacobian of :func:`positions` in the layout of :func:`names`, ``(N, 3, 6 + 5 n + 3)``.

    Args:
        params: The model (the point of linearisation).
        base: The table's ``transform_dh0_to_base``, ``(4, 4)``.
        q: Encoder angles [rad], ``(N, n)``.
        torque: Gravity torques [N m], ``(N, n)``; held constant.
    """
    frames = _frames(params, base, joint_angles(params, q, torque))
    count, n = q.shape
    last = frames[:, -1]
    point = np.einsum("kij,j->ki", last[:, :3, :3], params.tool) + last[:, :3, 3]
    origins = frames[:, :, :3, 3]
    z = frames[:, :, :3, 2]
    x = frames[:, :, :3, 0]
    cols = np.empty((count, 3, 6 + 5 * n + 3))
    rotation = params.frame[:3, :3]
    measured = point @ rotation.T + params.frame[:3, 3]
    cols[:, :, 0:3] = np.eye(3)
    cols[:, :, 3:6] = -_skew(measured)
    geometry = np.empty((count, 3, n, 4))
    geometry[..., 0] = np.cross(z[:, :n], point[:, None, :] - origins[:, :n]).transpose(0, 2, 1)
    geometry[..., 1] = z[:, :n].transpose(0, 2, 1)
    geometry[..., 2] = x[:, 1:].transpose(0, 2, 1)
    geometry[..., 3] = np.cross(x[:, 1:], point[:, None, :] - origins[:, 1:]).transpose(0, 2, 1)
    base_cols = np.concatenate(
        [
            geometry.reshape(count, 3, 4 * n),
            last[:, :3, :3],
            geometry[..., 0] * torque[:, None, :],
        ],
        axis=2,
    )
    cols[:, :, 6:] = np.einsum("ij,kjm->kim", rotation, base_cols)
    return cols


def _skew(v: FloatArray) -> FloatArray:
    """``[v]x`` for each row of ``(N, 3)``: ``(N, 3, 3)``."""
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out
