"""URDF text from a D-H table.

Standard D-H, A_i = Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i): joint i turns
about the z axis of frame i-1, so its URDF ``origin`` is the fixed part of the
previous link, F_{i-1} = Rz(theta) Tz(d) Tx(a) Rx(alpha) (the base transform
for the first joint), and the tool joint's origin is F_n times the tool
transform. Modified D-H, A_i = Rx(alpha_i) Tx(a_i) Rz(q_i + theta_i) Tz(d_i):
the fixed part comes before the joint, so joint i's origin is
Rx(alpha) Tx(a) Rz(theta) Tz(d) (Rz(q) and Tz(d) commute).
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import describe
from ._dh import DHTable, exact_cos_sin, link_matrix

__all__ = ["BASE_LINK", "TOOL_FRAME", "joint_origins", "segment_frame", "to_urdf"]

BASE_LINK = "base_link"
TOOL_FRAME = "tool"
_RADIUS = 0.02  # [m] of the link cylinders
_DENSITY = 1400.0  # [kg/m^3], PVC, the paper's arm material
_MIN_LENGTH = 1e-6  # [m] below this a link is drawn as a sphere
_GAP = 0.005  # [m] between the base's shapes and link 1
_PLATE = 0.02  # [m] thickness of the base plate


def _fmt(value: float) -> str:
    """Shortest text that reads back as the same float (never ``np.float64(..)``)."""
    number = float(value)
    return "0" if number == 0.0 else repr(number)


def _fixed(table: DHTable, i: int) -> FloatArray:
    """The fixed part of link ``i``: its D-H matrix at joint value 0."""
    link = table.links[i]
    return link_matrix(
        table.convention, exact_cos_sin(link.theta), exact_cos_sin(link.alpha), link.a, link.d
    )


def joint_origins(table: DHTable) -> list[FloatArray]:
    """Fixed parent-to-child transforms of the URDF's joints.

    Args:
        table: The arm.

    Returns:
        ``n + 1`` transforms, shape ``(4, 4)`` each: the origins of the ``n``
        revolute joints, then that of the fixed tool joint.
    """
    n = table.n
    if table.convention == "standard":
        origins = [table.transform_dh0_to_base] + [_fixed(table, i) for i in range(n - 1)]
        origins.append(_fixed(table, n - 1) @ table.transform_tool_to_dhn)
    else:
        origins = [_fixed(table, i) for i in range(n)]
        origins[0] = table.transform_dh0_to_base @ origins[0]
        origins.append(table.transform_tool_to_dhn)
    return [np.asarray(o, dtype=np.float64) for o in origins]


def _rpy(rotation: FloatArray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.atan2(-rotation[2, 0], math.hypot(rotation[0, 0], rotation[1, 0]))
    if math.hypot(rotation[0, 0], rotation[1, 0]) < 1e-12:  # gimbal lock: put it in roll
        yaw = 0.0
        roll = math.atan2(-rotation[1, 2], rotation[1, 1])
    else:
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        roll = math.atan2(rotation[2, 1], rotation[2, 2])
    return roll, pitch, yaw


def _origin(transform: FloatArray, indent: str) -> str:
    xyz = " ".join(_fmt(v) for v in transform[:3, 3])
    rpy = " ".join(_fmt(v) for v in _rpy(transform[:3, :3]))
    return f'{indent}<origin xyz="{xyz}" rpy="{rpy}"/>\n'


def segment_frame(vector: FloatArray) -> FloatArray:
    """Frame at the midpoint of ``vector`` whose z axis points along it (shape ``(4, 4)``)."""
    length = float(np.linalg.norm(vector))
    z = vector / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    frame = np.eye(4)
    frame[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    frame[:3, 3] = vector / 2.0
    return frame


def _geometry(frame: FloatArray, geometry: str) -> str:
    """The same shape as visual and collision."""
    origin = _origin(frame, "      ")
    body = f"      <geometry>\n        {geometry}\n      </geometry>\n"
    visual = f"    <visual>\n{origin}{body}    </visual>\n"
    return visual + f"    <collision>\n{origin}{body}    </collision>\n"


def _cylinder(segment: FloatArray) -> str:
    """A cylinder from the link's origin to ``segment``."""
    length = float(np.linalg.norm(segment))
    return _geometry(
        segment_frame(segment), f'<cylinder radius="{_fmt(_RADIUS)}" length="{_fmt(length)}"/>'
    )


