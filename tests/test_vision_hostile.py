"""Hostile input to the vision package: odd arrays, huge values, threads, Ctrl-C mid-loop."""

from __future__ import annotations

import math
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import cukekin as ck
from cukekin.vision import (
    JointPlant,
    MountedCamera,
    RateLimits,
    VisualServo,
    calibrate_hand_eye,
    default_camera,
    default_mount,
    locate_fruit,
    look_pose,
    paper_scenario,
    run_servo,
    run_servo_over_can,
)

CAMERA = default_camera()
ARM = ck.CucumberArm()
Q = look_pose(ARM)
MOUNTED = MountedCamera(CAMERA, ARM, default_mount(ARM, Q))


def test_rate_basis_of_any_arm_is_the_identity_and_read_only() -> None:
    from tests.robots import robot_arm

    basis = robot_arm("ur5").rate_basis
    np.testing.assert_array_equal(basis, np.eye(6))
    assert not basis.flags.writeable
    assert ARM.rate_basis.shape == (4, 3) and not ARM.rate_basis.flags.writeable
    np.testing.assert_array_equal(np.array([0, 1, 1, 1]) @ ARM.rate_basis, np.zeros(3))


def test_empty_batches_come_back_empty() -> None:
    assert CAMERA.project(np.empty((0, 3))).shape == (0, 2)
    assert CAMERA.normalized(np.empty((0, 2))).shape == (0, 2)
    assert CAMERA.back_project(np.empty((0, 2)), np.empty(0)).shape == (0, 3)
    assert MOUNTED.in_view(np.empty((0, 3)), Q).shape == (0,)


def test_depths_that_do_not_fit_are_refused() -> None:
    with pytest.raises(ck.ShapeError, match="depth"):
        CAMERA.back_project(np.zeros((3, 2)) + 300, np.ones(2))
    with pytest.raises(ck.InvalidArgumentError, match="depth"):
        CAMERA.back_project([300.0, 200.0], 1e300)
    with pytest.raises(ck.InvalidArgumentError, match="depth"):
        locate_fruit(MOUNTED, Q, [320.0, 240.0], 1e300)
    with pytest.raises(ck.ShapeError, match="q_std"):
        locate_fruit(MOUNTED, Q, [320.0, 240.0], 0.2, q_std=[1e-3, 1e-3])


def test_goals_and_states_that_would_overflow_are_refused() -> None:
    servo = VisualServo(MOUNTED, "ibvs")
    with pytest.raises(ck.InvalidArgumentError, match="goal"):
        servo.rates(Q, [320.0, 240.0], 0.2, [0.0, 0.0, -1e308])
    limits = RateLimits.of(ARM, 0.01)
    with pytest.raises(ck.NonFiniteError):
        limits.next_setpoint(np.full(4, np.nan), np.zeros(4), np.zeros(4))
    with pytest.raises(ck.InvalidArgumentError, match="duration"):
        JointPlant(np.zeros(4)).advance(np.zeros(4), 1e9)  # would take 1e12 steps
    with pytest.raises(ck.ShapeError, match="hand_eye_error"):
        paper_scenario(hand_eye_error=(1e-3,))  # type: ignore[arg-type]


def test_too_many_hand_eye_poses_are_refused_before_any_work() -> None:
    many = np.broadcast_to(np.eye(4), (2**20, 4, 4))
    with pytest.raises(ck.ShapeError, match="MAX_POSES"):
        calibrate_hand_eye(many, many)


def test_wrong_types_are_named() -> None:
    scenario = paper_scenario()
    servo = scenario.servo()
    with pytest.raises(ck.InvalidArgumentError, match="world"):
        run_servo(servo, "world", JointPlant(Q), np.zeros(3))  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="plant"):
        run_servo(servo, scenario.world, Q, np.zeros(3))  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="servo"):
        run_servo_over_can(None, scenario.world, np.zeros(3), Q)  # type: ignore[arg-type]


def test_threads_project_alike() -> None:
    rng = np.random.default_rng(0)
    points = CAMERA.back_project(
        rng.uniform([0, 0], [639, 479], (20_000, 2)), rng.uniform(0.1, 2, 20_000)
    )
    expected = CAMERA.project(points)
    with ThreadPoolExecutor(4) as pool:
        for got in pool.map(lambda _: CAMERA.project(points), range(8)):
            np.testing.assert_array_equal(got, expected)


