"""CollisionChecker against Pinocchio + coal on the same geometry, and its errors."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from tests.collision_oracle import geometry_model
from tests.sigint import interrupt_script


def _scene() -> ck.Scene:
    row = ck.plant_row(plants=4, fruit_per_plant=2, seed=1)
    scene = row.scene
    rotation = pin.rpy.rpyToMatrix(0.3, -0.2, 0.5)
    scene.add_box((0.45, -0.35, 0.35), (0.12, 0.2, 0.08), rotation, name="crate")
    scene.add_sphere((0.5, 0.3, 0.6), 0.06, name="leaf")
    rng = np.random.default_rng(0)
    scene.add_points(rng.uniform((0.55, -0.1, 0.2), (0.65, 0.1, 0.4), (40, 3)), 0.01, name="cloud")
    return scene


def _configs(arm: ck.Arm, count: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.lower, arm.upper, (count, arm.n))


def _reference(checker: ck.CollisionChecker, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio's minimum distance and collision flag per configuration (a Python loop)."""
    model = checker.arm.model
    data = model.createData()
    geometry = geometry_model(checker)
    gdata = pin.GeometryData(geometry)
    for request in gdata.collisionRequests:
        request.security_margin = checker.margin
    for request in gdata.distanceRequests:
        request.gjk_tolerance = checker.gjk_tolerance
    distance = np.empty(len(q))
    collides = np.empty(len(q), dtype=bool)
    for i, row in enumerate(q):
        pin.computeDistances(model, data, geometry, gdata, row)
        distance[i] = min(r.min_distance for r in gdata.distanceResults)
        collides[i] = pin.computeCollisions(model, data, geometry, gdata, row, False)
    return distance, collides


@pytest.mark.parametrize("margin", [0.0, 0.02])
def test_matches_pinocchio_on_the_cucumber_arm(margin: float) -> None:
    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, _scene(), margin=margin)
    q = _configs(arm, 300)
    ours = checker.clearance(q)
    free = checker.free(q)
    reference, collides = _reference(checker, q)
    positive = reference > 0.0
    assert positive.sum() > 50 and (~free).sum() > 20  # both cases are exercised
    np.testing.assert_allclose(ours[positive], reference[positive], rtol=0.0, atol=1e-6)
    np.testing.assert_array_equal(free, ~collides)
    np.testing.assert_array_equal(free, ours > margin)


def test_self_collision_pairs_are_checked() -> None:
    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, ck.Scene())
    pairs = set(checker.self_pairs)
    assert ("link2_0", "end_effector/palm") in pairs
    assert ("link1_0", "link3_0") in pairs
    names = {s.name for s in checker.shapes}
    assert {"end_effector/palm", "end_effector/cutter"} <= names
    q = _configs(arm, 400, seed=2)
    reference, collides = _reference(checker, q)
    np.testing.assert_array_equal(checker.free(q), ~collides)
    positive = reference > 0
    np.testing.assert_allclose(checker.clearance(q)[positive], reference[positive], atol=1e-6)
    off = ck.CollisionChecker(arm, ck.Scene(), self_collision=False)
    assert off.free(q).all()
    assert np.isinf(off.clearance(q)).all()


def test_adjacent_links_are_not_pairs() -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    model = checker.arm.model
    for a, b in checker.self_pairs:
        ja = next(s.joint for s in checker.shapes if s.name == a)
        jb = next(s.joint for s in checker.shapes if s.name == b)
        assert ja != jb and model.parents[ja] != jb and model.parents[jb] != ja


def test_batch_shapes_and_nearest_pair() -> None:
    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, _scene())
    q = _configs(arm, 15).reshape(3, 5, 4)
    assert checker.free(q).shape == (3, 5)
    assert checker.clearance(q).shape == (3, 5)
    assert checker.free(q[0, 0]).shape == ()
    np.testing.assert_array_equal(checker.clearance(q)[1], checker.clearance(q[1]))
    distance, pair = checker.nearest(q[0, 0])
    assert distance == checker.clearance(q[0, 0])
    assert pair[0] in {s.name for s in checker.shapes}


def test_points_are_named_by_index() -> None:
    arm = ck.CucumberArm()
    scene = ck.Scene()
    q = np.array([0.0, 0.4, -0.5, 0.1])
    tip = arm.fk(q)[:3, 3]
    scene.add_points(np.array([tip + np.array([0.0, 0.0, 1.0]), tip]), 0.005, name="cloud")
    distance, pair = ck.CollisionChecker(arm, scene).nearest(q)
    assert distance < 0 and pair[1] == "cloud[1]"


def test_the_scene_is_a_snapshot() -> None:
    scene = ck.Scene()
    checker = ck.CollisionChecker(ck.CucumberArm(), scene, self_collision=False)
    scene.add_sphere((0.0, 0.0, 0.3), 0.2)
    assert checker.free([0.0, 0.3, -0.3, 0.0])
    assert len(checker.scene) == 0
    fruit = ck.plant_row().scene
    held = ck.CollisionChecker(ck.CucumberArm(), fruit).without("fruit0_0", "wire")
    assert "fruit0_0" not in held.scene.names and "stem0" in held.scene.names


