"""Hard values and a call table of every public callable of ``cukekin``, for test_fuzz.py.

Each :class:`Spec` is a valid call (its baseline) with named parameters; the
fuzz replaces one parameter at a time by values numpy and Python make
awkward: big-endian dtypes, 0-d arrays, object arrays, Python ints beyond
float range, numpy scalar types, huge and tiny finite values, bool, complex,
strings, None; and, for every kind of parameter (:data:`EVERYWHERE`), 0-d and
zero-size arrays, ragged lists, object arrays, memoryviews, big-endian and
float16 arrays. :func:`check` says what is wrong with one such call, or None.
"""

from __future__ import annotations

import atexit
import dataclasses
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

import cukekin as ck
from tests.vision_cases import hand_eye_case

ARM = ck.CucumberArm()
Q = np.radians([15.95, 55.82, -33.48, -22.34])
TARGET = np.array([0.7, 0.2, 0.67])
TRAJ = ck.cycloidal(np.zeros(4), Q, 2.0, np.linspace(0.0, 2.0, 21))
LINK = ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="j")
WAYPOINTS = (
    ck.Waypoint("home", q=(0.0, 0.5, -0.5, 0.0)),
    ck.Waypoint("fruit", position=(0.7, 0.2, 0.67)),
)
CYCLE = ck.plan_cycle(ARM, WAYPOINTS)
CHECKER = ck.CollisionChecker(ARM, ck.plant_row(plants=2, row_distance=1.5).scene)
DH_ARM = ck.Arm(ARM.dh)  # the same chain without the closed form: the numerical IK
URDF = ck.to_urdf(ARM.dh)
SCRATCH = tempfile.mkdtemp(prefix="cukekin-fuzz-")  # where the fuzz's files go
atexit.register(shutil.rmtree, SCRATCH, ignore_errors=True)
SAVED = str(TRAJ.save(os.path.join(SCRATCH, "saved.npz")))
CAL_REAL = ck.SimulatedArm.perturbed(ARM, seed=0)
CAL_Q = ck.calibration_poses(ARM, 12, seed=0, candidates=60)
CAL_P = CAL_REAL.measure(CAL_Q, seed=0)
CALIBRATION = ck.calibrate(ARM, CAL_Q, CAL_P, compliance=True)
_CAL_FRAME = CALIBRATION.transform_base_to_instrument
CAL_TARGET = _CAL_FRAME[:3, :3] @ TARGET + _CAL_FRAME[:3, 3]
CAL_CSV = os.path.join(SCRATCH, "measurements.csv")
ck.write_measurements(CAL_CSV, CAL_Q, CAL_P, ARM.joint_names)
CAL_JSON = os.path.join(SCRATCH, "calibration.json")
DH_JSON = str(ck.save_dh_table(ARM.dh, os.path.join(SCRATCH, "dh.json")))
CALIBRATION.save(CAL_JSON)
RAIL = ck.Rail.line((0.0, -1.0, 0.0), (0.0, 1.0, 0.0))
ROW_FRUIT = np.array([[0.7, 0.2, 0.67], [0.7, -0.1, 0.6]])
ROW_TABLE = ck.row_reach(ARM, RAIL, ROW_FRUIT, spacing=0.5)
ROW_PLAN = ck.plan_row(ARM, RAIL, ROW_FRUIT, table=ROW_TABLE, method="greedy")
ROW_CHOICE = ck.choose_stops(ROW_TABLE, method="greedy")
GRASP = ck.graspable(ARM, [TARGET])
FRUIT_CSV = os.path.join(SCRATCH, "fruit.csv")
with open(FRUIT_CSV, "w") as _handle:
    _handle.write("x,y,z\n700,200,670\n")
BIG = 2**1100  # a Python int beyond float64's range
MAX = 1.7976931348623157e308


_MEMMAPS: dict[tuple[tuple[int, ...], bytes], np.ndarray] = {}


def _memmap(shape: tuple[int, ...], fill: np.ndarray | None = None) -> np.ndarray:
    """A float64 memmap at byte offset 4 (contiguous, not 8-byte aligned), one per value."""
    key = (shape, b"" if fill is None else fill.tobytes())
    if key not in _MEMMAPS:
        _MEMMAPS[key] = _new_memmap(shape, fill)
    return _MEMMAPS[key]


def _new_memmap(shape: tuple[int, ...], fill: np.ndarray | None) -> np.ndarray:
    path = os.path.join(SCRATCH, f"memmap-{len(os.listdir(SCRATCH))}.bin")
    with open(path, "wb") as stream:
        stream.write(b"\0" * (4 + 8 * max(1, math.prod(shape))))
    array = np.memmap(path, dtype=np.float64, mode="r+", offset=4, shape=shape)
    array[...] = 0.25 if fill is None else fill
    return array


def _unaligned(base: np.ndarray) -> np.ndarray:
    """``base``'s values in a contiguous float64 array at byte offset 1."""
    array: np.ndarray = np.ndarray(base.shape, np.float64, bytearray(base.nbytes + 1), offset=1)
    array[...] = base
    return array


EVERYWHERE: dict[str, Any] = {
    "any_zero_d": np.array(0.5),
    "any_zero_d_int": np.array(3),
    "any_zero_size": np.zeros(0),
    "any_zero_size_rows": np.zeros((0, 4)),
    "any_ragged": [[0.1, 0.2], [0.3]],
    "any_ragged_deep": [[[0.1], [0.2, 0.3]], [0.4]],
    "any_object_array": np.array([0.1, None, 0.3], dtype=object),
    "any_memoryview": memoryview(np.array([0.1, 0.2, 0.3, 0.4]).tobytes()),
    "any_big_endian": np.array([0.1, 0.2, 0.3, 0.4], dtype=">f8"),
    "any_float16": np.array([0.1, 0.2, 0.3, 0.4], dtype=np.float16),
    "any_huge_int": 2**200,
    "any_bool": False,
    "any_str": "0.5",
    # widened (issue 24: "do not stop at these three callables")
    "any_zero_d_str": np.array("float64"),  # a 0-d array where a dtype or option goes
    "any_zero_d_type": np.array(np.float64, dtype=object),
    "any_zero_d_bool": np.array(True),
    "any_zero_size_object": np.array([], dtype=object),
    "any_zero_size_cols": np.zeros((3, 0)),
    "any_complex": 1j,
    "any_complex_array": np.array([1j, 0.0, 0.0, 0.0]),
    "any_big_int_array": np.array([2**70, 1, 2, 3], dtype=object),
    "any_bool_array": np.array([True, False, True, False]),
    "any_nan": math.nan,
    "any_neg_inf": -math.inf,
    "any_huge_size": 2**40,
    "any_negative_size": -(2**31),
    "any_str_nan": "nan",
    "any_memmap_odd_offset": _memmap((4,)),
}
"""Stand-ins tried for every parameter, whatever its kind (widened after the held-out fuzz)."""


def _with_big_int(base: np.ndarray) -> np.ndarray:
    objects = base.astype(object)
    if objects.size:
        objects.reshape(-1)[0] = BIG
    return objects


def scalar_values(base: float) -> dict[str, Any]:
    """Awkward stand-ins for a real scalar argument."""
    return {
        "int_beyond_float": BIG,
        "neg_int_beyond_float": -BIG,
        "np_float32": np.float32(base),
        "np_float16": np.float16(0.5),
        "np_int64": np.int64(1),
        "np_uint8": np.uint8(1),
        "np_bool": np.bool_(True),
        "np_longdouble_huge": np.longdouble("1e400"),
        "zero_d": np.array(base),
        "zero_d_big_endian": np.array(base, dtype=">f8"),
        "zero_d_object": np.array(BIG, dtype=object),
        "huge": 1e300,
        "neg_huge": -1e300,
        "max": MAX,
        "tiny": 5e-324,
        "small": 1e-300,
        "neg_zero": -0.0,
        "nan": math.nan,
        "inf": math.inf,
        "bool": True,
        "complex": 1 + 0j,
        "str": "1",
        "bytes": b"1",
        "none": None,
        "object": object(),
    }


