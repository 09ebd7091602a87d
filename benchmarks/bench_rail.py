"""Reachability of a plant row from a rail: fruit x candidate stops, IK, lines and collisions.

The target of issue 37: 1,000 fruit x 200 stops in <= 1 s on two cores. The row
is :func:`cukekin.rail_row` (a real plant: stems, hanging fruit, the wire), a
stem every 0.25 m (a 250 m row for 1,000 fruit: the 200 stops 1.25 m apart) or
every 0.1 m (the hard case: a 100 m row, more pairs within reach, a third of
them blocked by the neighbouring fruit); the pairs beyond the reach sphere are
pruned, the rest go through the batched IK and the batched collision checks. The baseline in
the same run: the same table one stop at a time (per stop, the fruit in its
base frame through :func:`cukekin.graspable` with a checker of that stop's own
scene), the way a user without the batch would write it; timed on the first
20 stops and scaled.
"""

from __future__ import annotations

import time

import numpy as np

import cukekin as ck

from ._timing import median_seconds

STOPS = 200
BASELINE_STOPS = 20


def _setup(fruit: int, spacing: float) -> tuple[ck.CucumberArm, ck.Rail, ck.PlantRow, np.ndarray]:
    row, rail = ck.rail_row(fruit, seed=1, plant_spacing=spacing)
    stops = np.linspace(rail.s_min, rail.s_max, STOPS)
    return ck.CucumberArm(), rail, row, stops


class RowReach:
    """``row_reach`` of N fruit x 200 stops with the plant row's scene."""

    params = [[100, 1000], [0.25, 0.1]]
    param_names = ["fruit", "plant_spacing"]

    def setup(self, fruit: int, plant_spacing: float) -> None:
        self.arm, self.rail, self.row, self.stops = _setup(fruit, plant_spacing)
        self.fruit = self.row.fruit_centers
        self.table = self._run()

    def _run(self) -> ck.RowReach:
        return ck.row_reach(
            self.arm,
            self.rail,
            self.fruit,
            stops=self.stops,
            scene=self.row.scene,
            names=self.row.fruit_names,
        )

    def time_row_reach(self, fruit: int, plant_spacing: float) -> None:
        self._run()

    def track_pairs_per_second(self, fruit: int, plant_spacing: float) -> float:
        seconds = median_seconds(self._run, repeat=3)
        return fruit * STOPS / seconds

    def track_reachable_fruit(self, fruit: int, plant_spacing: float) -> float:
        return float((self.table.reasons() == ck.Reach.OK).sum())

    def track_baseline_ratio(self, fruit: int, plant_spacing: float) -> float:
        """Per-stop loop (checker per stop) time over the batch's, both for all 200 stops."""
        batch = median_seconds(self._run, repeat=3)
        start = time.perf_counter()
        for s in self.stops[:BASELINE_STOPS]:
            frame = self.rail.base_to_greenhouse(s)
            inverse = np.linalg.inv(frame)
            local = self.fruit @ inverse[:3, :3].T + inverse[:3, 3]
            scene = ck.Scene()
            for obstacle in self.row.scene.obstacles:
                scene.add(obstacle)
            moved = _moved_scene(scene, inverse)
            checker = ck.CollisionChecker(self.arm, moved)
            ck.graspable(
                self.arm,
                local,
                checker=checker,
                touches=list(self.row.fruit_names),
                home=self.table.home,
            )
        loop = (time.perf_counter() - start) * STOPS / BASELINE_STOPS
        return loop / batch

    def teardown(self, fruit: int, plant_spacing: float) -> None:
        t = self.table
        if t.status.shape != (self.fruit.shape[0], STOPS):
            raise AssertionError("table of the wrong shape")
        finite = np.isfinite(t.cycle_time)
        if not np.array_equal(finite, t.reachable) or not (t.cycle_time[finite] > 0).all():
            raise AssertionError("cycle times must be finite and > 0 exactly where reachable")
        if not t.reachable.any():
            raise AssertionError("no fruit of the generated row reachable")


def _moved_scene(scene: ck.Scene, transform: np.ndarray) -> ck.Scene:
    """The plant row's capsules in another frame (the baseline's per-stop scene)."""
    out = ck.Scene()
    r, t = transform[:3, :3], transform[:3, 3]
    for obstacle in scene.obstacles:
        assert isinstance(obstacle, ck.CapsuleObstacle)
        p0 = r @ np.asarray(obstacle.p0) + t
        p1 = r @ np.asarray(obstacle.p1) + t
        out.add_capsule(p0, p1, obstacle.radius, obstacle.name)
    return out


class ChooseStops:
    """The stop choice on a 500-fruit row, candidate stops every 10 cm: exact against greedy."""

    params = [["exact", "greedy"], ["stops", "time"]]
    param_names = ["method", "objective"]

    def setup(self, method: str, objective: str) -> None:
        row, rail = ck.rail_row(500, seed=1)
        self.table = ck.row_reach(
            ck.CucumberArm(),
            rail,
            row.fruit_centers,
            spacing=0.1,
            scene=row.scene,
            names=row.fruit_names,
        )
        self.choice = self._run(method, objective)

    def _run(self, method: str, objective: str) -> ck.StopChoice:
        return ck.choose_stops(self.table, method=method, objective=objective)  # type: ignore[arg-type]

    def time_choose_stops(self, method: str, objective: str) -> None:
        self._run(method, objective)

    def track_stops(self, method: str, objective: str) -> float:
        return float(self.choice.stops.size)

    def teardown(self, method: str, objective: str) -> None:
        picked = self.choice.assignment >= 0
        if not np.array_equal(picked, self.table.reachable.any(axis=1)):
            raise AssertionError("a reachable fruit left out, or an unreachable one assigned")
        if not self.table.reachable[np.flatnonzero(picked), self.choice.assignment[picked]].all():
            raise AssertionError("a fruit assigned to a stop that does not reach it")
