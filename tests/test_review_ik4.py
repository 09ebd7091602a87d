"""Review rev-ik4: the reach bound of hand-built models and the pickling of hostile subclasses.

Each test failed on main before its fix (the report of branch ``rev-ik4`` says how).
"""

from __future__ import annotations

import pickle
import sys
import threading
from copy import deepcopy
from typing import Any

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck


def _hand_model(
    joint: pin.JointModel, placement_rotation: np.ndarray, joints: int = 3
) -> pin.Model:
    """A chain of ``joints`` copies of ``joint``, 1 m apart along x, and a tool 1 m further."""
    model = pin.Model()
    parent = 0
    for k in range(joints):
        placement = pin.SE3(np.eye(3), np.zeros(3))
        if k > 0:
            placement = pin.SE3(placement_rotation, np.array([1.0, 0.0, 0.0]))
        parent = model.addJoint(parent, joint, placement, f"j{k}")
    model.lowerPositionLimit[:] = -1.0
    model.upperPositionLimit[:] = 1.0
    tool = pin.SE3(np.eye(3), np.array([1.0, 0.0, 0.0]))
    model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    return model


def _bound_fired(solution: ck.NumericIKSolution) -> bool:
    """Whether the reach bound called the target out of reach (no iteration spent)."""
    return bool(solution.status[0] == ck.IKStatus.OUT_OF_REACH and solution.iterations[0] == 0)


def test_a_prismatic_axis_longer_than_one_still_reaches_its_own_fk() -> None:
    """Axis (0, 0, 2): the slide moves 2 m for q = 1 (as Pinocchio's), the bound too."""
    model = _hand_model(pin.JointModelPrismaticUnaligned(np.array([0.0, 0.0, 2.0])), np.eye(3), 1)
    arm = ck.Arm.from_model(model, "tool")
    target = np.asarray(arm.fk(np.array([1.0])))[:3, 3]
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.array([1.0]))
    np.testing.assert_allclose(target, data.oMf[model.getFrameId("tool")].translation)
    solution = arm.ik(target[None], seed_bank=0)
    assert solution.status[0] == ck.IKStatus.OK
    assert solution.error[0] <= arm.ik_solver.options.tolerance


def test_a_revolute_axis_not_of_unit_length_turns_no_fk_point_unreachable() -> None:
    """Axis (0, 0, 1.5) stretches the links it turns: FK points lie past the plain sum."""
    model = _hand_model(pin.JointModelRevoluteUnaligned(np.array([0.0, 0.0, 1.5])), np.eye(3))
    arm = ck.Arm.from_model(model, "tool")
    q = np.array([0.0, 0.9, -0.8])
    target = np.asarray(arm.fk(q))[:3, 3]
    assert np.linalg.norm(target) > 3.0  # the sum of the placements' lengths
    assert not _bound_fired(arm.ik(target[None], seed_bank=0))


def test_placement_rotations_off_orthonormal_turn_no_fk_point_unreachable() -> None:
    """check_model lets a rotation be off by 1e-9; a 1e-12 tolerance must not see a bound."""
    model = _hand_model(pin.JointModelRZ(), pin.utils.rotate("x", 0.3) * (1.0 + 4e-10))
    arm = ck.Arm.from_model(model, "tool")
    target = np.asarray(arm.fk(np.zeros(3)))[:3, 3]
    assert np.linalg.norm(target) > 3.0
    solution = arm.ik(target[None], tolerance=1e-12, q_near=np.array([0.5, 0.5, 0.5]))
    assert not _bound_fired(solution)


class _SlottedArm(ck.CucumberArm):
    """A subclass that keeps its own attribute in a slot (and a private one, mangled)."""

    __slots__ = ("__secret", "tag")

    def __init__(self) -> None:
        super().__init__(l1=0.3)
        self.tag = "slot"
        self.__secret = 7

    def secret(self) -> int:
        return self.__secret


