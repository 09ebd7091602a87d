"""The identification model: FK against Pinocchio, the Jacobian against finite differences."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import cukekin as ck
from cukekin.calibration import _model as model

from .calibration_cases import scenario


def _params(seed: int = 0) -> tuple[model.Parameters, np.ndarray]:
    case = scenario(seed)
    params = model.Parameters.of_table(case.real.table, case.real.transform_base_to_instrument)
    params = dataclasses.replace(params, compliance=np.array(case.real.compliance))
    return params, case.q[:6]


def test_rigid_positions_are_the_arms_fk() -> None:
    case = scenario()
    params = model.Parameters.of_table(case.real.table, np.eye(4))
    q = case.q
    got = model.positions(params, np.eye(4), q, np.zeros_like(q))
    np.testing.assert_allclose(got, case.real.arm.fk(q)[:, :3, 3], atol=1e-14)


def test_compliant_positions_are_what_the_simulation_measures() -> None:
    case = scenario()
    params, q = _params()
    torque = model.deflected_torque(case.real.arm, params, q)
    # the simulation's arm carries the real zeros in its URDF: no zero shift to add
    got = model.positions(params, np.eye(4), q, torque)
    np.testing.assert_allclose(got, case.real.measure(q, noise=0.0), atol=1e-12)


def test_jacobian_matches_central_differences() -> None:
    case = scenario()
    params, q = _params()
    torque = model.deflected_torque(case.real.arm, params, q)
    jac = model.jacobian(params, np.eye(4), q, torque)
    size = jac.shape[-1]
    assert size == len(model.names(4)) == 6 + 5 * 4 + 3
    for j in range(size):
        h = 1e-6 if j < 6 + 4 * 4 + 3 else 1e-6 / 5.0  # compliances: rad per N m
        step = np.zeros(size)
        step[j] = h
        plus = model.positions(params.stepped(step), np.eye(4), q, torque)
        minus = model.positions(params.stepped(-step), np.eye(4), q, torque)
        np.testing.assert_allclose(
            jac[:, :, j], (plus - minus) / (2 * h), atol=2e-8, err_msg=model.names(4)[j]
        )


def test_gravity_sags_the_outstretched_arm() -> None:
    arm = ck.CucumberArm()
    q = np.array([[0.0, 0.0, 0.0, 0.0]])  # horizontal
    torque = model.gravity_torque(arm, q)
    assert torque[0, 0] == pytest.approx(0.0, abs=1e-12)  # the waist axis is vertical
    params = model.Parameters.of_table(arm.dh, np.eye(4))
    sagging = dataclasses.replace(params, compliance=np.array([0.0, 1e-3, 1e-3, 1e-3]))
    rigid = model.positions(params, np.eye(4), q, torque)
    sag = model.positions(sagging, np.eye(4), q, model.deflected_torque(arm, sagging, q))
    assert sag[0, 2] < rigid[0, 2] - 1e-3  # the tool drops by millimetres
    # shoulder torque of the horizontal arm: the weight of links 2-4 times their lever arms
    masses = [arm.model.inertias[i].mass for i in (2, 3, 4)]
    levers = [0.2846 / 2, 0.2846 + 0.433 / 2, 0.2846 + 0.433 + 0.1676 / 2]
    expected = 9.81 * float(np.dot(masses, levers))
    assert abs(torque[0, 1]) == pytest.approx(expected, rel=1e-3)


def test_rotation_vector_round_trip() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        w = rng.uniform(-2.0, 2.0, 3)
        np.testing.assert_allclose(model.rotation_vector(model.exp_rotation(w)), w, atol=1e-12)
    np.testing.assert_allclose(model.exp_rotation(np.zeros(3)), np.eye(3))
