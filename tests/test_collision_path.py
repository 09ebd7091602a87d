"""Path checks between samples: the motion bound, segments, trajectories, polylines."""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck
from tests.collision_oracle import geometry_model
from tests.robots import UR5_URDF, robot_arm, robot_file

DENSE = 0.002  # [rad] joint step of the dense reference check


def _dense(checker: ck.CollisionChecker, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    steps = max(2, int(np.ceil(np.abs(b - a).max() / DENSE)) + 1)
    s = np.linspace(0.0, 1.0, steps)[:, None]
    return np.asarray(checker.free(a + s * (b - a)))


@pytest.fixture(scope="module")
def checker() -> ck.CollisionChecker:
    return ck.CollisionChecker(ck.CucumberArm(), ck.plant_row(seed=2).scene)


def test_motion_weights_bound_every_point(checker: ck.CollisionChecker) -> None:
    arm = checker.arm
    weights = checker.motion_weights()
    assert weights.shape == (len(checker.shapes), arm.n) and (weights >= 0).all()
    rng = np.random.default_rng(0)
    model, data = arm.model, arm.model.createData()
    import pinocchio as pin

    for _ in range(50):
        q = rng.uniform(arm.lower, arm.upper)
        dq = rng.normal(size=arm.n) * 0.05
        positions = []
        for value in (q, q + dq):
            pin.forwardKinematics(model, data, value)
            placed = []
            for shape in checker.shapes:
                world = data.oMi[shape.joint].homogeneous @ shape.transform_shape_to_joint
                # The shape's origin and the far corner of its bounding ball along x.
                placed.append(world[:3, 3])
                placed.append(world[:3, 3] + world[:3, 0] * shape.bounding_radius)
            positions.append(np.array(placed))
        moved = np.linalg.norm(positions[1] - positions[0], axis=1).reshape(-1, 2).max(axis=1)
        assert (moved <= weights @ np.abs(dq) + 1e-12).all()


def _pair_distances(checker: ck.CollisionChecker, q: np.ndarray) -> np.ndarray:
    """Pinocchio's distance [m] of each self pair (an empty scene: the pairs alone)."""
    import pinocchio as pin

    model, data = checker.arm.model, checker.arm.model.createData()
    geometry = geometry_model(checker)
    gdata = pin.GeometryData(geometry)
    pin.computeDistances(model, data, geometry, gdata, q)
    return np.array([r.min_distance for r in gdata.distanceResults])


@pytest.mark.parametrize("robot", ["cucumber", "ur5"])
def test_pair_weights_bound_how_fast_a_self_pair_approaches(robot: str) -> None:
    if robot == "ur5":
        arm = robot_arm("ur5")
        urdf = robot_file(UR5_URDF)
        pair_checker = ck.CollisionChecker(
            arm,
            ck.Scene(),
            package_dirs=[urdf.parents[4]],
            end_effector=ck.default_end_effector(arm),  # asked for: a UR5 has none unasked
        )
    else:
        arm = ck.CucumberArm()
        pair_checker = ck.CollisionChecker(arm, ck.Scene())
    weights, pairs = pair_checker.motion_weights(), pair_checker._pair_weights()
    a, b = pair_checker._pair_columns
    assert pairs.shape == (a.size, arm.n) and (pairs <= weights[a] + weights[b]).all()
    common = (pairs == 0.0) & (weights[a] > 0.0)  # left out: on both chains
    assert common.any()
    rng = np.random.default_rng(3)
    lower, upper = np.maximum(arm.lower, -np.pi), np.minimum(arm.upper, np.pi)
    for _ in range(8):
        q = rng.uniform(lower, upper)
        before = _pair_distances(pair_checker, q)
        dq = rng.normal(size=arm.n) * 0.05
        after = _pair_distances(pair_checker, q + dq)
        assert (np.abs(after - before) <= pairs @ np.abs(dq) + 1e-6).all()
        for p in np.flatnonzero(common.any(axis=1))[:6]:  # the common joints alone: rigid
            moved = np.where(common[p], dq, 0.0)
            np.testing.assert_allclose(
                _pair_distances(pair_checker, q + moved)[p], before[p], atol=1e-6
            )
    if robot == "ur5":  # the gripper against wrist_1 moves with the two last joints only
        names = [shape.name for shape in pair_checker.shapes]
        gripper = [
            k
            for k, (i, j) in enumerate(zip(a, b, strict=True))
            if names[i].startswith("wrist_1") and names[j].startswith("end_effector/")
        ]
        assert len(gripper) == 4  # palm, fingers, cutter
        assert (pairs[gripper][:, :4] == 0.0).all() and (pairs[gripper][:, 4:] > 0.0).all()


def test_a_collision_between_free_samples_is_found(checker: ck.CollisionChecker) -> None:
    arm = checker.arm
    a = np.array([-0.9, 0.6, -0.9, 0.3])
    b = np.array([0.9, 0.6, -0.9, 0.3])
    scene = checker.scene
    middle = arm.fk(0.5 * (a + b))[:3, 3]
    scene.add_sphere(middle, 0.004, name="thin")
    narrow = ck.CollisionChecker(arm, ck.Scene())
    narrow_scene = ck.Scene()
    narrow_scene.add_sphere(middle, 0.004, name="thin")
    narrow = ck.CollisionChecker(arm, narrow_scene)
    assert narrow.free(np.stack([a, b])).all()
    report = narrow.check_segment(a, b)
    assert not report.ok and report.between and report.sample == 0
    assert report.pair is not None and report.pair[1] == "thin"
    assert report.fraction is not None and 0.0 < report.fraction < 1.0
    assert report.time is None  # an untimed segment
    assert report.q is not None and not narrow.free(report.q)
    assert not _dense(narrow, a, b).all()
    # The clearance is the colliding configuration's, not the free samples' (was positive).
    assert report.clearance is not None and report.clearance <= narrow.margin
    assert report.min_clearance == report.clearance
    np.testing.assert_allclose(report.clearance, narrow.clearance(report.q))
    timed = narrow.check_segment(a, b, duration=2.5)
    assert timed.time == pytest.approx(2.5 * report.fraction)  # seconds
    with pytest.raises(ck.InvalidArgumentError, match=r"^duration"):
        narrow.check_segment(a, b, duration=-1.0)


def test_a_colliding_goal_is_at_the_end_of_the_segment(checker: ck.CollisionChecker) -> None:
    arm = checker.arm
    a = np.array([-1.5, 1.5, -1.5, 1.5])
    b = np.array([0.0, 0.6, -0.9, 0.3])
    scene = ck.Scene()
    scene.add_sphere(arm.fk(b)[:3, 3], 0.02, name="fruit")
    report = ck.CollisionChecker(arm, scene).check_segment(a, b, duration=3.0)
    assert not report.ok and report.fraction is not None and report.time is not None
    assert report.clearance is not None and report.clearance <= 0.0
    if report.sample == 1:
        assert report.fraction == 1.0 and report.time == 3.0
    else:  # found on the way in, before the goal
        assert 0.0 <= report.fraction <= 1.0 and report.time == pytest.approx(3 * report.fraction)


def test_free_segments_are_free_when_sampled_densely(checker: ck.CollisionChecker) -> None:
    arm = checker.arm
    rng = np.random.default_rng(4)
    proven = 0
    for _ in range(40):
        a, b = rng.uniform(arm.lower, arm.upper, (2, arm.n))
        b = a + 0.3 * (b - a)
        report = checker.check_segment(a, b)
        dense = _dense(checker, a, b)
        if report.ok:
            proven += 1
            assert dense.all()
        elif not report.between:
            assert report.sample is not None and not dense[0 if report.sample == 0 else -1]
    assert proven >= 5


def test_trajectory_report_names_sample_time_and_pair() -> None:
    arm = ck.CucumberArm()
    a = np.array([-0.9, 0.6, -0.9, 0.3])
    b = np.array([0.9, 0.6, -0.9, 0.3])
    move = ck.cycloidal(a, b, 1.0, ck.controller_clock(1.0)[0])
    hit = arm.fk(move.q[37])[:3, 3]
    scene = ck.Scene()
    scene.add_sphere(hit + np.array([0.0, 0.0, 0.05]), 0.03, name="leaf")
    checker = ck.CollisionChecker(arm, scene)
    report = checker.check(move)
    assert not report.ok and report.pair is not None and report.pair[1] == "leaf"
    assert report.sample is not None and report.time is not None
    assert move.t[report.sample] <= report.time <= move.t[report.sample + 1]
    # Nothing before that time collides (checked densely on the samples before it).
    assert checker.free(move.q[: report.sample]).all()
    clear = ck.CollisionChecker(arm, ck.Scene()).check(move)
    assert clear.ok and clear.sample is None and clear.pair is None


def test_a_colliding_sample_is_reported_as_such() -> None:
    arm = ck.CucumberArm()
    q = np.array([[0.0, 0.3, -0.5, 0.2], [0.1, 0.3, -0.5, 0.2], [0.2, 0.3, -0.5, 0.2]])
    scene = ck.Scene()
    scene.add_sphere(arm.fk(q[1])[:3, 3], 0.02, name="fruit")
    report = ck.CollisionChecker(arm, scene).check_path(q)
    assert not report.ok and report.sample in (0, 1)
    assert report.pair is not None and report.pair[1] == "fruit"
    assert report.min_clearance < 0


def test_margin_makes_the_check_stricter() -> None:
    arm = ck.CucumberArm()
    scene = ck.Scene()
    q = np.array([0.0, 0.5, -0.6, 0.1])
    tip = arm.fk(q)[:3, 3]
    scene.add_sphere(tip + np.array([0.0, 0.0, 0.15]), 0.02, name="ball")
    d = float(ck.CollisionChecker(arm, scene).clearance(q))
    assert 0.0 < d < 0.2
    assert ck.CollisionChecker(arm, scene, margin=0.5 * d).check_path(q[None]).ok
    report = ck.CollisionChecker(arm, scene, margin=1.5 * d).check_path(q[None])
    assert not report.ok and report.sample == 0


def test_bad_input(checker: ck.CollisionChecker) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="trajectory"):
        checker.check(np.zeros((3, 4)))  # type: ignore[arg-type]
    with pytest.raises(ck.ShapeError, match="q_goal"):
        checker.check_segment(np.zeros(4), np.zeros(3))
    with pytest.raises(ck.ShapeError, match="q"):
        checker.check_path(np.zeros(4))


def test_per_pair_margins_of_the_core(checker: ck.CollisionChecker) -> None:
    arm = checker.arm
    q = np.random.default_rng(4).uniform(arm.lower, arm.upper, (300, arm.n))
    width = len(checker.shapes) + checker._pair_columns[0].size
    for extra in (0.0, 0.01, 0.05):
        same = np.full((q.shape[0], width), extra)
        np.testing.assert_array_equal(
            checker._free_extra(q, same), checker._free(q, checker.margin + extra)
        )
    # A margin on the self pairs alone is the self check's: scene pairs at -1 m never hit.
    pairs_only = np.full((q.shape[0], width), -1.0)
    pairs_only[:, len(checker.shapes) :] = 0.0
    alone = ck.CollisionChecker(arm, ck.Scene())
    np.testing.assert_array_equal(checker._free_extra(q, pairs_only), alone.free(q))
