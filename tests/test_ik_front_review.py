"""Review (rev-ik3): the cucumber arm's IK front refuses a flag that is not a bool.

``strict`` was read by truth value: an array raised numpy's ``ValueError`` (no
CukekinError, no argument named) and ``"no"`` or ``1`` meant ``True``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import cukekin as ck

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
    for call in (
        lambda: ARM.ik(target, strict=strict),
        lambda: ARM.ik_solver.solve(target, strict=strict),
        lambda: ARM.ik(target, strict=strict, q_near=np.zeros(4)),
    ):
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
