"""Arm.from_model on edited models, memory of big URDFs, pickling, print(arm), one ik signature."""

from __future__ import annotations

import inspect
import multiprocessing
import pickle
import subprocess
import sys
import textwrap
from copy import deepcopy

import numpy as np
import pytest

import cukekin as ck
from tests.robots import UR5_URDF, robot_file, ur5_model

_EDITS = {
    "frame parentJoint": "f = m.frames[2]; f.parentJoint = 500; m.frames[2] = f",
    "joint idx_q": "j = m.joints[3]; j.setIndexes(3, 500, 2); m.joints[3] = j",
    "joint idx_v": "j = m.joints[3]; j.setIndexes(3, 2, 500); m.joints[3] = j",
    "parent": "m.parents[3] = 5",
}


@pytest.mark.parametrize("edit", sorted(_EDITS))
def test_an_inconsistent_model_is_refused_not_read_out_of_bounds(edit: str) -> None:
    # The frame edit was a heap overflow, then SIGSEGV (issue 24 rel 1); the joint edits
    # were read out of bounds silently.
    code = textwrap.dedent(
        f"""
        import pinocchio as pin, cukekin as ck
        m = pin.buildModelFromUrdf({str(robot_file(UR5_URDF))!r})
        {_EDITS[edit]}
        try:
            ck.Arm.from_model(m, "tool0")
        except ck.InvalidArgumentError as exc:
            print(exc.argument, "|", exc)
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith("model | model: expected a consistent pinocchio.Model")
    word = {"frame parentJoint": "parentJoint 500", "joint idx_q": "idx_q 500"}.get(edit, "")
    assert word in run.stdout


def test_a_consistent_model_still_loads() -> None:
    arm = ck.Arm.from_model(ur5_model(), "tool0")
    assert arm.n == 6


def test_memory_grows_with_the_model_not_frames_times_depth() -> None:
    # A chain copy per frame took 1.07 GB for 1000 joints x 5 fixed leaves (issue 24 rel 10);
    # 400 x 5 took 170 MB more than Pinocchio's two models. Chains are now built per frame
    # used (the tool's).
    code = textwrap.dedent(
        """
        import resource, cukekin as ck
        parts = ['<robot name="t"><link name="l0"/>']
        for i in range(1, 401):
            parts.append(
                f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
                f'<child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 0 1"/>'
                f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            )
            parts.extend(
                f'<link name="f{i}_{k}"/><joint name="fj{i}_{k}" type="fixed">'
                f'<parent link="l{i}"/><child link="f{i}_{k}"/></joint>'
                for k in range(5)
            )
        text = "".join(parts) + "</robot>"
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        arm = ck.Arm.from_urdf(text, "l400")
        arm.fk(arm.lower)
        print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024)
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert float(run.stdout) < 80.0  # MB


def _arms() -> list[ck.Arm]:
    table = ck.DHTable([ck.DHLink(a=0.3, alpha=0.5, d=0.1), ck.DHLink(a=0.2, alpha=0.0, d=0.0)])
    return [
        ck.CucumberArm(l4=0.2, vmax=0.7),
        ck.Arm(table, name="two"),
        ck.Arm.from_urdf(robot_file(UR5_URDF), "tool0"),
        ck.Arm.from_model(ur5_model(), "tool0"),
    ]


def _fk(arm: ck.Arm) -> np.ndarray:
    q = np.clip(np.full(arm.n, 0.3), arm.lower, arm.upper)
    result: np.ndarray = arm.fk(q)
    return result


@pytest.mark.parametrize("index", range(4))
def test_arms_pickle_and_deepcopy_to_the_same_arm(index: int) -> None:
    arm = _arms()[index]
    copy = pickle.loads(pickle.dumps(arm))
    assert type(copy) is type(arm) and repr(copy) == repr(arm)
    assert copy.tool_frame == arm.tool_frame and copy.joint_names == arm.joint_names
    np.testing.assert_array_equal(_fk(copy), _fk(arm))
    np.testing.assert_array_equal(copy.velocity_limit, arm.velocity_limit)
    np.testing.assert_array_equal(copy.acceleration_limit, arm.acceleration_limit)
    if isinstance(arm, ck.CucumberArm) and isinstance(copy, ck.CucumberArm):
        assert copy.lengths == arm.lengths
        np.testing.assert_array_equal(copy.ik([0.7, 0.2, 0.67]).q, arm.ik([0.7, 0.2, 0.67]).q)


@pytest.mark.parametrize("method", ["spawn", "fork"])
def test_arms_cross_a_process_pool(method: str) -> None:
    arms = _arms()
    with multiprocessing.get_context(method).Pool(2) as pool:
        results = pool.map(_fk, arms)
    for arm, result in zip(arms, results, strict=True):
        np.testing.assert_array_equal(result, _fk(arm))