def _link(name: str, segment: FloatArray) -> str:
    """A moving link: a PVC cylinder from its origin to ``segment`` (its child joint)."""
    length = float(np.linalg.norm(segment))
    if length < _MIN_LENGTH:
        frame = np.eye(4)
        shapes = _geometry(frame, f'<sphere radius="{_fmt(_RADIUS)}"/>')
        mass = _DENSITY * 4.0 / 3.0 * math.pi * _RADIUS**3
        ixx = iyy = izz = 0.4 * mass * _RADIUS**2
    else:
        frame = segment_frame(segment)
        shapes = _cylinder(segment)
        mass = _DENSITY * math.pi * _RADIUS**2 * length
        ixx = iyy = mass * (3.0 * _RADIUS**2 + length**2) / 12.0
        izz = 0.5 * mass * _RADIUS**2
    return (
        f"  <link name={quoteattr(name)}>\n"
        "    <inertial>\n"
        f"{_origin(frame, '      ')}"
        f'      <mass value="{_fmt(mass)}"/>\n'
        f'      <inertia ixx="{_fmt(ixx)}" ixy="0" ixz="0" iyy="{_fmt(iyy)}" '
        f'iyz="0" izz="{_fmt(izz)}"/>\n'
        "    </inertial>\n"
        f"{shapes}"
        "  </link>\n"
    )


def _base_link(to_joint1: FloatArray) -> str:
    """The fixed root: no inertia (KDL ignores, and warns about, a root's inertia).

    A plate under the base frame, and a pedestal up to the first joint when the
    base transform moves it away; both stop short of link 1, so no simulator
    sees a contact between the base and the arm in every configuration.
    """
    plate = np.eye(4)
    plate[2, 3] = -(_GAP + _PLATE / 2.0)
    shapes = _geometry(plate, f'<cylinder radius="{_fmt(3.0 * _RADIUS)}" length="{_fmt(_PLATE)}"/>')
    length = float(np.linalg.norm(to_joint1))
    if length > _RADIUS + _GAP + _MIN_LENGTH:
        shapes += _cylinder(to_joint1 * (1.0 - (_RADIUS + _GAP) / length))
    return f"  <link name={quoteattr(BASE_LINK)}>\n{shapes}  </link>\n"


def to_urdf(table: DHTable, name: str = "arm") -> str:
    """Write a D-H table as URDF text.

    The root link is ``base_link`` (no inertia, a plate under the base frame
    that clears link 1); joint ``table.names[i]`` is revolute about its child
    link's z axis with the link's limits; the tool is the massless link
    ``tool`` on a fixed joint ``tool_joint``, kept by MuJoCo's importer (the
    ``<mujoco><compiler fusestatic="false"/></mujoco>`` element). Every moving
    link carries a PVC cylinder along it (radius 20 mm) as visual, collision
    and inertia.

    Args:
        table: The arm.
        name: The robot's name.

    Returns:
        The URDF document.

    Raises:
        InvalidArgumentError: ``table`` is not a DHTable or ``name`` is empty.
    """
    if not isinstance(table, DHTable):
        raise InvalidArgumentError("table", "a DHTable", describe(table))
    if not isinstance(name, str) or not name:
        raise InvalidArgumentError("name", "a non-empty string", describe(name))
    origins = joint_origins(table)
    link_names = [BASE_LINK] + [f"link{i + 1}" for i in range(table.n)] + [TOOL_FRAME]
    reserved = {*link_names, "tool_joint"}
    clashes = [joint for joint in table.names if joint in reserved]
    if clashes:
        # Pinocchio puts joint and link frames in one namespace.
        raise InvalidArgumentError(
            "table", f"joint names other than {sorted(reserved)}", repr(clashes)
        )
    parts = [
        '<?xml version="1.0"?>\n',
        f"<robot name={quoteattr(name)}>\n",
        # MuJoCo fuses bodies on fixed joints into their parents unless told not to,
        # which drops the tool frame; other URDF readers ignore this element.
        '  <mujoco>\n    <compiler fusestatic="false"/>\n  </mujoco>\n',
        _base_link(origins[0][:3, 3]),
    ]
    parts += [_link(link_names[k], origins[k][:3, 3]) for k in range(1, table.n + 1)]
    parts.append(f"  <link name={quoteattr(TOOL_FRAME)}/>\n")
    for i, (link, joint) in enumerate(zip(table.links, table.names, strict=True)):
        parts.append(
            f'  <joint name={quoteattr(joint)} type="revolute">\n'
            f"    <parent link={quoteattr(link_names[i])}/>\n"
            f"    <child link={quoteattr(link_names[i + 1])}/>\n"
            f"{_origin(origins[i], '    ')}"
            '    <axis xyz="0 0 1"/>\n'
            f'    <limit lower="{_fmt(link.lower)}" upper="{_fmt(link.upper)}" '
            f'effort="{_fmt(link.effort)}" velocity="{_fmt(link.velocity)}"/>\n'
            "  </joint>\n"
        )
    parts.append(
        '  <joint name="tool_joint" type="fixed">\n'
        f"    <parent link={quoteattr(link_names[-2])}/>\n"
        f'    <child link="{TOOL_FRAME}"/>\n'
        f"{_origin(origins[-1], '    ')}"
        "  </joint>\n"
        "</robot>\n"
    )
    return "".join(parts)
