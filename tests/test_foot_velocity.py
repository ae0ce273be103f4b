"""Stance-foot angular velocity (indicators.md §9): Pinocchio frame identities and the stance-foot choice."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from analysis.foot_velocity import horizontal_magnitude, stance_angular_velocity


def test_local_world_aligned_is_rotated_local_and_linear_is_position_rate():
    model = pin.buildSampleModelHumanoid(True)
    data = model.createData()
    fid = model.getFrameId("lleg_effector_body")
    rng = np.random.default_rng(6)
    q = pin.randomConfiguration(model)
    q[:3] = [0.0, 0.0, 0.9]
    v = rng.normal(size=model.nv)
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    lwa = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    local = pin.getFrameVelocity(model, data, fid, pin.LOCAL)
    rot, pos = data.oMf[fid].rotation.copy(), data.oMf[fid].translation.copy()
    np.testing.assert_allclose(lwa.angular, rot @ local.angular, atol=1e-12)
    dt = 1e-7
    pin.framesForwardKinematics(model, data, pin.integrate(model, q, v * dt))
    np.testing.assert_allclose(lwa.linear, (data.oMf[fid].translation - pos) / dt, atol=1e-5)


def test_stance_choice_and_magnitude():
    left = np.array([[0.1, 0.2, 0.3]] * 3)
    right = np.array([[-1.0, 0.0, 0.5]] * 3)
    out = stance_angular_velocity(left, right, np.array([0, 1, -1]))
    np.testing.assert_allclose(out[:2], [[0.1, 0.2, 0.3], [-1.0, 0.0, 0.5]])
    assert np.all(np.isnan(out[2]))
    np.testing.assert_allclose(horizontal_magnitude(out[:2]), [np.hypot(0.1, 0.2), 1.0])