def test_print_shows_joints_limits_and_lengths() -> None:
    text = str(ck.CucumberArm())
    assert "l1..l4 = 0.27, 0.2846, 0.433, 0.1676 m" in text
    lines = text.splitlines()
    assert lines[2].split() == ["waist", "revolute", "-90", "90", "28.65", "57.3", "[deg]"]
    assert [line.split()[0] for line in lines[2:]] == ["waist", "shoulder", "elbow", "wrist"]
    ur5 = str(ck.Arm.from_urdf(robot_file(UR5_URDF), "tool0"))
    assert "tool frame 'tool0'" in ur5 and "a URDF" in ur5
    assert "shoulder_pan_joint" in ur5 and "inf" in ur5  # URDF: no acceleration limits


def test_both_arms_take_the_same_ik_keywords() -> None:
    generic = inspect.signature(ck.Arm.ik)
    cucumber = inspect.signature(ck.CucumberArm.ik)
    assert list(generic.parameters) == list(cucumber.parameters)
    assert all(
        p.kind is inspect.Parameter.KEYWORD_ONLY
        for name, p in generic.parameters.items()
        if name not in ("self", "target", "options")
    )
    assert generic.parameters["options"].kind is inspect.Parameter.VAR_KEYWORD
    with pytest.raises(ck.InvalidArgumentError, match=r"^restarts:"):
        ck.CucumberArm().ik([0.7, 0.2, 0.67], restarts=3)
    ur5 = ck.Arm.from_urdf(robot_file(UR5_URDF), "tool0")
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch:"):
        ur5.ik([0.3, 0.2, 0.4], pitch=0.1)
    solution = ur5.ik([0.3, 0.2, 0.4], q_near=np.zeros(6), restarts=5, seed=1)
    assert solution.all_ok
    np.testing.assert_allclose(ur5.fk(solution.q)[:3, 3], [0.3, 0.2, 0.4], atol=1e-9)


def test_arm_behaviour_the_planners_read() -> None:
    cucumber, ur5 = ck.CucumberArm(), ck.Arm.from_urdf(robot_file(UR5_URDF), "tool0")
    assert cucumber.takes_pitch and cucumber.ik_solver.closed_form
    assert not ur5.ik_solver.closed_form
    assert cucumber.pitch_of([0.1, 0.5, -0.2, 0.05]) == pytest.approx(0.35, abs=1e-15)
    assert (cucumber.approach_column, ck.approach_column(ur5)) == (0, 2)
    assert ck.approach_column(cucumber) == 0
    assert cucumber.paper_gripper and not ur5.paper_gripper


class _TaggedCucumberArm(ck.CucumberArm):
    """A user's subclass: its own constructor signature, attribute and solver."""

    def __init__(self, tag: str) -> None:
        super().__init__(l1=0.3)
        self.tag = tag

    def describe(self) -> str:
        return f"{self.tag}: {self.lengths[0]}"


class _TaggedArm(ck.Arm):
    """A user's subclass of the generic arm, with an attribute of its own."""


def _subclassed_arms() -> list[ck.Arm]:
    cucumber = _TaggedCucumberArm("left")
    dh = _TaggedArm(ck.CucumberArm().dh)
    urdf = _TaggedArm.from_urdf(robot_file(UR5_URDF), "tool0")
    model = _TaggedArm.from_model(ur5_model(), "tool0")
    for k, arm in enumerate([dh, urdf, model]):
        arm.tag = f"arm{k}"  # type: ignore[attr-defined]
    return [cucumber, dh, urdf, model]


@pytest.mark.parametrize("index", range(4))
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_subclass_pickles_and_copies_as_itself_with_its_attributes(index: int, how: str) -> None:
    arm = _subclassed_arms()[index]
    _fk(arm)  # the cached kernels and solvers are the library's: rebuilt, not copied
    copy = pickle.loads(pickle.dumps(arm)) if how == "pickle" else deepcopy(arm)
    assert type(copy) is type(arm)
    assert copy.tag == arm.tag  # type: ignore[attr-defined]
    assert repr(copy) == repr(arm) and copy.tool_frame == arm.tool_frame
    np.testing.assert_array_equal(_fk(copy), _fk(arm))
    if isinstance(copy, _TaggedCucumberArm):
        assert copy.describe() == "left: 0.3"
        np.testing.assert_array_equal(copy.ik([0.7, 0.2, 0.67]).q, arm.ik([0.7, 0.2, 0.67]).q)


@pytest.mark.parametrize("index", range(4))
def test_the_library_declares_every_attribute_it_sets(index: int) -> None:
    # A plain arm pickles none of its attributes; a subclass pickles those outside
    # _LIBRARY_STATE, so an attribute the library adds must be declared there.
    arm = _arms()[index]
    _fk(arm)
    arm.jacobian(np.clip(np.full(arm.n, 0.3), arm.lower, arm.upper))
    pose = arm.fk(np.clip(np.full(arm.n, 0.3), arm.lower, arm.upper))
    arm.ik(pose[:3, 3] if isinstance(arm, ck.CucumberArm) else pose)
    assert arm.ik_solver is not None
    assert set(vars(arm)) <= type(arm)._LIBRARY_STATE
