"""Review (rev-ik3): the seed bank of an arm with a huge-range joint.

A joint given limits of +-1e10 (or +-1e308, a URDF's "unlimited") was sampled over its
whole range: every bank start put it near 1e9, where a coordinate holds 1e-7 of
precision and the tool is kilometres away, and the bank's starts replaced the neutral
one, so such an arm solved none of its own FK images (all of them with the bank off).
The bank now samples within 1e3 of the neutral configuration (every real arm's range
fits: its bank is unchanged).
"""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck


def _arm(kind: str, limit: float) -> ck.Arm:
    def joint(name: str, parent: str, child: str, kind: str, axis: str, bound: float) -> str:
        return (
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="0.2 0 0.1"/><axis xyz="{axis}"/>'
            f'<limit lower="{-bound}" upper="{bound}" velocity="1" effort="1"/></joint>'
        )

    return ck.Arm.from_urdf(
        '<robot name="h"><link name="base"/><link name="a"/><link name="b"/><link name="c"/>'
        + joint("j0", "base", "a", "revolute", "0 0 1", 2.0)
        + joint("j1", "a", "b", kind, "1 0 0", limit)
        + joint("j2", "b", "c", "revolute", "0 1 0", 2.0)
        + "</robot>"
    )


@pytest.mark.parametrize("limit", [1e10, 1e308])
@pytest.mark.parametrize("kind", ["prismatic", "revolute"])
def test_an_arm_with_a_huge_range_joint_solves_its_own_fk_images(kind: str, limit: float) -> None:
    arm = _arm(kind, limit)
    q = np.random.default_rng(5).uniform(-1.5, 1.5, (12, 3))
    for target in (arm.fk(q), arm.fk(q)[:, :3, 3]):
        banked = ck.solve_ik(arm, target)
        off = ck.solve_ik(arm, target, seed_bank=0)
        assert off.ok.mean() >= 0.75  # the neutral start: as before the bank
        assert banked.ok.mean() >= max(0.9, off.ok.mean()), banked.status_names
        inside = (banked.q[banked.ok] >= arm.lower) & (banked.q[banked.ok] <= arm.upper)
        assert inside.all()
        assert float(np.max(banked.residual[banked.ok])) < 1e-9
