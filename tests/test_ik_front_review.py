"""Review (rev-ik3): the cucumber arm's IK front refuses a flag that is not a bool.

``strict`` was read by truth value: an array raised numpy's ``ValueError`` (no
CukekinError, no argument named) and ``"no"`` or ``1`` meant ``True``.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import cukekin as ck
from cukekin._validate import MAX_ELEMENTS

ARM = ck.CucumberArm()
TARGETS: list[Any] = [
    [0.3, 0.1, 0.4],  # the one-target builtin's input
    np.array([[0.3, 0.1, 0.4]] * 2),  # a plain batch
    [[0, 0, 1]],  # the general path
]


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize(
    "strict", [np.array([True, False]), np.array(True), "no", 1, 0, None, 1.0, [True]]
)
def test_a_strict_that_is_not_a_bool_is_refused_by_name(target: Any, strict: Any) -> None:
    calls: list[Callable[[], object]] = [
        lambda: ARM.ik(target, strict=strict),
        lambda: ARM.ik_solver.solve(target, strict=strict),
        lambda: ARM.ik(target, strict=strict, q_near=np.zeros(4)),
    ]
    for call in calls:
        with pytest.raises(ck.InvalidArgumentError, match=r"^strict: expected True or False"):
            call()


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("strict", [True, False, np.bool_(True), np.bool_(False)])
def test_bools_and_numpys_bools_are_flags(target: Any, strict: Any) -> None:
    solved = ARM.ik(target, strict=False)
    if bool(strict) and not solved.all_ok:
        with pytest.raises(ck.UnreachableTarget):
            ARM.ik(target, strict=strict)
        with pytest.raises(ck.UnreachableTarget):
            ARM.ik_solver.solve(target, strict=strict)
    else:
        np.testing.assert_array_equal(ARM.ik(target, strict=strict).q, solved.q)
    reached = ARM.ik(ARM.tool_position([0.2, 0.5, 0.6, -0.9]), pitch=0.2, strict=strict)
    assert reached.all_ok


# A batch the input cap passes whose angles exceed MAX_ELEMENTS (4 per 3 numbers), or every
# branch's (16 per 3): refused before anything is allocated (a broadcast view costs nothing).
@pytest.mark.parametrize("solve", ["ik", "ik_all"])
def test_a_batch_whose_angles_exceed_the_cap_is_refused_before_allocation(solve: str) -> None:
    rows = MAX_ELEMENTS // 3 - 1
    target = np.broadcast_to(np.array([0.3, 0.1, 0.4]), (rows, 3))
    with pytest.raises(ck.InvalidArgumentError, match=r"^target: expected a batch whose result"):
        getattr(ARM, solve)(target)


# Under a 2.5 GB address-space limit: the plain batch (its arrays made in C), the general
# path (q_near; a broadcast view) and every branch each run out of memory: our error, named.
_MEMORY = (
    "import resource, sys, numpy as np, cukekin as ck\n"
    "arm = ck.CucumberArm()\n"
    "plain = np.zeros((50_000_000, 3))\n"
    "view = np.broadcast_to(np.zeros(3), (100_000_000, 3))\n"
    "resource.setrlimit(resource.RLIMIT_AS, (2500 << 20, 2500 << 20))\n"
    "calls = [lambda: arm.ik(plain), lambda: arm.ik(plain, q_near=np.zeros(4)),\n"
    "         lambda: arm.ik(view), lambda: arm.ik_all(view),\n"
    "         lambda: arm.ik_solver.solve(plain)]\n"
    "for k, call in enumerate(calls):\n"
    "    try:\n"
    "        call()\n"
    "    except ck.InvalidArgumentError as e:\n"
    "        if not (str(e).startswith('target: ') and 'memory' in str(e)):\n"
    "            sys.exit(f'{k}: {e}')\n"
    "    except MemoryError as e:\n"
    "        sys.exit(f'{k}: MemoryError {e}')\n"
    "    else:\n"
    "        sys.exit(f'{k}: solved')\n"
)


def test_a_batch_too_big_for_memory_gets_our_error_naming_target() -> None:
    run = subprocess.run(
        [sys.executable, "-c", _MEMORY], capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, (run.stdout + run.stderr)[-2000:]


class _WideSolverArm(ck.CucumberArm):
    """A subclass that brings its own solver: the same lengths, wider limits."""

    @property
    def ik_solver(self) -> ck.ClosedFormIK:
        return _WIDE.ik_solver


_WIDE = ck.CucumberArm(lower=[-3.0] * 4, upper=[3.0] * 4)


@pytest.mark.parametrize(
    "target",
    [[0.3, 0.1, 0.4], (0.3, 0.1, 0.4), np.array([0.3, 0.1, 0.4]), [[0.3, 0.1, 0.4]]],
)
def test_a_subclass_solver_answers_every_form_of_target(target: Any) -> None:
    """Review: a plain single target took the base arm's solver, a batch the subclass's."""
    arm = _WideSolverArm()
    assert not ARM.ik([0.3, 0.1, 0.4]).all_ok  # the base limits refuse it
    wide = _WIDE.ik(target)
    assert wide.all_ok
    for pitch in (0.0, 0):
        got = arm.ik(target, pitch=pitch)
        np.testing.assert_array_equal(got.q, wide.q)
        assert got.all_ok


def test_a_subclass_that_keeps_the_solver_keeps_the_one_call_path() -> None:
    class Plain(ck.CucumberArm):
        pass

    arm = Plain()
    assert arm._point == arm.ik_solver.solve_point
    np.testing.assert_array_equal(arm.ik([0.5, 0.1, 0.6]).q, ARM.ik([0.5, 0.1, 0.6]).q)


def _numeric_arm() -> ck.Arm:
    return ck.Arm(ARM.dh)


@pytest.mark.parametrize("strict", [np.array([True, False]), "no", 1, None])
def test_the_numerical_ik_refuses_a_strict_that_is_not_a_bool(strict: Any) -> None:
    arm = _numeric_arm()
    calls: list[Callable[[], object]] = [
        lambda: ck.solve_ik(arm, [5.0, 0.0, 0.0], strict=strict, max_iterations=1),
        lambda: arm.ik([5.0, 0.0, 0.0], strict=strict, max_iterations=1),
        lambda: ck.NumericIK(arm).solve([5.0, 0.0, 0.0], strict=strict),
    ]
    for call in calls:
        with pytest.raises(ck.InvalidArgumentError, match=r"^strict: expected True or False"):
            call()


def test_a_numerical_batch_whose_joint_values_exceed_the_cap_is_refused() -> None:
    """4 joint values per 3 target numbers: a broadcast view passes the input's cap.

    Under a 6 GB address-space limit (the targets' copy alone would take 34 GB).
    """
    rows = MAX_ELEMENTS // 3 - 1  # in a child: on a build without the cap it allocates
    code = (
        "import resource, sys, numpy as np, cukekin as ck\n"
        "arm = ck.Arm(ck.CucumberArm().dh)\n"
        "resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))\n"
        f"t = np.broadcast_to(np.array([5.0, 0.0, 0.0]), ({rows}, 3))\n"
        "try:\n"
        "    ck.solve_ik(arm, t)\n"
        "except ck.InvalidArgumentError as e:\n"
        "    sys.exit(0 if str(e).startswith('target: expected a batch whose') else str(e))\n"
        "except MemoryError as e:\n"
        "    sys.exit(f'MemoryError {e}')\n"
        "sys.exit('solved')\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, (run.stdout + run.stderr)[-2000:]