def test_urdf_arm_uses_its_collision_geometry() -> None:
    arm = ck.Arm.from_urdf(ck.CucumberArm().urdf, "tool")
    checker = ck.CollisionChecker(arm, _scene())
    links = [s for s in checker.shapes if not s.name.startswith("end_effector/")]
    assert links and all(s.kind == "cylinder" for s in links)
    q = _configs(arm, 100, seed=5)
    _, collides = _reference(checker, q)
    np.testing.assert_array_equal(checker.free(q), ~collides)


def test_model_arm_gets_capsules_along_its_chain() -> None:
    arm = ck.Arm.from_model(ck.CucumberArm().model, "tool")
    checker = ck.CollisionChecker(arm, _scene())
    links = [s for s in checker.shapes if not s.name.startswith("end_effector/")]
    assert links and all(s.kind == "capsule" for s in links)
    q = _configs(arm, 100, seed=6)
    _, collides = _reference(checker, q)
    np.testing.assert_array_equal(checker.free(q), ~collides)


def test_many_obstacles_and_a_large_cloud() -> None:
    arm = ck.CucumberArm()
    rng = np.random.default_rng(3)
    scene = ck.Scene()
    cloud = rng.uniform((0.7, -1.0, 0.0), (1.0, 1.0, 1.5), (100_000, 3))
    scene.add_points(cloud, 0.004, name="plant")
    checker = ck.CollisionChecker(arm, scene)
    q = _configs(arm, 64, seed=7)
    distance = checker.clearance(q)
    # Brute force over the cloud for the end-effector's palm is too slow; the tool point
    # against every point bounds the clearance from above instead.
    tips = arm.fk(q)[:, :3, 3]
    nearest = np.array([np.linalg.norm(cloud - tip, axis=1).min() for tip in tips]) - 0.004
    assert (distance <= nearest + 1e-9).all()
    assert np.array_equal(checker.free(q), distance > 0.0)


_ARM = ck.CucumberArm()
_BAD: list[tuple[dict[str, Any], str]] = [
    ({"arm": "arm"}, "arm"),
    ({"scene": []}, "scene"),
    ({"margin": -0.1}, "margin"),
    ({"self_collision": 1}, "self_collision"),
    ({"end_effector": 3}, "end_effector"),
]


@pytest.mark.parametrize(("change", "argument"), _BAD)
def test_bad_construction(change: dict[str, Any], argument: str) -> None:
    kwargs: dict[str, Any] = {"arm": _ARM, "scene": ck.Scene(), **change}
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.CollisionChecker(kwargs.pop("arm"), kwargs.pop("scene"), **kwargs)
    assert info.value.argument == argument
    assert argument in str(info.value)


def test_bad_configurations() -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    with pytest.raises(ck.ShapeError, match="q"):
        checker.free([0.0, 0.0, 0.0])
    with pytest.raises(ck.NonFiniteError, match="q"):
        checker.clearance([0.0, np.nan, 0.0, 0.0])
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        checker.nearest(np.zeros((2, 4)))


def test_end_effector_shapes() -> None:
    eye = np.eye(4)
    shape = ck.EndEffectorShape("probe", "sphere", (0.01,), eye)
    with pytest.raises(ck.InvalidArgumentError, match="kind"):
        ck.EndEffectorShape("x", "cone", (0.01,))  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="params"):
        ck.EndEffectorShape("x", "box", (0.01,))
    with pytest.raises(ck.InvalidArgumentError, match="params"):
        ck.EndEffectorShape("x", "sphere", (-0.01,))
    with pytest.raises(ck.InvalidArgumentError, match="transform_shape_to_tool"):
        ck.EndEffectorShape("x", "sphere", (0.01,), 2 * eye)
    with pytest.raises(ck.InvalidArgumentError, match="shapes"):
        ck.EndEffector((shape, shape))
    arm = ck.CucumberArm()
    bare = ck.CollisionChecker(arm, ck.Scene(), end_effector=ck.EndEffector((shape,)))
    assert [s.name for s in bare.shapes][-1] == "end_effector/probe"


def test_threads_share_a_checker() -> None:
    from concurrent.futures import ThreadPoolExecutor

    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, _scene())
    batches = [_configs(arm, 300, seed=k) for k in range(8)]
    alone = [(checker.free(q), checker.clearance(q)) for q in batches]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda q: (checker.free(q), checker.clearance(q)), batches))
    for (free_a, d_a), (free_b, d_b) in zip(alone, together, strict=True):
        np.testing.assert_array_equal(free_a, free_b)
        np.testing.assert_array_equal(d_a, d_b)