class _LockHolder(ck.Arm):
    """A subclass with a lock, which it leaves out of its state as Python's docs advise."""

    def __getstate__(self) -> dict[str, Any]:
        state = dict(vars(self))
        del state["lock"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        vars(self).update(state)
        self.lock = threading.Lock()


class _SuperState(ck.Arm):
    """A subclass whose ``__getstate__`` hands on object's (every attribute, the library's too)."""

    def __getstate__(self) -> Any:
        return super().__getstate__()


class _TaggedArm(ck.Arm):
    """A subclass with attributes of its own."""


class _MyLocked(ck.LockedArm):
    """A user's subclass of the locked arm."""


def test_a_subclass_with_slots_pickles_its_slots() -> None:
    arm = _SlottedArm()
    for copy in (pickle.loads(pickle.dumps(arm)), deepcopy(arm)):
        assert type(copy) is _SlottedArm
        assert copy.tag == "slot" and copy.secret() == 7
        assert copy.lengths == arm.lengths


def test_a_slot_never_set_stays_unset() -> None:
    arm = _SlottedArm()
    del arm.tag
    copy = pickle.loads(pickle.dumps(arm))
    assert not hasattr(copy, "tag") and copy.secret() == 7


def test_a_subclass_getstate_leaves_out_its_unpicklable_attribute() -> None:
    arm = _LockHolder(ck.CucumberArm().dh)
    arm.lock = threading.Lock()
    arm.tag = "kept"  # type: ignore[attr-defined]
    copy = pickle.loads(pickle.dumps(arm))
    assert type(copy) is _LockHolder
    assert copy.tag == "kept"  # type: ignore[attr-defined]
    assert copy.lock.acquire(blocking=False)
    np.testing.assert_array_equal(copy.fk(np.zeros(4)), arm.fk(np.zeros(4)))


def test_a_getstate_that_returns_the_library_state_pickles_only_its_own() -> None:
    # object.__getstate__ of an arm holds the compiled core: not picklable, never pickled.
    arm = _SuperState(ck.CucumberArm().dh)
    arm.fk(np.zeros(4))
    arm.tag = 3  # type: ignore[attr-defined]
    copy = pickle.loads(pickle.dumps(arm))
    assert copy.tag == 3


def test_a_subclass_of_the_locked_arm_pickles_as_itself() -> None:
    parent = ck.CucumberArm()
    arm = _MyLocked(parent, {parent.joint_names[-1]: 0.25})
    arm.tag = "mine"  # type: ignore[attr-defined]
    q = np.full(arm.n, 0.2)
    arm.fk(q)
    assert set(vars(arm)) - {"tag"} <= type(arm)._LIBRARY_STATE
    for copy in (pickle.loads(pickle.dumps(arm)), deepcopy(arm)):
        assert type(copy) is _MyLocked
        assert copy.tag == "mine"  # type: ignore[attr-defined]
        assert dict(copy.locked_joints) == dict(arm.locked_joints)
        np.testing.assert_array_equal(copy.fk(q), arm.fk(q))
    plain = parent.locked({parent.joint_names[-1]: 0.25})
    assert type(pickle.loads(pickle.dumps(plain))) is ck.LockedArm


def test_pickling_while_another_thread_sets_attributes_never_fails() -> None:
    # The state was a comprehension over the live __dict__: a thread setting an attribute
    # mid-iteration raised "dictionary changed size during iteration" (88 of 1000 here).
    arm = _TaggedArm(ck.CucumberArm().dh)
    for k in range(400):
        setattr(arm, f"a{k}", k)
    stop = threading.Event()

    def churn() -> None:
        i = 0
        while not stop.is_set():
            setattr(arm, f"x{i % 7}", i)
            vars(arm).pop(f"x{(i + 3) % 7}", None)
            i += 1

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    thread = threading.Thread(target=churn)
    thread.start()
    try:
        for _ in range(1000):
            data = pickle.dumps(arm)
    finally:
        stop.set()
        thread.join()
        sys.setswitchinterval(interval)
    assert pickle.loads(data).a399 == 399


class _MyCalibrated(ck.CalibratedCucumberArm):
    """A user's subclass of the calibrated arm."""


def test_a_subclass_of_the_calibrated_arm_pickles_as_itself() -> None:
    nominal = ck.CucumberArm()
    arm = _MyCalibrated(nominal, nominal.dh)
    arm.tag = "mine"  # type: ignore[attr-defined]
    q = np.array([0.1, 0.4, -0.3, 0.2])
    arm.fk(q)
    arm.ik(arm.tool_position(q))
    assert set(vars(arm)) - {"tag"} <= type(arm)._LIBRARY_STATE
    for copy in (pickle.loads(pickle.dumps(arm)), deepcopy(arm)):
        assert type(copy) is _MyCalibrated
        assert copy.tag == "mine"  # type: ignore[attr-defined]
        np.testing.assert_array_equal(copy.fk(q), arm.fk(q))
    plain = ck.CalibratedCucumberArm(nominal, nominal.dh)
    assert type(pickle.loads(pickle.dumps(plain))) is ck.CalibratedCucumberArm


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.booleans(),  # prismatic
            st.floats(0.3, 3.0),  # axis length
            st.floats(-1.0, 1.0),  # placement x [m]
            st.floats(-3.0, 3.0),  # placement rotation about x [rad]
        ),
        min_size=1,
        max_size=6,
    ),
    st.integers(0, 2**32 - 1),
)
def test_no_fk_point_of_a_hand_built_chain_is_beyond_the_bound(
    joints: list[tuple[bool, float, float, float]], seed: int
) -> None:
    model = pin.Model()
    parent = 0
    rng = np.random.default_rng(seed)
    for k, (prismatic, length, x, angle) in enumerate(joints):
        axis = rng.normal(size=3)
        axis *= length / np.linalg.norm(axis)
        joint = (
            pin.JointModelPrismaticUnaligned(axis)
            if prismatic
            else pin.JointModelRevoluteUnaligned(axis)
        )
        placement = pin.SE3(pin.utils.rotate("x", angle), np.array([x, 0.1, 0.0]))
        parent = model.addJoint(parent, joint, placement, f"j{k}")
    model.lowerPositionLimit[:] = -0.8
    model.upperPositionLimit[:] = 0.8
    tool = pin.SE3(np.eye(3), np.array([0.2, 0.0, 0.1]))
    model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    arm = ck.Arm.from_model(model, "tool")
    q = rng.uniform(-0.8, 0.8, (20, arm.n))
    q[:10] = np.where(rng.random((10, arm.n)) < 0.5, -0.8, 0.8)  # corners: the far points
    targets = np.asarray(arm.fk(q))[:, :3, 3]
    solution = arm.ik(targets, max_iterations=1, restarts=0, tolerance=1e-12)
    fired = (solution.status == ck.IKStatus.OUT_OF_REACH) & (solution.iterations == 0)
    assert not fired.any(), targets[fired]


class _LibrarySlot(ck.Arm):
    """A subclass whose slots hold a library attribute (the compiled core) and its own."""

    __slots__ = ("_core", "tag")
    tag: str


def test_a_slot_that_holds_a_library_attribute_is_rebuilt_not_pickled() -> None:
    arm = _LibrarySlot(ck.CucumberArm().dh)
    arm.tag = "own"
    copy = pickle.loads(pickle.dumps(arm))
    assert type(copy) is _LibrarySlot and copy.tag == "own"
    assert copy._core is not arm._core
    np.testing.assert_array_equal(copy.fk(np.zeros(4)), arm.fk(np.zeros(4)))