def array_values(base: np.ndarray) -> dict[str, Any]:
    """Awkward stand-ins for a float array argument of ``base``'s shape."""
    return {
        "big_endian": base.astype(">f8"),
        "big_endian_f4": base.astype(">f4"),
        "float32": base.astype(np.float32),
        "object_array": base.astype(object),
        "object_int_beyond_float": _with_big_int(base),
        "list_int_beyond_float": _with_big_int(base).tolist(),
        "huge": np.full(base.shape, 1e300),
        "neg_huge": np.full(base.shape, -1e300),
        "max": np.full(base.shape, MAX),
        "tiny": np.full(base.shape, 5e-324),
        "small": base * 1e-300,
        "zero_d": np.array(float(base.reshape(-1)[0])),
        "extra_axis": base[..., None],
        "empty": base[..., :0],
        "bool_array": base.astype(bool),
        "complex_array": base.astype(complex),
        "str_array": base.astype(str),
        "longdouble_huge": np.full(base.shape, np.longdouble("1e400")),
        "reversed": base[..., ::-1],
        "fortran_batch": np.asfortranarray(np.stack([base, base])),
        "nan_array": base * np.nan,
        "inf_array": np.full(base.shape, -np.inf),
        "zero_batch": np.zeros((0, *base.shape)),
        "memmap_odd_offset": _memmap(base.shape, base),
        "unaligned": _unaligned(base),
        "int_beyond_float": BIG,
        "np_float32": np.float32(0.5),
        "str": "1",
        "none": None,
        "object": object(),
    }


def int_values(base: int) -> dict[str, Any]:
    """Awkward stand-ins for an integer argument."""
    return {
        "np_int8": np.int8(base % 100),
        "np_uint64": np.uint64(abs(base)),
        "zero_d": np.array(base),
        "big_endian_zero_d": np.array(base, dtype=">i8"),
        "float": float(base),
        "int_beyond_float": BIG,
        "int64_overflow": 2**63,
        "negative": -1,
        "bool": True,
        "none": None,
        "str": "1",
        "nan": math.nan,
    }


STR_VALUES: dict[str, Any] = {
    "empty": "",
    "int": 1,
    "none": None,
    "bytes": b"x",
    "np_str": np.str_("j"),
    "float": 1.5,
    "list": ["a"],
    "int_beyond_float": BIG,
}
BOOL_VALUES: dict[str, Any] = {
    "np_bool": np.bool_(True),
    "int": 1,
    "str": "True",
    "none": None,
    "zero_d": np.array(True),
    "float": 1.0,
}
OBJECT_VALUES: dict[str, Any] = {
    "none": None,
    "int": 1,
    "str": "x",
    "array": np.zeros(4),
    "object": object(),
    "int_beyond_float": BIG,
}


def values_for(base: object) -> dict[str, Any]:
    """The stand-ins for a parameter whose valid value is ``base`` (and :data:`EVERYWHERE`)."""
    return {**EVERYWHERE, **_values_for(base)}


def _values_for(base: object) -> dict[str, Any]:
    if isinstance(base, bool):
        return BOOL_VALUES
    if isinstance(base, int):
        return int_values(base)
    if isinstance(base, float):
        return scalar_values(base)
    if isinstance(base, str):
        return STR_VALUES
    if isinstance(base, np.ndarray) and base.ndim == 0:
        return scalar_values(float(base))
    if isinstance(base, np.ndarray) and base.dtype.kind in "fiub":
        return array_values(base.astype(float))
    if isinstance(base, tuple) and all(isinstance(v, float) for v in base):
        return array_values(np.asarray(base))
    return OBJECT_VALUES


@dataclasses.dataclass(frozen=True)
class Spec:
    """A public callable, called with keyword arguments, and a valid set of them."""

    name: str
    fn: Callable[..., Any]
    baseline: dict[str, Any]
    names: tuple[str, ...] = ()  # other arguments an error may rightly name
    nan_rows: bool = False  # IK-like result: NaN rows where not ok
    never_raises: bool = False  # exception classes: constructors never raise
    free_fields: tuple[str, ...] = ()  # documented NaN or inf (not checked)


def _set_lift(count: Any) -> None:
    try:
        ck.set_num_threads(count)
    finally:
        ck.set_num_threads(None)


def _ik(target: Any, pitch: Any, q_near: Any) -> Any:
    return ARM.ik(target, pitch=pitch, q_near=q_near)


def _numeric(
    model: Any,
    target: Any,
    frame: Any,
    q0: Any,
    tolerance: Any,
    max_iterations: Any,
    damping: Any,
    restarts: Any,
    seed: Any,
) -> Any:
    return ck.numeric_ik(
        model,
        target,
        frame,
        q0=q0,
        tolerance=tolerance,
        max_iterations=max_iterations,
        damping=damping,
        restarts=restarts,
        seed=seed,
    )


def _cucumber(**kwargs: Any) -> Any:
    return ck.CucumberArm(**kwargs)


def _check_limits(trajectory: Any, **kwargs: Any) -> Any:
    return ck.check_limits(trajectory, **kwargs)


def _offsets_from_angles(arm: Any, q_command: Any, q_measured: Any, iterations: Any) -> Any:
    return ck.estimate_joint_offsets(arm, q_command, q_measured=q_measured, iterations=iterations)


