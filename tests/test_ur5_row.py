"""A UR5 among the plant row plans (issue 33 item 5): no cucumber gripper unless given.

The path is checked every 0.005 rad twice: by the checker's ``free`` and by an independent
model, Pinocchio's own URDF geometry (its coal meshes) against the scene's shapes, with the
self pairs the sampled SRDF leaves (Pinocchio's ``removeCollisionPairsFromXML``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from tests.collision_oracle import geometry_model

from .robots import UR5_URDF, dense, robot_arm, robot_file


def _share() -> Path:
    """The folder holding ``example-robot-data/`` (what its ``package://`` names start from)."""
    return robot_file(UR5_URDF).parents[4]


@pytest.fixture(scope="module")
def ur5() -> ck.Arm:
    return robot_arm("ur5")


@pytest.fixture(scope="module")
def srdf(ur5: ck.Arm) -> str:
    return ck.self_collision_pairs(ur5, samples=2000, seed=0, package_dirs=[_share()]).to_srdf()


def _independent(checker: ck.CollisionChecker, srdf: str) -> tuple[Any, Any]:
    """Pinocchio's geometry of the URDF (meshes loaded by Pinocchio) plus the scene's shapes."""
    arm = checker.arm
    geometry = pin.buildGeomFromUrdf(
        arm.model,
        str(robot_file(UR5_URDF)),
        pin.GeometryType.COLLISION,
        package_dirs=[str(_share())],
    )
    links = len(geometry.geometryObjects)
    geometry.addAllCollisionPairs()  # every link pair, then the SRDF's (adjacent ones too) out
    pin.removeCollisionPairsFromXML(arm.model, geometry, srdf, False)
    ours = geometry_model(checker)
    for obj in ours.geometryObjects:
        if obj.name.startswith("scene/"):
            k = geometry.addGeometryObject(obj)
            for g in range(links):
                geometry.addCollisionPair(pin.CollisionPair(g, k))
    self_pairs = len(geometry.collisionPairs) - links * (len(geometry.geometryObjects) - links)
    assert self_pairs == len(checker.self_pairs) > 0  # the same self pairs as the checker's
    return geometry, pin.GeometryData(geometry)


def test_a_ur5_gets_no_cucumber_gripper(ur5: ck.Arm) -> None:
    checker = ck.CollisionChecker(ur5, ck.plant_row().scene, package_dirs=[_share()])
    assert checker.end_effector.shapes == ()
    assert all(shape.link for shape in checker.shapes)  # the URDF's own links only
    given = ck.CollisionChecker(
        ur5, ck.Scene(), package_dirs=[_share()], end_effector=ck.default_end_effector(ur5)
    )
    assert len(given.end_effector.shapes) == 4


def test_a_ur5_plans_among_the_plant_row(ur5: ck.Arm, srdf: str) -> None:
    row = ck.plant_row()
    checker = ck.CollisionChecker(ur5, row.scene, package_dirs=[_share()], srdf=srdf)
    rng = np.random.default_rng(0)
    q = rng.uniform(np.maximum(ur5.lower, -np.pi), np.minimum(ur5.upper, np.pi), (400, ur5.n))
    free = q[checker.free(q)]
    start, goal = free[0], free[1]
    assert not checker.check_segment(start, goal).ok  # the straight line collides
    plan = np.asarray(ck.plan_path(checker, start, goal, timeout=3.0, seed=0))
    np.testing.assert_array_equal(plan[[0, -1]], [start, goal])
    samples = dense(plan, 0.005)
    assert np.abs(np.diff(samples, axis=0)).max() <= 0.005 + 1e-12
    assert checker.free(samples).all()
    geometry, geometry_data = _independent(checker, srdf)
    data = ur5.model.createData()
    for values in samples:
        assert not pin.computeCollisions(ur5.model, data, geometry, geometry_data, values, True)
    # the straight line the plan avoided does collide in the independent model
    line = dense(np.stack([start, goal]), 0.005)
    assert any(
        pin.computeCollisions(ur5.model, data, geometry, geometry_data, values, True)
        for values in line
    )