def test_ctrl_c_in_the_can_loop_leaves_no_joint_running(channel: str) -> None:
    pytest.importorskip("can")
    scenario = paper_scenario()
    servo = scenario.servo()
    world = scenario.world
    calls = {"n": 0}
    real_observe = world.observe

    def observe(q: np.ndarray, t: float = 0.0) -> object:
        calls["n"] += 1
        if calls["n"] == 5:
            raise KeyboardInterrupt
        return real_observe(q, t)

    object.__setattr__(world, "observe", observe)
    before = {t.name for t in threading.enumerate()}
    with pytest.raises(KeyboardInterrupt):
        run_servo_over_can(servo, world, scenario.goal(servo), Q, channel=channel)
    left = {t.name for t in threading.enumerate() if t.is_alive()} - before
    assert not [name for name in left if name.startswith("sim-")]


def test_nan_rate_requests_are_stops() -> None:
    limits = RateLimits.of(ARM, 0.01)
    q, dq = limits.next_setpoint(Q, np.zeros(4), np.array([math.nan, math.inf, -math.inf, 1.0]))
    assert np.isfinite(q).all() and abs(dq[0]) == 0.0 and abs(dq[1]) == 0.0


@pytest.mark.parametrize(
    "cls",
    [ck.vision.BehindCameraError, ck.vision.DegenerateMotionError, ck.SingularInteractionError],
)
def test_vision_errors_take_junk_and_pickle(cls: type[ck.CukekinError]) -> None:
    import pickle

    arity = {"BehindCameraError": 4, "DegenerateMotionError": 2, "SingularInteractionError": 2}
    for junk in (None, object(), "x", math.nan, [1, 2], 2**1100):
        error = cls(*([junk] * arity[cls.__name__]))
        assert isinstance(str(error), str)
    error = cls(*(["points", (1, 2), -0.5, 1e-4][: arity[cls.__name__]]))
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is cls and str(again) == str(error)
    assert issubclass(cls, ValueError) == issubclass(cls, ck.InvalidArgumentError)


