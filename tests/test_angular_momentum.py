"""Normalised centroidal angular momentum (indicators.md §8), through Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from analysis.angular_momentum import normalised_angular_momentum

M_N, L = 77.5, 0.85853


def single_body(inertia: pin.Inertia) -> tuple[pin.Model, pin.Data]:
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
    return model, model.createData()


def test_normalisation_constant():
    assert M_N * L**2 == pytest.approx(57.12322, abs=5e-6)


def test_spinning_body():
    model, data = single_body(pin.Inertia(5.0, np.zeros(3), np.diag([1e-3, 1e-3, 2.0])))
    q = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    v = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    h = pin.computeCentroidalMomentum(model, data, q, v).angular
    am = normalised_angular_momentum(h[None], M_N, L)[0]
    np.testing.assert_allclose(am, [0.0, 0.0, 2.0 / 57.12322], atol=1e-8)
    assert am[2] == pytest.approx(0.0350120, abs=5e-8)


def test_straight_line_motion_has_no_angular_momentum():
    model, data = single_body(pin.Inertia(10.0, np.array([0.1, 0.0, -0.2]), np.diag([0.2, 0.3, 0.1])))
    q = np.array([1.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    v = np.array([0.5, -0.2, 0.1, 0.0, 0.0, 0.0])
    h = pin.computeCentroidalMomentum(model, data, q, v).angular
    np.testing.assert_allclose(normalised_angular_momentum(h[None], M_N, L), 0.0, atol=1e-14)


def test_humanoid_sum_of_body_momenta_about_the_com():
    model = pin.buildSampleModelHumanoid(True)
    data = model.createData()
    rng = np.random.default_rng(4)
    q = pin.randomConfiguration(model)
    q[:3] = [0.1, 0.2, 0.9]
    v = rng.normal(size=model.nv)
    hg = pin.computeCentroidalMomentum(model, data, q, v)
    com = data.com[0].copy()
    pin.forwardKinematics(model, data, q, v)
    manual = np.zeros(3)
    for j in range(1, model.njoints):
        momentum = data.oMi[j].act(model.inertias[j] * data.v[j])  # world-frame spatial momentum about the origin
        manual += momentum.angular - np.cross(com, momentum.linear)
    np.testing.assert_allclose(manual, hg.angular, atol=1e-10)


def test_bad_normalisation_is_an_error():
    with pytest.raises(ValueError, match="leg length > 0"):
        normalised_angular_momentum(np.zeros((1, 3)), 77.5, 0.0)