_SPIN = """
import signal, sys, time, numpy as np, cukekin as ck
arm = ck.CucumberArm()
checker = ck.CollisionChecker(arm, ck.plant_row(plants=4, fruit_per_plant=2, seed=1).scene)
q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (64, arm.n))
q = np.tile(q[checker.free(q)], ({repeat}, 1))  # free rows: every pair is looked at
# The whole batch's time at this moment's load, from 1/128 of it (the batch itself takes
# 2-4 s with the fused kernel, more under load: too long to run twice).
part = q[: len(q) // 128]
start = time.monotonic()
checker.{method}(part)
whole = 128 * (time.monotonic() - start)
# The front's checks of q (numpy, holding the GIL: a signal waits for them) once before,
# so that their temporaries' memory is the allocator's already: ~0.15 s then, not ~0.85.
arm.check_q(q)
# A shell's background job starts with SIGINT ignored, and Python then installs no handler.
signal.signal(signal.SIGINT, signal.default_int_handler)
print("ready", flush=True)
try:
    checker.{method}(q)
except KeyboardInterrupt:
    print(f"interrupted {{time.monotonic():.6f}} {{whole:.6f}}", flush=True)
    sys.exit(3)
sys.exit(0)
"""


@pytest.mark.parametrize(("method", "repeat"), [("free", 2**17), ("clearance", 2**14)])
def test_ctrl_c_stops_a_batch_promptly(method: str, repeat: int) -> None:
    # The batches never polled for signals: a big one ran to its end through Ctrl-C.
    # The signal 1 s in: past the front's checks of q, well before the batch's end (2-4 s
    # quiet, the free rows decided by the fused kernel).
    script = _SPIN.format(method=method, repeat=repeat)
    code, out, err, sent = interrupt_script(script, delay=1.0)
    assert code == 3, err
    assert out.startswith("interrupted"), out
    raised, whole = (float(word) for word in out.split()[1:])
    # The child's time of the raise less the sending: ~0.1 s on a quiet machine; under load
    # (1.16 s at load 7 failed a fixed 1 s) within a tenth of the whole batch's time then,
    # which a batch that ran on to its end (0.5 s sent after its start) could not keep.
    latency = raised - sent
    assert latency < max(1.0, whole / 10), (latency, whole)


_BUILD = """
import signal, sys, time, numpy as np, cukekin as ck
from cukekin.collision import _core
arm = ck.CucumberArm()
scene = ck.Scene()
scene.add_points(np.random.default_rng(0).uniform(-1, 1, (ck.MAX_SCENE_POINTS, 3)), 0.004)
built = {}
core = _core.CoreChecker
def keep(*args):  # the core's arguments, then one build timed
    built["args"] = args
    started = time.perf_counter()
    checker = core(*args)
    built["time"] = time.perf_counter() - started
    return checker
_core.CoreChecker = keep
ck.CollisionChecker(arm, scene)
signal.signal(signal.SIGINT, signal.default_int_handler)
print("ready", flush=True)  # the arrays ready: the signal comes inside the C++ build
try:
    core(*built["args"])
except KeyboardInterrupt:
    print(f"interrupted {time.monotonic():.6f} {built['time']:.6f}", flush=True)
    sys.exit(3)
sys.exit(0)
"""


def test_ctrl_c_stops_building_a_checker_of_a_big_cloud() -> None:
    # The core's constructor held the GIL and never polled: a cloud of 4e6 points took
    # 16-27 s to build through Ctrl-C (the cap is now MAX_SCENE_POINTS).
    code, out, err, sent = interrupt_script(_BUILD, delay=0.1)
    assert code == 3, err
    assert out.startswith("interrupted"), out
    _, raised, build = out.split()
    latency = float(raised) - sent
    # Well within one build (a build without polls runs to its end first).
    assert latency < 0.3 * float(build), (latency, build)


def test_pair_names_refuses_indices_outside_the_shapes_and_rows() -> None:
    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, _scene())
    shapes, rows = len(checker.shapes), int(checker._rows.owner.shape[0])
    assert checker.pair_names(-1, -1) == ("", "")
    assert checker.pair_names(0, -1) == (checker.shapes[0].name, checker.shapes[0].name)
    assert checker.pair_names(shapes - 1, rows - 1)[0] == checker.shapes[-1].name
    bad = [(99, 99), (-1, 0), (0, -1 - shapes), (shapes, 0), (0, rows), (-2, -1), (-1, 5)]
    for a, o in bad:
        with pytest.raises(ck.BatchIndexError) as info:
            checker.pair_names(a, o)
        assert info.value.argument in {"arm", "other"}
        assert isinstance(info.value, IndexError)  # as a Python index was
    odd: list[tuple[Any, Any]] = [(True, 0), (0, 1.0), (0, "1")]
    for a, o in odd:
        with pytest.raises(ck.BatchIndexError, match="an integer index"):
            checker.pair_names(a, o)
    index: Any = np.int32(0)  # what the core's int32 arrays hold
    assert checker.pair_names(index, np.int64(0).item())[0] == checker.shapes[0].name


def test_nearest_of_a_batch_is_a_shape_error_showing_its_shape() -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), _scene())
    for q in (np.zeros((2, 4)), np.zeros((3, 1, 4))):
        with pytest.raises(ck.ShapeError, match="q") as info:
            checker.nearest(q)
        assert info.value.got == f"shape {q.shape}"
