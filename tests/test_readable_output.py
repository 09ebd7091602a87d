"""Readable output (issue 35, item 10): one-line reprs, a summary() for the detail, and
messages whose numbers carry units and sensible digits, never float noise."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import cukekin as ck
from cukekin._errors import quantities, quantity

from .calibration_cases import fitted

NOISE = re.compile(r"\d\.\d*(?:0000000|9999999)\d")  # 0.14839999999999998, 0.7000000000000001


def test_a_calibration_repr_is_one_line() -> None:
    # was: 11,404 characters (every array of the dataclass)
    result = fitted()
    text = repr(result)
    assert "\n" not in text and len(text) < 200
    assert text.startswith("Calibration(CucumberArm, 30 measurements, 20 of 29 parameters")
    summary = result.summary()
    assert str(result) == summary and summary.splitlines()[0] == text
    a3 = next(line for line in summary.splitlines() if line.startswith("a3 "))
    assert a3.split()[-1] == "mm" and float(a3.split()[2]) == pytest.approx(
        result.parameter("a3").value * 1e3, abs=1e-4
    )
    assert "fixed (not identifiable from these data): theta1" in summary


def test_checker_shapes_print_one_line_each() -> None:
    # was: pages of 4x4 matrices
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    lines = repr(checker.shapes)
    assert len(lines) < 150 * len(checker.shapes)
    for shape in checker.shapes:
        text = repr(shape)
        assert "\n" not in text and "array(" not in text and not NOISE.search(text)
        assert text.startswith(f"ArmShape({shape.name!r}, {shape.kind}") and " mm" in text
        detail = shape.summary().splitlines()
        assert detail[0] == text and len(detail) == 5  # the 4 rows of the transform
    finger = next(s for s in checker.shapes if s.name.endswith("finger_left"))
    assert "box (60, 10, 40) mm" in repr(finger)
    effector = ck.default_end_effector(ck.CucumberArm())
    assert repr(effector) == "EndEffector(4 shapes: palm, finger_left, finger_right, cutter)"
    assert "box (40, 80, 50) mm" in repr(effector.shapes[0])
    assert len(effector.summary().splitlines()) == 5


def test_big_obstacle_records_print_one_line() -> None:
    scene = ck.Scene()
    points = np.random.default_rng(0).uniform(-1.0, 1.0, (10_000, 3))
    scene.add_points(points, 0.01, name="cloud")
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    scene.add_mesh_arrays(vertices, [[0, 1, 2]], name="tri")
    cloud, tri = scene["cloud"], scene["tri"]
    assert isinstance(cloud, ck.PointsObstacle) and isinstance(tri, ck.MeshObstacle)
    assert "\n" not in repr(cloud) and len(repr(cloud)) < 200
    assert "10000 points, radius 0.01 m" in repr(cloud)
    assert len(cloud.summary().splitlines()) == 7  # the line, 5 points, "... 9995 more"
    assert repr(tri).startswith("MeshObstacle('tri', 3 vertices, 1 triangles, from arrays")
    assert "\n" not in repr(tri) and len(tri.summary().splitlines()) == 6
    scene.add_sphere((0.5, 0.0, 0.5), 0.1, name="ball")
    assert scene["ball"].summary() == repr(scene["ball"])  # every record has one


def test_quantity_has_no_float_noise() -> None:
    assert quantity(0.433 - 0.2846, "m") == "0.1484 m"
    assert quantity(0.1 + 0.2) == "0.3"
    assert quantity(-0.0, "rad") == "0 rad"
    assert quantity(math.inf) == "inf" and quantity(math.nan) == "nan"
    assert quantity(2**1100) == "<int of 1101 bits>"
    assert quantity("x") == "'x'"
    assert quantities([0.75, -0.7000000000000001, 0.0], "m") == "(0.75, -0.7, 0) m"


def test_the_ik_annulus_message_has_sensible_digits() -> None:
    # was: "outside the annulus 0.14839999999999998 .. 0.7176 m"
    with pytest.raises(ck.UnreachableTarget) as info:
        ck.CucumberArm().ik([3.0, 0.0, 0.5], strict=True)
    text = str(info.value)
    assert "annulus 0.1484 .. 0.7176 m" in text and not NOISE.search(text)
    assert text.startswith("target (3, 0, 0.5) m is unreachable")


def test_joint_limit_messages_tell_the_value_from_the_limit() -> None:
    upper = math.pi / 2
    error = ck.JointLimitError("shoulder", 2.0, 0.0, upper)
    assert str(error) == "joint 'shoulder': 2 rad (114.6 deg) is outside its limits [0, 1.571] rad"
    close = ck.JointLimitError("shoulder", upper + 1e-9, 0.0, upper)
    value, limit = re.findall(r"[\d.]+(?= rad)", str(close))[0], str(close).split(", ")[-1]
    assert value != limit.removesuffix("] rad") and not NOISE.search(str(close)[:40])
    assert close.value == upper + 1e-9  # the attribute keeps every bit


def test_a_range_in_a_message_has_no_noise() -> None:
    from cukekin._validate import as_float

    with pytest.raises(ck.InvalidArgumentError) as info:
        as_float(2.0, "x", minimum=0.1 + 0.2, maximum=0.7 + 0.1 - 0.1)
    assert "a number in [0.3, 0.7]" in str(info.value)
