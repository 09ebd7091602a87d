"""Every public entry point against junk: a correct result or our error, naming the argument.

Never another exception type, never NaN in a result marked ok, never a silently
wrong shape, never a changed input, never a result that is a view of an input.
Two halves: hypothesis drawing junk for the main entry points, and a table
(tests/fuzz_cases.py) replacing each parameter of every public callable of
``cukekin`` in turn by the values numpy and Python make awkward (big-endian
dtypes, 0-d and object arrays, Python ints beyond float range, numpy scalar
types, huge and tiny finite values, bool, complex, strings, None).

A case that cannot be fixed yet goes into ``KNOWN`` (or ``BASELINE_KNOWN``)
with its reason and runs as ``xfail(strict=True)``: once it passes, the
strict mark fails until the entry is removed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from cukekin import canbus
from tests.fuzz_cases import BIG, SPECS, Spec, cases, check, check_baseline

ARM = ck.CucumberArm()
CODEC = canbus.Codec()

SPECIAL = st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300, -0.0, 0.0, 5e-324])
AWKWARD = st.sampled_from(
    [
        BIG,
        -BIG,
        np.float32(0.5),
        np.float16(0.25),
        np.int16(1),
        np.uint64(2**63),
        np.bool_(False),
        np.longdouble("1e400"),
        np.array(0.5),
        np.array(0.5, dtype=">f8"),
        np.array(BIG, dtype=object),
        np.array([0.1, 0.2, 0.3], dtype=">f8"),
        np.array([0.1, 0.2, 0.3, 0.4], dtype=">f4"),
        np.array([0.1, 0.2, 0.3], dtype=object),
        np.array([BIG, 0.2, 0.3], dtype=object),
        [BIG, 0.2, 0.3],
        [0.1, 0.2, 0.3, BIG],
        np.full((2, 4), 1e300),
        np.full((2, 3), 5e-324),
        np.full(4, 1.7976931348623157e308),
    ]
)
SCALARS = st.one_of(
    st.floats(),
    st.integers(-(10**6), 10**6),
    st.booleans(),
    st.none(),
    st.text(max_size=3),
    st.complex_numbers(max_magnitude=10),
    SPECIAL,
    AWKWARD,
)
DTYPES: list[np.dtype[Any]] = [
    np.dtype(name) for name in ("<f8", "<f4", "<i8", "<c16", "?", "u1", ">f8", ">i4", "<f2")
]
ARRAYS: st.SearchStrategy[np.ndarray] = hnp.arrays(
    dtype=st.sampled_from(DTYPES),
    shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5),
)
RAGGED = st.lists(st.one_of(st.floats(), st.lists(st.floats(), max_size=4)), max_size=5)
JUNK = st.one_of(
    SCALARS, ARRAYS, RAGGED, st.dictionaries(st.text(max_size=2), st.floats(), max_size=2)
)


def attempt(fn: Callable[..., Any], names: tuple[str, ...], *args: Any, **kwargs: Any) -> Any:
    """Call ``fn``: its result, or None after checking the error is ours and names an argument."""
    try:
        return fn(*args, **kwargs)
    except ck.CukekinError as error:
        text = str(error)
        assert any(name in text for name in names), f"{text!r} names none of {names}"
        return None
    except Exception as error:  # pragma: no cover - the failure this file exists to catch
        pytest.fail(f"{type(error).__name__} leaked from {fn.__name__}: {error}")


def _numeric(value: Any) -> np.ndarray | None:
    try:
        array = np.asarray(value)
    except (ValueError, TypeError):
        return None
    return array if array.dtype.kind in "iuf" else None


@settings(max_examples=150)
@given(JUNK)
def test_fk_jacobian_within_limits(q: Any) -> None:
    for name, expected in (("fk", (4, 4)), ("jacobian", (6, 4)), ("within_limits", ())):
        result = attempt(getattr(ARM, name), ("q",), q)
        if result is None:
            continue
        batch = np.shape(q)[:-1]
        assert result.shape == (*batch, *expected)
        assert np.isfinite(result).all()


@settings(max_examples=150)
@given(JUNK, st.one_of(st.just(0.0), SCALARS))
def test_ik(target: Any, pitch: Any) -> None:
    for name in ("ik", "ik_all", "reachable"):
        result = attempt(getattr(ARM, name), ("target", "pitch"), target, pitch=pitch)
        if result is None:
            continue
        if name == "reachable":
            assert result.shape == np.shape(target)[:-1]
            continue
        ok = np.asarray(result.ok)
        q = np.asarray(result.q)
        assert np.isfinite(q[ok]).all() and np.isnan(q[~ok]).all()
        residual = np.asarray(result.residual)
        assert (residual[ok] < 1e-9).all() and np.isnan(residual[~ok]).all()


@settings(max_examples=60)
@given(JUNK)
def test_ik_q_near(q_near: Any) -> None:
    result = attempt(ARM.ik, ("q_near",), [[0.7, 0.2, 0.67], [0.6, 0.1, 0.6]], q_near=q_near)
    if result is not None:
        assert result.ok.all()


@settings(max_examples=100)
@given(JUNK, JUNK, st.one_of(st.just(1.0), JUNK), st.one_of(st.just(np.linspace(0, 1, 5)), JUNK))
def test_cycloidal(q0: Any, qf: Any, duration: Any, t: Any) -> None:
    traj = attempt(ck.cycloidal, ("q0", "qf", "duration", "t"), q0, qf, duration, t)
    if traj is not None:
        assert np.isfinite(traj.q).all() and np.isfinite(traj.dq).all()
        assert traj.q.shape == traj.dq.shape == traj.ddq.shape
        assert traj.q.shape[-2] == np.shape(t)[0]


@settings(max_examples=60)
@given(JUNK, JUNK, JUNK, JUNK)
def test_min_duration(q0: Any, qf: Any, vmax: Any, amax: Any) -> None:
    result = attempt(ck.min_duration, ("q0", "qf", "vmax", "amax"), q0, qf, vmax, amax)
    if result is not None:
        assert np.isfinite(result).all() and (result >= 0).all()


@settings(max_examples=60)
@given(JUNK, st.one_of(st.just(0.01), JUNK))
def test_clock_and_sampled(duration: Any, period: Any) -> None:
    attempt(ck.controller_clock, ("duration", "period"), duration, period)
    traj = attempt(
        ck.sampled_cycloidal,
        ("duration", "period", "q0", "qf"),
        np.zeros(4),
        np.ones(4),
        duration,
        period,
    )
    if traj is not None:
        assert traj.n_samples >= 1 and np.isfinite(traj.q).all()


@settings(max_examples=100)
@given(JUNK, JUNK, JUNK, JUNK, JUNK)
def test_dh_link(a: Any, alpha: Any, d: Any, lower: Any, name: Any) -> None:
    attempt(
        ck.DHLink,
        ("a", "alpha", "d", "lower", "upper", "name"),
        a=a,
        alpha=alpha,
        d=d,
        lower=lower,
        name=name if isinstance(name, str) else "j",
    )
    attempt(ck.DHLink, ("name",), a=0.1, alpha=0.0, d=0.0, name=name)


@settings(max_examples=60)
@given(JUNK, JUNK, st.one_of(st.just("standard"), JUNK))
def test_dh_table_and_urdf(base: Any, tool: Any, convention: Any) -> None:
    link = ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="j")
    table = attempt(
        ck.DHTable, ("base", "tool", "convention"), (link,), convention, base=base, tool=tool
    )
    if table is not None:
        assert "<robot" in ck.to_urdf(table)
    attempt(ck.DHTable, ("links",), base)
    attempt(ck.to_urdf, ("table",), base)


@settings(max_examples=60)
@given(JUNK, st.sampled_from(["l1", "l2", "l3", "l4", "lower", "upper"]))
def test_cucumber_arm_constructor(value: Any, keyword: str) -> None:
    arm = attempt(ck.CucumberArm, (keyword, "lower"), **{keyword: value})
    if arm is not None:
        assert arm.n == 4


@settings(max_examples=40)
@given(JUNK, st.one_of(st.just(None), JUNK))
def test_numeric_ik(target: Any, q0: Any) -> None:
    result = attempt(
        ck.numeric_ik,
        ("target", "q0"),
        ARM.model,
        target,
        "tool",
        q0=q0,
        max_iterations=20,
        restarts=0,
    )
    if result is not None:
        assert np.isfinite(result.q).all() and result.q.shape == (4,)


@settings(max_examples=60)
@given(JUNK, JUNK)
def test_error_analysis(q_command: Any, q_measured: Any) -> None:
    result = attempt(ck.pose_error, ("q_command", "q_measured"), ARM, q_command, q_measured)
    if result is not None:
        assert np.isfinite(result.tool).all()
    attempt(
        ck.estimate_joint_offsets,
        ("q_command", "q_measured", "positions"),
        ARM,
        q_command,
        positions=q_measured,
    )


@settings(max_examples=60)
@given(JUNK, JUNK)
def test_waypoints_zones_workspace(value: Any, other: Any) -> None:
    attempt(ck.Waypoint, ("q",), "w", q=value)
    attempt(ck.Waypoint, ("position",), "w", position=value)
    attempt(ck.Waypoint, ("duration", "q"), "w", q=(0, 0.5, -0.5, 0), duration=value)
    attempt(ck.KeepOutBox, ("lower", "upper"), value, other)
    attempt(ck.KeepOutHalfSpace, ("normal", "offset"), value, other)
    attempt(ck.workspace_boundary, ("pitch", "samples"), ARM, pitch=value)
    attempt(ck.workspace_boundary, ("samples",), ARM, samples=value)


@settings(max_examples=100)
@given(JUNK, st.integers(-5, 1000))
def test_can_codec(q: Any, counter: int) -> None:
    data = attempt(CODEC.encode_setpoint, ("q", "theta"), q, counter)
    if data is not None:
        assert len(data) == 8
        decoded, _ = CODEC.decode_setpoint(data)
        assert np.abs(decoded - np.asarray(q, dtype=float)).max() <= math.radians(0.005) + 1e-12
    frames = attempt(CODEC.encode_trajectory, ("q", "theta"), q)
    if frames is not None:
        assert all(len(f) == 8 for f in frames)


def test_one_bad_row_in_a_huge_batch_keeps_the_others() -> None:
    targets = np.tile([[0.7, 0.2, 0.67], [0.55, -0.25, 0.8], [0.75, -0.15, 0.45]], (400_000, 1))
    targets[777_777] = [math.nan, 0.0, 0.0]
    targets[123_456] = [1e300, 0.0, 0.0]
    solution = ARM.ik(targets)
    assert int((~solution.ok).sum()) == 2
    assert solution.status[777_777] == ck.IKStatus.NON_FINITE
    assert solution.status[123_456] == ck.IKStatus.OUT_OF_REACH
    assert np.isfinite(solution.q[solution.ok]).all()
    q = np.tile(np.radians([15.95, 55.82, -33.48, -22.34]), (300_000, 1))
    q[5] = math.nan
    with pytest.raises(ck.NonFiniteError, match=r"^q: .*index \(5, 0\)"):
        ARM.fk(q)


# Every public callable, one parameter at a time (tests/fuzz_cases.py).

# Stand-ins that still fail, each with its reason, as ``xfail(strict=True)``: a case
# that starts to pass fails until it is removed here.
BASELINE_KNOWN: dict[str, str] = {}
"""Spec name -> why its valid call shares memory with an input."""

_RAGGED = "any_ragged any_ragged_deep"
KNOWN: dict[tuple[str, str], tuple[str, str]] = {}
"""(spec name, parameter) -> (space-separated value ids, why they fail)."""


def _groups() -> dict[tuple[str, str], tuple[Spec, list[tuple[str, Any]]]]:
    groups: dict[tuple[str, str], tuple[Spec, list[tuple[str, Any]]]] = {}
    for spec, param, vid, value in cases():
        groups.setdefault((spec.name, param), (spec, []))[1].append((vid, value))
    return groups


GROUPS = _groups()


def _problems(key: tuple[str, str], known: bool) -> list[str]:
    spec, values = GROUPS[key]
    bad = set(KNOWN[key][0].split()) if key in KNOWN else set()
    found = []
    for vid, value in values:
        if (vid in bad) == known:
            problem = check(spec, key[1], value)
            if problem is not None:
                found.append(f"{vid}: {problem}")
    return found


@pytest.mark.parametrize(
    "spec",
    [
        pytest.param(
            spec,
            id=spec.name,
            marks=[pytest.mark.xfail(strict=True, reason=BASELINE_KNOWN[spec.name])]
            if spec.name in BASELINE_KNOWN
            else [],
        )
        for spec in SPECS
    ],
)
def test_valid_call_owns_its_result(spec: Spec) -> None:
    """The valid call returns results that share no memory with writable inputs."""
    problem = check_baseline(spec)
    assert problem is None, problem


@pytest.mark.parametrize("key", list(GROUPS), ids=[f"{n}-{p}" for n, p in GROUPS])
def test_awkward_values(key: tuple[str, str]) -> None:
    """Each stand-in: a finite result that is no view of it, or our error naming the argument."""
    problems = _problems(key, known=False)
    assert not problems, problems


@pytest.mark.parametrize(
    "key",
    [
        pytest.param(key, id=f"{key[0]}-{key[1]}", marks=pytest.mark.xfail(strict=True, reason=why))
        for key, (_, why) in KNOWN.items()
    ],
)
def test_awkward_values_known_to_leak(key: tuple[str, str]) -> None:
    """The stand-ins that still fail (KNOWN lists them, with the reason)."""
    problems = _problems(key, known=True)
    assert not problems, problems


def test_the_table_covers_every_public_callable() -> None:
    covered = {spec.name.split(".")[0].split("(")[0] for spec in SPECS}
    # Enums (Reach too), the functions without arguments (nothing to fuzz), and PlannedPath (the
    # result type of plan_path: an ndarray, built by the planner only).
    skipped = (
        "Convention",
        "IKStatus",
        "TimeLaw",
        "simd_path",
        "num_threads",
        "example_robot_data_folder",
        "PlannedPath",
        "Reach",
        # the vision side's enum and Literal aliases (HandEyeSetup is one too)
        "ServoStatus",
        "ServoMode",
        "HandEyeMethod",
        "HandEyeSetup",
        "DisableReason",  # the Literal of a DisabledPair's reason
    )
    public = {name for name in ck.__all__ if callable(getattr(ck, name)) and name not in skipped}
    assert public <= covered, sorted(public - covered)


def test_the_known_failures_name_real_cases() -> None:
    every = {(spec.name, param, vid) for spec, param, vid, _ in cases()}
    for (name, param), (vids, _) in KNOWN.items():
        for vid in vids.split():
            assert (name, param, vid) in every, (name, param, vid)
    assert set(BASELINE_KNOWN) <= {spec.name for spec in SPECS}