def _in_scratch(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` run in the scratch folder, so that a relative path given to it lands there."""

    def run(**kwargs: Any) -> Any:
        here = os.getcwd()
        os.chdir(SCRATCH)
        try:
            return fn(**kwargs)
        finally:
            os.chdir(here)

    return run


def _solve_ik(
    target: Any,
    q_near: Any,
    weights: Any,
    tolerance: Any,
    damping: Any,
    max_iterations: Any,
    restarts: Any,
    seed: Any,
) -> Any:
    return ck.solve_ik(
        DH_ARM,
        target,
        q_near=q_near,
        weights=weights,
        tolerance=tolerance,
        damping=damping,
        max_iterations=max_iterations,
        restarts=restarts,
        seed=seed,
    )


def _line_move(
    q_start: Any, goal: Any, duration: Any, vmax: Any, amax: Any, period: Any, pitch: Any
) -> Any:
    return ck.line_move(
        ARM, q_start, goal, duration=duration, vmax=vmax, amax=amax, period=period, pitch=pitch
    )


_SOME_Q = np.array([Q, Q * 0.5, Q * 0.2])

_VIEWER: list[ck.Viewer] = []


def _viewer() -> ck.Viewer:
    """One viewer for the viewer's cases (a server each would be slow); closed at exit."""
    if not _VIEWER:
        _VIEWER.append(ck.Viewer(ARM, port=0))
        atexit.register(_VIEWER[0].close)
    return _VIEWER[0]


def _viewer_play(trajectory: Any, speed: Any, loop: Any) -> Any:
    viewer = _viewer()
    viewer.play(trajectory, speed=speed, loop=loop)
    viewer.show(Q)  # pauses: the next case starts from rest
    return viewer.time


# The vision side (cukekin.vision): one scenario, camera and servo shared by its cases.
VIS = ck.paper_scenario()
VIS_CAMERA = ck.default_camera()
VIS_Q = ck.look_pose(ARM)
VIS_X = np.array(VIS.mounted.transform_camera_to_tool)
VIS_FRUIT = np.array(VIS.world.fruit)
VIS_SERVO = VIS.servo()
VIS_GOAL = np.array(VIS.goal(VIS_SERVO))
VIS_LIMITS = ck.RateLimits.of(ARM, 0.01)
VIS_VIEWS = np.array([VIS_Q, VIS_Q + np.radians([6.0, 0.0, 0.0, 0.0])])
VIS_PIXELS = np.array(VIS.mounted.project(VIS_FRUIT, VIS_VIEWS))
_HE = hand_eye_case(0, n=6)
HE_TOOL, HE_TARGET = _HE["tools"], _HE["targets"]
HE_CAL = ck.calibrate_hand_eye(HE_TOOL, HE_TARGET)
VIS_RUN = ck.run_servo(VIS_SERVO, VIS.world, VIS.plant(VIS_Q), VIS_GOAL, max_cycles=3)
VIS_HARVEST = ck.harvest_with_vision(VIS, VIS_Q, max_cycles=3)


def _plant(plant: Any) -> Any:
    """A fresh plant at the same set-point (a run moves its plant): the stand-in as it is."""
    if isinstance(plant, ck.JointPlant):
        return ck.JointPlant(plant.setpoint, plant.dead_band, plant.lag)
    return plant


def _run_servo(
    servo: Any,
    world: Any,
    plant: Any,
    goal: Any,
    grasp_point: Any,
    limits: Any,
    max_cycles: Any,
    t0: Any,
) -> Any:
    return ck.run_servo(
        servo,
        world,
        _plant(plant),
        goal,
        grasp_point=grasp_point,
        limits=limits,
        max_cycles=max_cycles,
        t0=t0,
    )


def _harvest(
    scenario: Any,
    q_home: Any,
    mode: Any,
    approach: Any,
    closed_loop: Any,
    max_cycles: Any,
    fruit_estimate: Any,
) -> Any:
    return ck.harvest_with_vision(
        scenario,
        q_home,
        mode=mode,
        approach=approach,
        closed_loop=closed_loop,
        max_cycles=max_cycles,
        fruit_estimate=fruit_estimate,
    )


SPECS: tuple[Spec, ...] = (
    Spec("Viewer.show", lambda q: _viewer().show(q), {"q": Q}),
    Spec("Viewer.play", _viewer_play, {"trajectory": TRAJ, "speed": 1.0, "loop": False}),
    Spec("Arm.fk", lambda q: ARM.fk(q), {"q": Q}),
    Spec("Arm.jacobian", lambda q: ARM.jacobian(q), {"q": Q}),
    Spec("Arm.within_limits", lambda q: ARM.within_limits(q), {"q": Q}),
    Spec("Arm.require_within_limits", lambda q: ARM.require_within_limits(q), {"q": Q}),
    Spec("Arm.check_q", lambda q: ARM.check_q(q), {"q": Q}),
    Spec("CucumberArm.tool_position", lambda q: ARM.tool_position(q), {"q": Q}),
    Spec("Arm", lambda table, name: ck.Arm(table, name=name), {"table": ARM.dh, "name": "arm"}),
    Spec("CucumberArm.ik", _ik, {"target": TARGET, "pitch": 0.0, "q_near": Q}, nan_rows=True),
    Spec(
        "CalibratedCucumberArm",
        lambda nominal, table: ck.CalibratedCucumberArm(nominal, table),
        {"nominal": ARM, "table": CALIBRATION.table},
    ),
    Spec(
        "CalibratedCucumberArm.ik",
        lambda target, pitch: CALIBRATION.arm.ik(target, pitch=pitch),
        {"target": TARGET, "pitch": 0.0},
        nan_rows=True,
    ),
    Spec("CalibratedCucumberArm.fk", lambda q: CALIBRATION.arm.fk(q), {"q": Q}),
    Spec(
        "CucumberArm.ik_all",
        lambda target, pitch: ARM.ik_all(target, pitch=pitch),
        {"target": TARGET, "pitch": 0.0},
        nan_rows=True,
    ),
    Spec(
        "CucumberArm.reachable",
        lambda target, pitch: ARM.reachable(target, pitch=pitch),
        {"target": TARGET, "pitch": 0.0},
    ),
    Spec(
        "CucumberArm.numeric_ik",
        lambda target, pitch, q0: ARM.numeric_ik(
            target, pitch=pitch, q0=q0, restarts=0, max_iterations=30
        ),
        {"target": TARGET, "pitch": 0.0, "q0": Q},
    ),
    Spec(
        "CucumberArm",
        _cucumber,
        {
            "l1": 0.27,
            "l2": 0.2846,
            "l3": 0.433,
            "l4": 0.1676,
            "lower": (-1.5, 0.0, -1.5, -1.5),
            "upper": (1.5, 1.5, 0.0, 1.5),
            "vmax": 0.5,
            "amax": 1.0,
        },
        names=("lower", "upper"),
    ),
    Spec(
        "DHLink",
        ck.DHLink,
        {
            "a": 0.1,
            "alpha": 0.0,
            "d": 0.0,
            "theta": 0.0,
            "lower": -1.0,
            "upper": 1.0,
            "name": "j",
            "velocity": 1.0,
            "effort": 10.0,
            "acceleration": 2.0,
        },
        names=("lower", "upper"),
    ),
    Spec(
        "DHTable",
        ck.DHTable,
        {"links": (LINK,), "convention": "standard", "base": np.eye(4), "tool": np.eye(4)},
    ),
    Spec("DHTable.link_transform", lambda i, q: ARM.dh.link_transform(i, q), {"i": 1, "q": 0.3}),
    Spec("to_urdf", ck.to_urdf, {"table": ARM.dh, "name": "arm"}),
    Spec(
        "CucumberIKSolution",
        lambda target, q, status, pitch: ck.CucumberIKSolution(target, q, status, pitch),
        {"target": TARGET, "q": Q, "status": np.array(0, dtype=np.int8), "pitch": 0.0},
        nan_rows=True,
    ),
    Spec(
        "ClosedFormIK.solve",
        lambda target, pitch, q_near: ARM.ik_solver.solve(target, pitch, q_near),
        {"target": TARGET, "pitch": 0.0, "q_near": Q},
        nan_rows=True,
    ),
    Spec(
        "IKOptions",
        lambda weights, tolerance, damping, max_iterations, restarts, seed: ck.IKOptions(
            weights=weights,
            tolerance=tolerance,
            damping=damping,
            max_iterations=max_iterations,
            restarts=restarts,
            seed=seed,
        ),
        {
            "weights": np.ones(6),
            "tolerance": 1e-12,
            "damping": 1e-12,
            "max_iterations": 30,
            "restarts": 2,
            "seed": 0,
        },
    ),
    Spec(
        "NumericIK.solve",
        lambda target, q_near: ck.NumericIK(DH_ARM, ck.IKOptions(restarts=2)).solve(
            target, q_near=q_near
        ),
        {"target": TARGET, "q_near": Q},
        nan_rows=True,
    ),
    Spec("approach_column", lambda arm: ck.approach_column(arm), {"arm": ARM}),
    Spec(
        "IKSolution",
        lambda target, q, status, pitch: ck.IKSolution(target, q, status, pitch),
        {"target": TARGET, "q": Q, "status": np.array(0, dtype=np.int8), "pitch": 0.0},
        nan_rows=True,
    ),
    Spec(
        "NumericIKResult",
        ck.NumericIKResult,
        {"q": Q, "converged": True, "residual": 1e-13, "iterations": 3, "attempts": 1},
    ),
    Spec(
        "numeric_ik",
        _numeric,
        {
            "model": ARM.model,
            "target": TARGET,
            "frame": "tool",
            "q0": Q,
            "tolerance": 1e-12,
            "max_iterations": 30,
            "damping": 1e-12,
            "restarts": 1,
            "seed": 0,
        },
    ),
    Spec(
        "numeric_ik(equality)",
        lambda a, b: ck.numeric_ik(
            ARM.model, TARGET, "tool", q0=Q, equality=(a, b), max_iterations=30, restarts=0
        ),  # from Q it converges: an awkward a or b that is accepted must give the same
        {"a": np.array([[0.0, 1.0, 1.0, 1.0]]), "b": np.array([0.0])},
        names=("equality",),
    ),
    Spec(
        "HarvestCycle",
        ck.HarvestCycle,
        {
            "trajectory": CYCLE.trajectory,
            "names": CYCLE.names,
            "q_waypoints": np.array(CYCLE.q_waypoints),
            "arrival_times": np.array(CYCLE.arrival_times),
            "period": 0.01,
        },
    ),
    Spec("HarvestCycle.sample_index", lambda name: CYCLE.sample_index(name), {"name": "fruit"}),
    Spec(
        "KeepOutBox",
        ck.KeepOutBox,
        {"lower": np.array([0.0, 0.0, 0.0]), "upper": np.array([1.0, 1.0, 1.0])},
    ),
    Spec(
        "KeepOutBox.contains",
        lambda points: ck.KeepOutBox((0, 0, 0), (1, 1, 1)).contains(points),
        {"points": TARGET},
    ),
    Spec(
        "KeepOutHalfSpace",
        ck.KeepOutHalfSpace,
        {"normal": np.array([1.0, 0.0, 0.0]), "offset": 0.9},
    ),
    Spec(
        "KeepOutHalfSpace.contains",
        lambda points: ck.KeepOutHalfSpace((1, 0, 0), 0.9).contains(points),
        {"points": TARGET},
    ),
    Spec(
        "LimitCheck",
        ck.LimitCheck,
        {
            "ok": True,
            "velocity_ratio": np.array([0.5, 0.2]),
            "acceleration_ratio": np.array([0.5, 0.2]),
            "position_ok": np.array([True, True]),
        },
        free_fields=("velocity_ratio", "acceleration_ratio", "jerk_ratio"),  # NaN: not checked
    ),
    Spec(
        "PathCheck",
        ck.PathCheck,
        {
            "positions": np.zeros((3, 3)),
            "in_limits": np.array([True] * 3),
            "collisions": np.zeros((3, 1), dtype=bool),
            "ok": True,
        },
    ),
    Spec(
        "Trajectory",
        ck.Trajectory,
        {
            "t": np.array(TRAJ.t),
            "q": np.array(TRAJ.q),
            "dq": np.array(TRAJ.dq),
            "ddq": np.array(TRAJ.ddq),
        },
    ),
    Spec(
        "Arm.ik",
        lambda target, q_near, restarts: DH_ARM.ik(target, q_near=q_near, restarts=restarts),
        {"target": TARGET, "q_near": Q, "restarts": 2},
        nan_rows=True,
    ),
    Spec("Arm.fk_se3", lambda q: DH_ARM.fk_se3(q), {"q": Q}),
    Spec(
        "Arm.joint_velocity",
        lambda q, twist, mask, damping: ARM.joint_velocity(q, twist, mask=mask, damping=damping),
        {
            "q": Q,
            "twist": np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.0]),
            "mask": np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]),
            "damping": 1e-4,
        },
    ),
    Spec(
        "Arm.from_urdf",
        _in_scratch(lambda urdf, tool_frame: ck.Arm.from_urdf(urdf, tool_frame)),
        {"urdf": URDF, "tool_frame": "tool"},
    ),
    Spec(
        "Arm.from_model",
        lambda model, tool_frame: ck.Arm.from_model(model, tool_frame),
        {"model": ARM.model, "tool_frame": "tool"},
    ),
    Spec("approach_axis", lambda arm, q: ck.approach_axis(arm, q), {"arm": ARM, "q": Q}),
    Spec(
        "NumericIKSolution",
        lambda target, q, status, error, iterations, attempts: ck.NumericIKSolution(
            target, q, status, error=error, iterations=iterations, attempts=attempts
        ),
        {
            "target": TARGET,
            "q": Q,
            "status": np.array(0, dtype=np.int8),
            "error": np.array(1e-13),
            "iterations": np.array(3, dtype=np.int32),
            "attempts": np.array(1, dtype=np.int32),
        },
        nan_rows=True,
    ),
    Spec(
        "solve_ik",
        _solve_ik,
        {
            "target": TARGET,
            "q_near": Q,
            "weights": np.ones(6),
            "tolerance": 1e-12,
            "damping": 1e-12,
            "max_iterations": 30,
            "restarts": 2,
            "seed": 0,
        },
        nan_rows=True,
    ),
    Spec(
        "line_move",
        _line_move,
        {
            "q_start": np.array(ARM.ik(TARGET).q),
            "goal": TARGET + np.array([0.0, 0.05, 0.0]),
            "duration": 2.0,
            "vmax": 0.5,
            "amax": 1.0,
            "period": 0.01,
            "pitch": 0.0,
        },
    ),
    Spec(
        "via_moves",
        lambda waypoints, vmax, amax, jmax, period, joint_names: ck.via_moves(
            waypoints, vmax=vmax, amax=amax, jmax=jmax, period=period, joint_names=joint_names
        ),
        {
            "waypoints": np.array([np.zeros(4), Q * 0.5, Q]),
            "vmax": 0.5,
            "amax": 1.0,
            "jmax": 10.0,
            "period": 0.01,
            "joint_names": ("a", "b", "c", "d"),
        },
    ),
    Spec(
        "retarget",
        lambda q, dq, ddq, q_goal, vmax, amax, jmax, period: ck.retarget(
            q, dq, ddq, q_goal, vmax=vmax, amax=amax, jmax=jmax, period=period
        ),
        {
            "q": np.zeros(4),
            "dq": np.array([0.2, -0.1, 0.0, 0.1]),
            "ddq": np.array([0.3, 0.0, -0.2, 0.0]),
            "q_goal": Q,
            "vmax": 0.5,
            "amax": 1.0,
            "jmax": 10.0,
            "period": 0.01,
        },
    ),
    Spec(
        "Trajectory.save",
        _in_scratch(lambda path: TRAJ.save(path)),
        {"path": os.path.join(SCRATCH, "out.npz")},
    ),
    Spec("Trajectory.load", _in_scratch(lambda path: ck.Trajectory.load(path)), {"path": SAVED}),
    Spec(
        "save_dh_table",
        _in_scratch(lambda table, path: ck.save_dh_table(table, path)),
        {"table": ARM.dh, "path": os.path.join(SCRATCH, "out-dh.json")},
    ),
    Spec("load_dh_table", _in_scratch(lambda path: ck.load_dh_table(path)), {"path": DH_JSON}),
    Spec(
        "Trajectory.unit",
        lambda joint, derivative: TRAJ.unit(joint, derivative),
        {"joint": 1, "derivative": 2},
    ),
    Spec(
        "Waypoint(q)",
        lambda name, q, pitch, duration: ck.Waypoint(name, q=q, pitch=pitch, duration=duration),
        {"name": "w", "q": (0.0, 0.5, -0.5, 0.0), "pitch": 0.0, "duration": 1.0},
    ),
    Spec(
        "Waypoint(position)",
        lambda position: ck.Waypoint("w", position=position),
        {"position": (0.7, 0.2, 0.67)},
    ),
    Spec(
        "Waypoint(pose)",
        lambda pose: ck.Waypoint("w", pose=pose),
        {"pose": np.eye(4)},
    ),
    Spec(
        "check_limits",
        _check_limits,
        {
            "trajectory": TRAJ,
            "vmax": np.full(4, 0.5),
            "amax": np.full(4, 1.0),
            "lower": np.array(ARM.lower),
            "upper": np.array(ARM.upper),
            "jmax": np.full(4, 100.0),
            "rtol": 1e-9,
        },
        free_fields=("velocity_ratio", "acceleration_ratio", "jerk_ratio"),  # NaN: no limit
    ),
    Spec(
        "check_path",
        ck.check_path,
        {"arm": ARM, "trajectory": TRAJ, "keep_out": (ck.KeepOutHalfSpace((1, 0, 0), 0.9),)},
    ),
    Spec(
        "controller_clock",
        lambda duration, period, round_up, t0: ck.controller_clock(
            duration, period, round_up=round_up, t0=t0
        ),
        {"duration": 1.0, "period": 0.01, "round_up": True, "t0": 0.0},
    ),
    Spec(
        "cycloidal",
        lambda q0, qf, duration, t, t0, dtype: ck.cycloidal(
            q0, qf, duration, t, t0=t0, dtype=dtype
        ),
        {
            "q0": np.zeros(4),
            "qf": Q,
            "duration": 2.0,
            "t": np.linspace(0.0, 2.0, 11),
            "t0": 0.0,
            "dtype": np.float64,
        },
    ),
    Spec("min_duration", ck.min_duration, {"q0": np.zeros(4), "qf": Q, "vmax": 0.5, "amax": 1.0}),
    Spec(
        "plan_cycle",
        lambda arm, waypoints, vmax, amax, period: ck.plan_cycle(
            arm, waypoints, vmax=vmax, amax=amax, period=period
        ),
        {"arm": ARM, "waypoints": WAYPOINTS, "vmax": 0.5, "amax": 1.0, "period": 0.01},
    ),
    Spec(
        "sampled_cycloidal",
        lambda q0, qf, duration, period, round_up, dtype, arm: ck.sampled_cycloidal(
            q0, qf, duration, period, round_up=round_up, dtype=dtype, arm=arm
        ),
        {
            "q0": np.zeros(4),
            "qf": Q,
            "duration": 1.0,
            "period": 0.01,
            "round_up": True,
            "dtype": np.float64,
            "arm": ARM,
        },
    ),
    Spec("pose_error", ck.pose_error, {"arm": ARM, "q_command": Q, "q_measured": Q + 0.01}),
    Spec(
        "estimate_joint_offsets(q_measured)",
        _offsets_from_angles,
        {
            "arm": ARM,
            "q_command": np.tile(Q, (3, 1)),
            "q_measured": np.tile(Q + 0.01, (3, 1)),
            "iterations": 20,
        },
    ),
    Spec(
        "estimate_joint_offsets(positions)",
        lambda q_command, positions: ck.estimate_joint_offsets(ARM, q_command, positions=positions),
        {"q_command": _SOME_Q, "positions": ARM.tool_position(_SOME_Q + 0.01)},
    ),
    Spec(
        "PoseError",
        ck.PoseError,
        {
            "joint": np.full(4, 0.01),
            "summed": np.array(0.04),
            "tool": np.zeros(3),
            "tool_first_order": np.zeros(3),
        },
    ),
    Spec(
        "OffsetEstimate",
        ck.OffsetEstimate,
        {"offsets": np.full(4, 0.01), "residual_rms": 0.0, "condition": 1.0, "iterations": 0},
        free_fields=("condition",),  # inf: a rank-deficient problem
    ),
    Spec(
        "calibrate",
        lambda arm, q, positions, frame, compliance, weights, max_condition, max_iterations: (
            ck.calibrate(
                arm,
                q,
                positions,
                frame=frame,
                compliance=compliance,
                weights=weights,
                max_condition=max_condition,
                max_iterations=max_iterations,
            )
        ),
        {
            "arm": ARM,
            "q": CAL_Q,
            "positions": CAL_P,
            "frame": None,
            "compliance": False,
            "weights": np.ones(len(CAL_Q)),
            "max_condition": 1e4,
            "max_iterations": 30,
        },
    ),
    Spec(
        "calibrate(frame)",  # the frame given: its stand-ins are arrays, not objects
        lambda frame, weights: ck.calibrate(
            ARM, CAL_Q, CAL_P, frame=frame, weights=weights, max_iterations=30
        ),
        {"frame": CAL_REAL.transform_base_to_instrument, "weights": None},
    ),
    Spec("Calibration.predict", lambda q: CALIBRATION.predict(q), {"q": Q}),
    Spec("Calibration.predict(batch)", lambda q: CALIBRATION.predict(q), {"q": CAL_Q}),
    Spec(
        "Calibration.compensate",
        lambda targets, pitch: CALIBRATION.compensate(targets, frame="instrument", pitch=pitch),
        {"targets": CAL_TARGET, "pitch": 0.0},
        nan_rows=True,
    ),
    Spec("Calibration.parameter", lambda name: CALIBRATION.parameter(name), {"name": "a2"}),
    Spec(
        "Calibration.save",
        _in_scratch(lambda path: CALIBRATION.save(path)),
        {"path": os.path.join(SCRATCH, "out.json")},
    ),
    Spec(
        "Calibration.load", _in_scratch(lambda path: ck.Calibration.load(path)), {"path": CAL_JSON}
    ),
    Spec(
        "CalibrationParameter",
        ck.CalibrationParameter,
        {
            "name": "a2",
            "value": 0.28,
            "nominal": 0.2846,
            "standard_error": 1e-6,
            "identified": True,
        },
    ),
    Spec(
        "calibration_poses",
        lambda arm, n, seed, compliance, frame_known, candidates: ck.calibration_poses(
            arm, n, seed=seed, compliance=compliance, frame_known=frame_known, candidates=candidates
        ),
        {
            "arm": ARM,
            "n": 5,
            "seed": 1,
            "compliance": True,
            "frame_known": False,
            "candidates": 40,
        },
    ),
    Spec(
        "observability_index",
        lambda arm, q, compliance, frame_known: ck.observability_index(
            arm, q, compliance=compliance, frame_known=frame_known
        ),
        {"arm": ARM, "q": CAL_Q, "compliance": True, "frame_known": False},
    ),
    Spec("gravity_torque", ck.gravity_torque, {"arm": ARM, "q": Q}),
    Spec(
        "SimulatedArm.perturbed",
        lambda arm, length_error, angle_error, tool_error, compliance, seed: (
            ck.SimulatedArm.perturbed(
                arm,
                length_error=length_error,
                angle_error=angle_error,
                tool_error=tool_error,
                compliance=compliance,
                seed=seed,
            )
        ),
        {
            "arm": ARM,
            "length_error": 1e-3,
            "angle_error": 0.005,
            "tool_error": 1e-3,
            "compliance": np.array([0.0, 1e-3, 1e-3, 1e-3]),
            "seed": 2,
        },
    ),
    Spec("SimulatedArm.joint_angles", lambda q: CAL_REAL.joint_angles(q), {"q": CAL_Q}),
    Spec(
        "SimulatedArm",
        ck.SimulatedArm,
        {
            "table": ARM.dh,
            "compliance": np.array([0.0, 1e-3, 1e-3, 1e-3]),
            "transform_base_to_instrument": CAL_REAL.transform_base_to_instrument,
        },
    ),
    Spec(
        "SimulatedArm.measure",
        lambda q, noise, seed: CAL_REAL.measure(q, noise=noise, seed=seed),
        {"q": CAL_Q, "noise": 1e-5, "seed": 3},
    ),
    Spec(
        "Measurements",
        ck.Measurements,
        {"q": CAL_Q, "positions": CAL_P, "joint_names": ARM.joint_names},
        free_fields=("positions",),  # NaN: a failed reading
    ),
    Spec(
        "read_measurements",
        _in_scratch(
            lambda path, angle_unit, length_unit: ck.read_measurements(
                path, angle_unit=angle_unit, length_unit=length_unit
            )
        ),
        {"path": CAL_CSV, "angle_unit": "deg", "length_unit": "mm"},
    ),
    Spec(
        "write_measurements",
        _in_scratch(
            lambda path, q, positions, joint_names, comment: ck.write_measurements(
                path, q, positions, joint_names, comment=comment
            )
        ),
        {
            "path": os.path.join(SCRATCH, "out.csv"),
            "q": CAL_Q,
            "positions": CAL_P,
            "joint_names": ARM.joint_names,
            "comment": "a session",
        },
    ),
    Spec("joint_domain", ck.joint_domain, {"arm": ARM, "pitch": 0.0}),
    Spec(
        "workspace_boundary",
        lambda arm, pitch, samples: ck.workspace_boundary(arm, pitch=pitch, samples=samples),
        {"arm": ARM, "pitch": 0.0, "samples": 8},
    ),
    Spec(
        "CukekinError",
        lambda message: ck.CukekinError(message),
        {"message": "Pinocchio failed"},
        never_raises=True,
    ),
    *(
        Spec(cls.__name__, cls, {"argument": "q", "expected": "x", "got": "y"}, never_raises=True)
        for cls in (ck.InvalidArgumentError, ck.ShapeError, ck.NonFiniteError, ck.BatchIndexError)
    ),
    Spec(
        "JointLimitError",
        ck.JointLimitError,
        {"joint": "elbow", "value": 0.5, "lower": -1.5, "upper": 0.0},
        never_raises=True,
    ),
    Spec(
        "UnreachableTarget",
        ck.UnreachableTarget,
        {"target": (1.0, 2.0, 3.0), "reason": "far", "joint": "wrist", "limit": (-1.0, 1.0)},
        never_raises=True,
    ),
    Spec(
        "IKNotConverged",
        ck.IKNotConverged,
        {"residual": 1e-3, "iterations": 50},
        never_raises=True,
    ),
    Spec(
        "FrameNotFound",
        ck.FrameNotFound,
        {"frame": "tcp", "available": ("universe", "tool")},
        never_raises=True,
    ),
    Spec(
        "MissingDependency",
        ck.MissingDependency,
        {"package": "python-can", "extra": "can"},
        never_raises=True,
    ),
    Spec(
        "FrameEncodeError",
        ck.FrameEncodeError,
        {"signal": "theta1", "value": 400.0, "minimum": -180.0, "maximum": 180.0, "sample": 3},
        never_raises=True,
    ),
    Spec(
        "JointsSilent",
        ck.JointsSilent,
        {"joints": ("waist",), "timeout": 1.0, "report": None},
        never_raises=True,
    ),
    Spec(
        "JointFault",
        ck.JointFault,
        {"joint": "waist", "code": 1, "report": None},
        never_raises=True,
    ),
    Spec("BusError", ck.BusError, {"reason": "bus off", "report": None}, never_raises=True),
    Spec(
        "Scene.add_capsule",
        lambda p0, p1, radius, name: ck.Scene().add_capsule(p0, p1, radius, name=name),
        {
            "p0": np.array([0.8, 0.0, 0.0]),
            "p1": np.array([0.8, 0.0, 1.4]),
            "radius": 0.01,
            "name": "stem",
        },
    ),
    Spec(
        "Scene.add_box",
        lambda center, size, rotation: ck.Scene().add_box(center, size, rotation),
        {
            "center": np.array([0.5, 0.0, 0.2]),
            "size": np.array([0.1, 0.2, 0.3]),
            "rotation": np.eye(3),
        },
    ),
    Spec(
        "Scene.add_sphere",
        lambda center, radius: ck.Scene().add_sphere(center, radius),
        {"center": np.array([0.5, 0.0, 0.2]), "radius": 0.05},
    ),
    Spec(
        "Scene.add_points",
        lambda points, radius: ck.Scene().add_points(points, radius),
        {"points": np.array([[0.9, 0.1, 0.5], [0.9, 0.12, 0.5]]), "radius": 0.01},
    ),
    Spec(
        "Scene.add_mesh_arrays",
        lambda vertices, triangles, pose: ck.Scene().add_mesh_arrays(
            vertices, triangles, pose=pose
        ),
        {"vertices": np.eye(3), "triangles": np.array([[0, 1, 2]]), "pose": np.eye(4)},
    ),
    Spec("Scene", ck.Scene, {}),
    Spec(
        "CapsuleObstacle",
        ck.CapsuleObstacle,
        {"name": "a", "p0": (0.0, 0.0, 0.0), "p1": (0.0, 0.0, 1.0), "radius": 0.1},
    ),
    Spec(
        "BoxObstacle",
        ck.BoxObstacle,
        {"name": "a", "center": (0.0, 0.0, 0.0), "size": (0.1, 0.1, 0.1), "rotation": np.eye(3)},
    ),
    Spec(
        "SphereObstacle", ck.SphereObstacle, {"name": "a", "center": (0.0, 0.0, 0.0), "radius": 0.1}
    ),
    Spec(
        "PointsObstacle",
        ck.PointsObstacle,
        {"name": "a", "points": np.array([[0.0, 0.0, 0.0]]), "radius": 0.1},
    ),
    Spec(
        "MeshObstacle",
        ck.MeshObstacle,
        {"name": "a", "vertices": np.eye(3), "triangles": np.array([[0, 1, 2]]), "pose": np.eye(4)},
    ),
    Spec(
        "plant_row",
        lambda plants, seed, row_distance: ck.plant_row(
            plants=plants, seed=seed, row_distance=row_distance
        ),
        {"plants": 2, "seed": 0, "row_distance": 0.75},
    ),
    Spec(
        "EndEffectorShape",
        ck.EndEffectorShape,
        {
            "name": "probe",
            "kind": "sphere",
            "params": (0.01,),
            "transform_shape_to_tool": np.eye(4),
        },
    ),
    Spec(
        "EndEffector",
        lambda name: ck.EndEffector((ck.EndEffectorShape(name, "sphere", (0.01,)),)),
        {"name": "probe"},
    ),
    Spec("default_end_effector", ck.default_end_effector, {"arm": ARM}),
    # set and lifted again: the other cases keep every core
    Spec("set_num_threads", lambda count: _set_lift(count), {"count": 2}),
    Spec(
        "CollisionChecker",
        lambda arm, margin: ck.CollisionChecker(arm, ck.Scene(), margin=margin),
        {"arm": ARM, "margin": 0.01},
    ),
    Spec("LockedArm", ck.LockedArm, {"arm": ARM, "joints": {"waist": 0.1}}),
    Spec("Arm.locked", lambda joints: ARM.locked(joints), {"joints": {"wrist": -0.2}}),
    Spec("DisabledPair", ck.DisabledPair, {"link1": "a", "link2": "b", "reason": "Never"}),
    Spec(
        "SelfCollisionPairs",
        ck.SelfCollisionPairs,
        {
            "robot": "r",
            "disabled": (ck.DisabledPair("a", "b", "Adjacent"),),
            "checked": (("a", "c"),),
            "samples": 10,
            "seed": 0,
        },
    ),
    Spec(
        "self_collision_pairs",
        lambda arm, samples, seed, always_fraction: ck.self_collision_pairs(
            arm, samples=samples, seed=seed, always_fraction=always_fraction
        ),
        {"arm": ARM, "samples": 20, "seed": 0, "always_fraction": 0.95},
    ),
    Spec("CollisionChecker.free", lambda q: CHECKER.free(q), {"q": Q}),
    Spec("CollisionChecker.clearance", lambda q: CHECKER.clearance(q), {"q": Q}),
    Spec(
        "CollisionChecker.check_segment",
        lambda q_start, q_goal: CHECKER.check_segment(q_start, q_goal),
        {"q_start": Q, "q_goal": Q * 0.9},
        free_fields=("time",),
    ),
    Spec(
        "plan_path",
        lambda q_start, q_goal, timeout, seed: ck.plan_path(
            CHECKER, q_start, q_goal, timeout=timeout, seed=seed
        ),
        {"q_start": Q, "q_goal": Q * 0.9, "timeout": 0.5, "seed": 0},
    ),
    Spec(
        "PlanningFailed",
        ck.PlanningFailed,
        {"reason": "no path", "pair": ("a", "b"), "argument": "q_start"},
        never_raises=True,
    ),
    Spec(
        "Rail",
        ck.Rail,
        {
            "points": np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.1]]),
            "s_min": 0.1,
            "s_max": 1.5,
            "transform_base_to_carriage": np.eye(4),
        },
    ),
    Spec(
        "Rail.line",
        ck.Rail.line,
        {"start": np.zeros(3), "end": np.array([0.0, 2.0, 0.0])},
        names=("points",),  # the rail the two ends make
    ),
    Spec(
        "Rail.to_base",
        RAIL.to_base,
        {"s": np.array([0.5, 1.0]), "points": np.array([[0.7, 0.2, 0.6]])},
    ),
    Spec("Rail.base_to_greenhouse", RAIL.base_to_greenhouse, {"s": np.array([0.5, 1.0])}),
    Spec("Rail.project", RAIL.project, {"points": np.array([[0.7, 0.2, 0.6]])}),
    Spec("Rail.stops", RAIL.stops, {"spacing": 0.5}),
    Spec(
        "graspable",
        lambda targets, directions, approach, step, tolerance, home: ck.graspable(
            ARM,
            targets,
            checker=CHECKER,
            directions=directions,
            approach=approach,
            step=step,
            tolerance=tolerance,
            home=home,
        ),
        {
            "targets": np.array([TARGET]),
            "directions": np.array([[0.96, 0.27, 0.0]]),
            "approach": 0.1,
            "step": 0.02,
            "tolerance": 0.4,
            "home": np.array([-1.5, 1.5, -1.5, 1.5]),
        },
    ),
    Spec(
        "row_reach",
        lambda fruit, stops, approach, dwell, margin, tolerance: ck.row_reach(
            ARM,
            RAIL,
            fruit,
            stops=stops,
            approach=approach,
            dwell=dwell,
            margin=margin,
            tolerance=tolerance,
        ),
        {
            "fruit": ROW_FRUIT,
            "stops": np.array([0.8, 1.0, 1.2]),
            "approach": 0.1,
            "dwell": 0.5,
            "margin": 0.0,
            "tolerance": 0.4,
        },
        free_fields=("cycle_time",),  # inf: that stop does not reach that fruit
    ),
    Spec(
        "RowReach",
        lambda fruit, stops, home, approach: dataclasses.replace(
            ROW_TABLE, fruit=fruit, stops=stops, home=home, approach=approach
        ),
        {
            "fruit": np.array(ROW_TABLE.fruit),
            "stops": np.array(ROW_TABLE.stops),
            "home": np.array(ROW_TABLE.home),
            "approach": 0.1,
        },
        names=("status", "q_grasp", "q_pre", "cycle_time", "beyond_rail", "vmax", "amax"),
        free_fields=("cycle_time",),
    ),
    Spec(
        "GraspCheck",
        lambda status, q_grasp, pitch: dataclasses.replace(
            GRASP, status=status, q_grasp=q_grasp, pitch=pitch
        ),
        {"status": np.zeros(1, np.int8), "q_grasp": np.array(GRASP.q_grasp), "pitch": np.zeros(1)},
        names=("q_grasp", "q_pre", "line_travel", "pitch"),
    ),
    Spec(
        "choose_stops",
        lambda stop_time: ck.choose_stops(ROW_TABLE, objective="time", stop_time=stop_time),
        {"stop_time": 3.0},
    ),
    Spec(
        "StopChoice",
        lambda stops, assignment, lower_bound: dataclasses.replace(
            ROW_CHOICE, stops=stops, assignment=assignment, lower_bound=lower_bound
        ),
        {
            "stops": np.array(ROW_CHOICE.stops),
            "assignment": np.array(ROW_CHOICE.assignment),
            "lower_bound": 1.0,
        },
    ),
    Spec("harvest_order", ck.harvest_order, {"cost": np.ones((4, 4)), "exact_limit": 12}),
    Spec(
        "plan_row",
        lambda fruit, speed, stop_time: ck.plan_row(
            ARM, RAIL, fruit, spacing=0.5, speed=speed, stop_time=stop_time, method="greedy"
        ),
        {"fruit": ROW_FRUIT, "speed": 0.3, "stop_time": 3.0},
    ),
    Spec(
        "naive_plan",
        lambda fruit, interval, speed: ck.naive_plan(
            ARM, RAIL, fruit, interval=interval, speed=speed
        ),
        {"fruit": ROW_FRUIT, "interval": 0.5, "speed": 0.3},
    ),
    Spec(
        "StopPlan",
        ck.StopPlan,
        {
            "s": 1.0,
            "fruit": (0,),
            "q_grasp": np.zeros((1, 4)),
            "q_pre": np.zeros((1, 4)),
            "cycle_time": 5.0,
        },
        names=("q_grasp", "q_pre", "via_home"),
    ),
    Spec(
        "RowPlan",
        lambda fruit, home, speed: dataclasses.replace(
            ROW_PLAN, fruit=fruit, home=home, speed=speed
        ),
        {"fruit": np.array(ROW_PLAN.fruit), "home": np.array(ROW_PLAN.home), "speed": 0.3},
        names=("vmax", "amax", "stops", "names", "unreachable"),
    ),
    Spec(
        "rail_row",
        lambda fruit, seed, plant_spacing, overhang: ck.rail_row(
            fruit, seed=seed, plant_spacing=plant_spacing, overhang=overhang
        ),
        {"fruit": 3, "seed": 0, "plant_spacing": 0.25, "overhang": 0.5},
    ),
    Spec("read_fruit", ck.read_fruit, {"path": FRUIT_CSV, "unit": "mm"}),
    Spec(
        "FruitFile",
        ck.FruitFile,
        {"positions": np.array([TARGET]), "names": ("a",), "directions": np.array([[1.0, 0, 0]])},
    ),
    # cukekin.vision
    Spec(
        "PinholeCamera",
        ck.PinholeCamera,
        {
            "fx": 600.0,
            "fy": 600.0,
            "cx": 320.0,
            "cy": 240.0,
            "width": 640,
            "height": 480,
            "distortion": (-0.12, 0.05, 1e-3, -5e-4, 0.0),
        },
        names=("distortion",),  # a focal length so short that the lens folds over
    ),
    Spec("PinholeCamera.project", VIS_CAMERA.project, {"points": np.array([[0.01, 0.02, 0.5]])}),
    Spec(
        "PinholeCamera.back_project",
        VIS_CAMERA.back_project,
        {"pixels": np.array([[300.0, 200.0]]), "depth": np.array([0.5])},
    ),
    Spec("default_camera", ck.default_camera, {}),
    Spec(
        "MountedCamera",
        ck.MountedCamera,
        {"camera": VIS_CAMERA, "arm": ARM, "transform_camera_to_tool": VIS_X},
    ),
    Spec(
        "MountedCamera.project",
        VIS.mounted.project,
        {"points": VIS_FRUIT, "q": VIS_Q},
        names=("points",),  # behind the camera from that pose
    ),
    Spec(
        "default_mount",
        lambda arm, q, back, up, tilt: ck.default_mount(arm, q, back=back, up=up, tilt=tilt),
        {"arm": ARM, "q": VIS_Q, "back": 0.12, "up": 0.06, "tilt": 0.35},
    ),
    Spec(
        "look_pose",
        ck.look_pose,
        {"arm": ARM, "fruit": VIS_FRUIT},
        names=("target",),  # UnreachableTarget: the fruit out of reach
    ),
    Spec(
        "VisionWorld",
        lambda **kwargs: ck.VisionWorld(arm=ARM, real=None, **kwargs),
        {
            "camera": VIS_CAMERA,
            "transform_camera_to_tool": VIS_X,
            "fruit": VIS_FRUIT,
            "pixel_std": 0.2,
            "depth_std": 2e-4,
            "fruit_velocity": np.zeros(3),
            "seed": 0,
        },
    ),
    Spec("VisionWorld.observe", VIS.world.observe, {"q": VIS_Q, "t": 0.0}),
    Spec(
        "Observation",
        lambda pixel, depth: VIS_SERVO.features(*ck.Observation(pixel, depth)),
        {"pixel": np.array(VIS_PIXELS[0]), "depth": 0.26},
    ),
    Spec(
        "paper_scenario",
        ck.paper_scenario,
        {
            "fruit": VIS_FRUIT,
            "hand_eye_error": (3e-3, 0.035),
            "pixel_std": 0.2,
            "depth_std": 2e-4,
            "fruit_velocity": np.zeros(3),
            "seed": 2,
        },
    ),
    Spec(
        "VisionScenario",
        lambda world, mounted, dead_band, lag, grasp_point: ck.VisionScenario(
            world, mounted, dead_band, lag, grasp_point
        ),
        {
            "world": VIS.world,
            "mounted": VIS.mounted,
            "dead_band": np.array(VIS.dead_band),
            "lag": 0.04,
            "grasp_point": np.zeros(3),
        },
    ),
    Spec(
        "VisualServo",
        ck.VisualServo,
        {"mounted": VIS.mounted, "mode": "pbvs", "gain": 8.0, "damping": 1e-3, "tolerance": 5e-4},
    ),
    Spec(
        "VisualServo.rates",
        VIS_SERVO.rates,
        {"q": VIS_Q, "pixel": np.array(VIS_PIXELS[0]), "depth": 0.26, "goal": VIS_GOAL},
        names=("singular",),  # SingularInteractionError: a state of the arm there
    ),
    Spec(
        "interaction_matrix",
        ck.interaction_matrix,
        {"mode": "ibvs", "point_camera": np.array([0.01, 0.02, 0.3])},
    ),
    Spec("camera_jacobian", ck.camera_jacobian, {"mounted": VIS.mounted, "q": VIS_Q}),
    Spec(
        "calibrate_hand_eye",
        ck.calibrate_hand_eye,
        {
            "transforms_tool_to_base": HE_TOOL,
            "transforms_target_to_camera": HE_TARGET,
            "setup": "eye-in-hand",
            "method": "park-martin",
            "refine_solution": True,
        },
    ),
    Spec(
        "HandEyeCalibration",
        lambda transform, rotation_rms, translation_rms, pairs: dataclasses.replace(
            HE_CAL,
            transform=transform,
            rotation_rms=rotation_rms,
            translation_rms=translation_rms,
            pairs=pairs,
        ),
        {
            "transform": np.array(HE_CAL.transform),
            "rotation_rms": 0.0,
            "translation_rms": 0.0,
            "pairs": 15,
        },
    ),
    Spec(
        "locate_fruit",
        ck.locate_fruit,
        {
            "mounted": VIS.mounted,
            "q": VIS_Q,
            "pixel": np.array(VIS_PIXELS[0]),
            "depth": 0.26,
            "pixel_std": 0.5,
            "depth_std": 1e-3,
            "q_std": 0.0,
        },
    ),
    Spec(
        "triangulate_fruit",
        ck.triangulate_fruit,
        {"mounted": VIS.mounted, "q": VIS_VIEWS, "pixels": VIS_PIXELS, "pixel_std": 0.5},
        names=("pixels",),  # views that do not see the fruit there, or the wrong count
    ),
    Spec(
        "FruitEstimate",
        ck.FruitEstimate,
        {"position": VIS_FRUIT, "covariance": np.eye(3) * 1e-6, "reprojection_rms": 0.0},
    ),
    Spec(
        "RateLimits.of",
        ck.RateLimits.of,
        {"arm": ARM, "period": 0.01, "vmax": np.full(4, 1.0), "amax": np.full(4, 5.0)},
    ),
    Spec(
        "RateLimits",
        ck.RateLimits,
        {"arm": ARM, "vmax": np.full(4, 1.0), "amax": np.full(4, 5.0), "period": 0.01},
    ),
    Spec(
        "JointPlant",
        ck.JointPlant,
        {"q": VIS_Q, "dead_band": np.full(4, 0.01), "lag": 0.04},
        names=("dead_band",),  # q of another length than the dead bands
    ),
    Spec(
        "JointPlant.advance",
        lambda setpoint, duration: VIS.plant(VIS_Q).advance(setpoint, duration),
        {"setpoint": VIS_Q + 0.01, "duration": 0.01},
    ),
    Spec(
        "ServoController",
        ck.ServoController,
        {"servo": VIS_SERVO, "goal": VIS_GOAL, "limits": VIS_LIMITS, "q_start": VIS_Q},
    ),
    Spec(
        "run_servo",
        _run_servo,
        {
            "servo": VIS_SERVO,
            "world": VIS.world,
            "plant": VIS.plant(VIS_Q),
            "goal": VIS_GOAL,
            "grasp_point": np.zeros(3),
            "limits": VIS_LIMITS,
            "max_cycles": 3,
            "t0": 0.0,
        },
        free_fields=("estimated_error",),  # NaN on the stop ramp's cycles (documented)
    ),
    Spec(
        "ServoRun",
        lambda setpoints, q, tool_error, period, servo_cycles: dataclasses.replace(
            VIS_RUN,
            setpoints=setpoints,
            q=q,
            tool_error=tool_error,
            period=period,
            servo_cycles=servo_cycles,
        ),
        {
            "setpoints": np.array(VIS_RUN.setpoints),
            "q": np.array(VIS_RUN.q),
            "tool_error": np.array(VIS_RUN.tool_error),
            "period": 0.01,
            "servo_cycles": VIS_RUN.servo_cycles,
        },
        names=("setpoints", "q", "estimated_error", "tool_error"),
        free_fields=("estimated_error",),
    ),
    Spec(
        "run_servo_over_can",
        lambda goal, q_start, max_cycles: ck.run_servo_over_can(
            VIS_SERVO, VIS.world, goal, q_start, max_cycles=max_cycles
        ),
        {"goal": VIS_GOAL, "q_start": VIS_Q, "max_cycles": 2},
        free_fields=("estimated_error",),
    ),
    Spec(
        "open_loop_approach",
        lambda scenario, q_home, target, pitch: ck.open_loop_approach(
            scenario, q_home, target, pitch=pitch
        ),
        {"scenario": VIS, "q_home": VIS_Q, "target": VIS_FRUIT - [0.05, 0.0, 0.0], "pitch": 0.0},
        names=("waypoint",),  # UnreachableTarget: no solution at that pitch
    ),
    Spec(
        "harvest_with_vision",
        _harvest,
        {
            "scenario": VIS,
            "q_home": VIS_Q,
            "mode": "pbvs",
            "approach": 0.05,
            "closed_loop": True,
            "max_cycles": 3,
            "fruit_estimate": None,
        },
        free_fields=("estimated_error",),
    ),
    Spec(
        "VisionHarvest",
        lambda move_error, fruit_estimate: dataclasses.replace(
            VIS_HARVEST, move_error=move_error, fruit_estimate=fruit_estimate
        ),
        {
            "move_error": np.array(VIS_HARVEST.move_error),
            "fruit_estimate": np.array(VIS_HARVEST.fruit_estimate),
        },
        free_fields=("estimated_error",),
    ),
    Spec(
        "SingularInteractionError",
        ck.SingularInteractionError,
        {"sigma_min": 1e-9, "threshold": 1e-6},
        never_raises=True,
    ),
)


def cases() -> Iterator[tuple[Spec, str, str, Any]]:
    """``(spec, parameter, value id, value)`` for every stand-in of every parameter."""
    for spec in SPECS:
        for param, base in spec.baseline.items():
            for vid, value in values_for(base).items():
                yield spec, param, vid, value


def _members(obj: object, skip: tuple[str, ...]) -> list[object]:
    if isinstance(obj, (list, tuple)):
        return list(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return [getattr(obj, f.name) for f in dataclasses.fields(obj) if f.name not in skip]
    return []


def arrays_in(obj: object, skip: tuple[str, ...] = (), depth: int = 0) -> list[np.ndarray]:
    """The arrays in ``obj``, its tuples and its dataclass fields (3 levels deep)."""
    if isinstance(obj, np.ndarray):
        return [obj]
    if depth > 3:
        return []
    return [a for m in _members(obj, skip) for a in arrays_in(m, skip, depth + 1)]


def floats_in(obj: object, skip: tuple[str, ...] = (), depth: int = 0) -> list[float]:
    """The Python floats in ``obj``, likewise."""
    if isinstance(obj, float):
        return [obj]
    if depth > 3:
        return []
    return [a for m in _members(obj, skip) for a in floats_in(m, skip, depth + 1)]


def call(spec: Spec, kwargs: dict[str, Any]) -> tuple[Any, ck.CukekinError | None, str | None]:
    """``(result, our error, description of a foreign exception)``."""
    try:
        return spec.fn(**kwargs), None, None
    except ck.CukekinError as error:
        return None, error, None
    except Exception as error:  # the failure the fuzz exists to catch
        return None, None, f"{type(error).__name__} leaked: {str(error)[:150]}"


def check_baseline(spec: Spec) -> str | None:
    """What is wrong with the valid call: an error, or a result sharing an input's memory."""
    kwargs = dict(spec.baseline)
    inputs = [a for v in kwargs.values() for a in arrays_in(v) if a.flags.writeable]
    result, error, leak = call(spec, kwargs)
    if leak is not None:
        return leak
    if error is not None:
        return None if spec.never_raises else f"the valid call raised {error!r}"
    outputs = arrays_in(result)
    if any(np.shares_memory(out, a) for out in outputs for a in inputs):
        return "the result is a view of an input"
    if dataclasses.is_dataclass(result) and any(out.flags.writeable for out in outputs):
        return "a value holds a writable array"
    return None


def _finite(spec: Spec, result: object) -> str | None:
    if spec.nan_rows:
        q = np.asarray(result.q)  # type: ignore[attr-defined]
        if q.dtype != np.float64:
            return f"q of dtype {q.dtype}"
        ok = np.asarray(result.ok)  # type: ignore[attr-defined]
        rows = np.broadcast_to(ok[..., None], q.shape) if ok.shape != q.shape else ok
        return None if np.isfinite(q[rows]).all() else "non-finite q in a row marked ok"
    if isinstance(result, ck.NumericIKResult):
        # Documented: q is NaN when not converged, and the residual the best start's.
        if result.converged:
            good = np.isfinite(result.q).all() and math.isfinite(result.residual)
            return None if good else "non-finite q or residual in a converged result"
        if not np.isnan(result.q).all() or math.isnan(result.residual):
            return "an unconverged result whose q is not NaN, or whose residual is NaN"
        return None
    for out in arrays_in(result, spec.free_fields):
        if out.dtype.kind in "OUSV":
            return f"an array of dtype {out.dtype} in the result"
        if out.dtype.kind in "fc" and not np.isfinite(out).all():
            return "non-finite values in the result"
    if not all(math.isfinite(v) for v in floats_in(result, spec.free_fields)):
        return "a non-finite float in the result"
    return None


def check(spec: Spec, param: str, value: Any) -> str | None:
    """What is wrong with calling ``spec`` with ``param=value``, or None.

    Right is: a finite result that shares no memory with ``value``, or a
    CukekinError whose message names ``param`` (or one of ``spec.names``);
    and no input changed. Exception classes must construct and print.
    """
    kwargs = dict(spec.baseline)
    kwargs[param] = value
    inputs = [a for v in kwargs.values() for a in arrays_in(v)]
    before = [a.copy() for a in inputs]
    result, error, leak = call(spec, kwargs)
    if leak is not None:
        return leak
    for a, copy in zip(inputs, before, strict=True):
        same = a.dtype == copy.dtype and a.shape == copy.shape
        if not same or not np.array_equal(a, copy, equal_nan=a.dtype.kind in "fc"):
            return "an input was changed"
    if error is not None:
        text = str(error)
        if spec.never_raises:
            return f"the constructor raised {type(error).__name__}: {text}"
        if param not in text and not any(n in text for n in spec.names):
            return f"the message names not {param!r}: {text!r}"
        return None
    if spec.never_raises:  # the root's message is the caller's: it may be empty
        usable = isinstance(result, ck.CukekinError) and (
            str(result) or spec.name == "CukekinError"
        )
        return None if usable else "no usable message"
    mine = [a for a in arrays_in(value) if a.flags.writeable]
    if any(np.shares_memory(out, a) for out in arrays_in(result) for a in mine):
        return "the result is a view of the argument"
    try:
        return _finite(spec, result)
    except Exception as exc:  # a result whose properties raise
        return f"reading the result raised {type(exc).__name__}: {str(exc)[:100]}"
