"""Self-collision pairs by sampling (``self_collision_pairs``) against a plain Pinocchio loop.

``SelfCollisionPairs`` times ``self_collision_pairs`` (10,000 samples, seed 0) on the Panda and
the UR5 of example-robot-data (their collision meshes), and in the same run the direct way:
a Python loop over ``pinocchio.computeCollisions`` on every candidate pair of every sample
(``tests.collision_oracle.geometry_model`` of an empty scene). The teardown checks that both find
the same "Never" pairs.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from tests.collision_oracle import geometry_model

import cukekin as ck
from cukekin.collision._self_pairs import _sample

from ._timing import median_seconds
from .bench_any_urdf import _arm

SAMPLES = 10_000


def _loop_never(arm: ck.Arm, found: ck.SelfCollisionPairs) -> set[frozenset[str]]:
    """The pairs neither "Adjacent", "Default" nor "Always" that no sample has in collision."""
    checker = ck.CollisionChecker(arm, ck.Scene(), package_dirs=[ck.example_robot_data_folder()])
    geometry = geometry_model(checker)
    data, geometry_data = arm.model.createData(), pin.GeometryData(geometry)
    shapes = checker.shapes
    links = [
        frozenset((shapes[p.first].link, shapes[p.second].link)) for p in geometry.collisionPairs
    ]
    early = {frozenset((p.link1, p.link2)) for p in found.disabled if p.reason != "Never"}
    seen: set[frozenset[str]] = set()
    for q in _sample(arm, found.samples, np.random.default_rng(found.seed)):
        pin.computeCollisions(arm.model, data, geometry, geometry_data, q, False)
        for link, result in zip(links, geometry_data.collisionResults, strict=True):
            if result.isCollision():
                seen.add(link)
    return set(links) - early - seen


class SelfCollisionPairs:
    """self_collision_pairs against a Python loop over computeCollisions, same samples."""

    params = ["panda", "ur5"]
    param_names = ["robot"]
    timeout = 600.0

    def setup(self, robot: str) -> None:
        self.arm = _arm(robot)
        self.folder = [ck.example_robot_data_folder()]
        self.found = self._run()

    def _run(self) -> ck.SelfCollisionPairs:
        return ck.self_collision_pairs(self.arm, samples=SAMPLES, package_dirs=self.folder)

    def time_self_collision_pairs(self, robot: str) -> None:
        self._run()

    def track_seconds(self, robot: str) -> float:
        return median_seconds(self._run, repeat=3)

    track_seconds.unit = "s"  # type: ignore[attr-defined]

    def track_pinocchio_loop_seconds(self, robot: str) -> float:
        return median_seconds(lambda: _loop_never(self.arm, self.found), repeat=1)

    track_pinocchio_loop_seconds.unit = "s"  # type: ignore[attr-defined]

    def track_speedup_vs_pinocchio_loop(self, robot: str) -> float:
        ours = median_seconds(self._run, repeat=3)
        loop = median_seconds(lambda: _loop_never(self.arm, self.found), repeat=1)
        return loop / ours if ours > 0.0 else math.nan

    track_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_never_pairs(self, robot: str) -> float:
        return float(sum(p.reason == "Never" for p in self.found.disabled))

    track_never_pairs.unit = "pairs"  # type: ignore[attr-defined]

    def teardown(self, robot: str) -> None:
        ours = {frozenset((p.link1, p.link2)) for p in self.found.disabled if p.reason == "Never"}
        if ours != _loop_never(self.arm, self.found):
            raise AssertionError(f"{robot}: the sampled 'Never' pairs differ from the plain loop's")