def _run_python(code: str) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter with a timeout (a hang fails, it does not block)."""
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )


@pytest.mark.parametrize("rate", ["math.nan", "math.inf", "1e300"])
def test_a_stop_ramp_from_a_bad_rate_is_refused_not_a_hang(rate: str) -> None:
    """It looped forever: each step took amax h off a rate that never reached 0."""
    done = _run_python(
        "import math, numpy as np, cukekin as ck\n"
        "from cukekin.vision import RateLimits, look_pose\n"
        "arm = ck.CucumberArm()\n"
        "limits = RateLimits.of(arm, 0.01)\n"
        "try:\n"
        f"    limits.stop_ramp(look_pose(arm), np.array([{rate}, 0.0, 0.0, 0.0]))\n"
        "except ck.InvalidArgumentError as error:\n"
        "    assert 'dq' in str(error), error\n"
        "    print('refused')\n"
    )
    assert done.stdout.strip() == "refused", done.stderr


def test_limits_too_slow_to_stop_are_refused() -> None:
    """amax = 1e-9 made every stop ramp 5e10 rows long (a hang, then out of memory)."""
    with pytest.raises(ck.InvalidArgumentError, match="amax"):
        RateLimits.of(ARM, 0.01, amax=1e-9)
    with pytest.raises(ck.InvalidArgumentError, match="vmax"):  # built directly: checked too
        RateLimits(ARM, np.full(4, -1.0), np.ones(4), 0.01)


def test_a_set_point_from_outside_the_limits_is_refused() -> None:
    """From q outside its limits the next set-point jumped to the limit: 843 rad/s."""
    limits = RateLimits.of(ARM, 0.01)
    with pytest.raises(ck.JointLimitError, match="waist"):
        limits.next_setpoint(np.array([10.0, 1.0, -1.0, 0.0]), np.zeros(4), np.ones(4))
    with pytest.raises(ck.InvalidArgumentError, match="dq"):
        limits.next_setpoint(Q, np.full(4, 100.0), np.zeros(4))
    q, dq = limits.next_setpoint(list(Q), [0.0] * 4, [1.0] * 4)  # lists: no TypeError
    assert np.isfinite(q).all() and (np.abs(dq) <= limits.vmax).all()


def test_points_far_off_axis_are_refused_not_nan() -> None:
    """The distortion polynomial overflowed: project returned NaN pixels for a finite point."""
    with pytest.raises(ck.InvalidArgumentError, match="points"):
        CAMERA.project([[0.0, 0.0, 1.0], [1e200, 0.0, 1.0]])
    with pytest.raises(ck.InvalidArgumentError, match="points"):
        CAMERA.project_jacobian([1e200, 0.0, 1.0])
    assert not CAMERA.in_view([1e200, 0.0, 1.0])


def test_a_ghost_beyond_the_lens_fold_is_not_in_view() -> None:
    """58 deg off axis (the half field is 28 deg), a strong barrel lens images it at u = 543."""
    barrel = ck.vision.PinholeCamera(600.0, 600.0, 320.0, 240.0, 640, 480, (-0.3, 0, 0, 0, 0))
    ghost, real = np.array([1.6, 0.0, 1.0]), np.array([0.3, 0.1, 1.0])
    assert barrel.in_image(barrel.project(ghost))  # the pixel is inside the image...
    np.testing.assert_array_equal(barrel.in_view([ghost, real]), [False, True])  # ...not in view
    mounted = MountedCamera(barrel, ARM, np.eye(4))
    pose = mounted.pose(Q)
    assert not mounted.in_view(pose[:3, :3] @ ghost + pose[:3, 3], Q)
    world = ck.vision.VisionWorld(barrel, ARM, np.eye(4), pose[:3, :3] @ ghost + pose[:3, 3])
    assert world.observe(Q) is None


def test_a_pbvs_goal_behind_the_camera_is_refused() -> None:
    """It was accepted: the servo then drove the fruit towards behind the lens."""
    servo = VisualServo(MOUNTED, "pbvs")
    for goal in ([0.0, 0.0, -0.2], [0.0, 0.0, 0.0]):
        with pytest.raises(ck.vision.BehindCameraError, match="goal"):
            servo.rates(Q, [320.0, 240.0], 0.25, goal)
        with pytest.raises(ck.vision.BehindCameraError, match="goal"):
            ck.vision.ServoController(servo, goal, RateLimits.of(ARM, 0.01), Q)
    ibvs = VisualServo(MOUNTED, "ibvs")  # log Z < 0 is a depth under 1 m: fine
    assert np.isfinite(ibvs.rates(Q, [320.0, 240.0], 0.25, [0.0, 0.0, -1.6])).all()
    with pytest.raises(ck.InvalidArgumentError, match="log Z"):  # exp(1e4): a NaN error
        ibvs.rates(Q, [320.0, 240.0], 0.25, [0.0, 0.0, 1e4])


def test_odd_sizes_are_named_not_raw_errors() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="damping"):  # was a raw OverflowError
        VisualServo(MOUNTED, damping=1e300)
    with pytest.raises(ck.ShapeError, match="dead_band"):  # was a raw broadcast ValueError
        JointPlant(Q, [0.1, 0.2])
    many = np.repeat(Q[None], 2000, axis=0)  # was a 2000 x 2000 matrix: 200k views took 298 GiB
    with pytest.raises(ck.ShapeError, match="MAX_VIEWS"):
        ck.triangulate_fruit(MOUNTED, many, np.full((2000, 2), 320.0))
    poses = np.repeat(np.eye(4)[None], 3, axis=0)
    poses[:, 0, 3] = 1e300  # the residuals' squares overflowed to an infinite RMS
    with pytest.raises(ck.InvalidArgumentError, match="transforms_tool_to_base"):
        calibrate_hand_eye(poses, np.repeat(np.eye(4)[None], 3, axis=0))


def test_batches_that_do_not_broadcast_against_the_configurations_are_named() -> None:
    """5 points against 4 configurations: a raw numpy broadcast ValueError."""
    qs = np.stack([Q] * 4)
    with pytest.raises(ck.ShapeError, match="points"):
        MOUNTED.to_camera(np.zeros((5, 3)), qs)
    with pytest.raises(ck.ShapeError, match="points"):
        MOUNTED.in_view(np.zeros((5, 3)), qs)
    with pytest.raises(ck.ShapeError, match="pixels"):
        MOUNTED.back_project(np.full((5, 2), 300.0), 0.3, qs)
    assert MOUNTED.project(np.tile([0.70, 0.20, 0.67], (4, 1)), qs).shape == (4, 2)
