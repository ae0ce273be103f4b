"""Sensor signals of the simulated biped: wrench split and sensor frames, CoP, static weight, IMU."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from sim.dynamics import combined_cop, foot_wrenches, ground_cop, imu_signals, load_shares
from sim.footsteps import standing_stance
from sim.model import load_sim_model
from sim.params import SimParams
from sim.trajectory import standing
from testkit.sim_process import CONFIGS


def _rz(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_point_load_seen_by_a_sensor_above_the_sole_gives_back_the_load_point():
    # indicators.md section 3: F = (12, -5, 400) N at c = (0.3, -0.1, 0), sensor at c + (0.02, -0.01, 0.08).
    c = np.array([[0.3, -0.1, 0.0]])
    force = np.array([[12.0, -5.0, 400.0]])
    origins = np.array([[[0.3, -0.1]], [[0.3, -0.3]]])
    contact = np.array([[True, False]])
    for yaw in (0.0, 0.5):
        pos = np.array([c[0] + [0.02, -0.01, 0.08], [0.3, -0.3, 0.08]])[:, None, :]
        rot = np.repeat(_rz(yaw)[None, None], 2, axis=0)
        wrench, cop = foot_wrenches(c, force, np.zeros(1), origins, contact, pos, rot)
        assert cop[0] == pytest.approx(c[0], abs=1e-12)
        f_world = _rz(yaw) @ wrench[0, 0, :3]
        m_world = _rz(yaw) @ wrench[0, 0, 3:]
        assert f_world == pytest.approx(force[0])
        assert m_world == pytest.approx(np.cross(c[0] - pos[0, 0], force[0]))
        assert np.all(wrench[1] == 0.0)


def test_double_support_split_keeps_the_total_wrench():
    n = 50
    cop = np.column_stack([np.linspace(-0.05, 0.25, n), np.linspace(0.06, -0.06, n), np.zeros(n)])
    force = np.tile([5.0, -3.0, 760.0], (n, 1))
    tau = np.full(n, 1.5)
    origins = np.array([np.tile([0.0, 0.075], (n, 1)), np.tile([0.2, -0.075], (n, 1))])
    contact = np.ones((n, 2), dtype=bool)
    pos = origins[:, :, [0, 1, 1]] * np.array([1.0, 1.0, 0.0]) + np.array([0.0, 0.0, 0.04])
    rot = np.tile(np.eye(3), (2, n, 1, 1))
    share = load_shares(cop, origins, contact)
    assert np.allclose(share.sum(axis=1), 1.0) and np.all(share >= 0)
    wrench, total_cop = foot_wrenches(cop, force, tau, origins, contact, pos, rot)
    assert np.allclose(total_cop, cop, atol=1e-12)
    assert np.allclose(wrench[0, :, :3] + wrench[1, :, :3], force)
    assert np.allclose(wrench[:, :, 2], share.T * 760.0)
    # free moment about z: total moment about the CoP has only a z part equal to tau
    m_cop = sum(wrench[j, :, 3:] + np.cross(pos[j] - cop, wrench[j, :, :3]) for j in (0, 1))
    assert np.allclose(m_cop[:, :2], 0.0, atol=1e-9)
    assert np.allclose(m_cop[:, 2], tau)
    assert combined_cop(np.zeros((2, 3, 6)), pos[:, :3], rot[:, :3]).shape == (3, 3)
    assert np.isnan(combined_cop(np.zeros((2, 3, 6)), pos[:, :3], rot[:, :3])).all()


def test_ground_cop_of_a_static_body_is_below_its_com():
    com = np.array([[0.1, -0.2, 0.8]])
    cop, tau = ground_cop(com, np.array([[0.0, 0.0, 700.0]]), np.zeros((1, 3)))
    assert cop[0] == pytest.approx([0.1, -0.2, 0.0])
    assert tau[0] == pytest.approx(0.0)


def test_standing_robot_weighs_its_mass_and_matches_inverse_dynamics():
    sm = load_sim_model(CONFIGS / "models" / "sim_biped.urdf")
    params = SimParams()
    trial = standing(sm, params, standing_stance(0.0, params.step_width))
    weight = sm.mass * params.gravity
    assert trial.wrench[:, 0, 2].sum() == pytest.approx(weight, rel=1e-9)
    assert trial.wrench[0, 0, 2] == pytest.approx(trial.wrench[1, 0, 2], rel=1e-3)
    assert trial.cop[0, :2] == pytest.approx(trial.com[0, :2], abs=1e-9)
    data = sm.model.createData()
    tau = pin.rnea(sm.model, data, trial.q[0], np.zeros(sm.model.nv), np.zeros(sm.model.nv))
    rot = pin.Quaternion(trial.q[0, 3:7]).toRotationMatrix()
    f_w = rot @ tau[:3]
    assert f_w[2] == pytest.approx(weight)
    assert trial.imu_acc[0] == pytest.approx([0.0, 0.0, params.gravity])
    assert trial.imu_gyro[0] == pytest.approx([0.0, 0.0, 0.0])


def test_imu_specific_force_and_rate_are_in_the_base_frame():
    rot = pin.exp3(np.array([np.pi / 2, 0.0, 0.0]))[None]
    gyro, spec = imu_signals(rot, np.array([[0.0, 0.0, 1.0]]), np.zeros((1, 3)), 9.81)
    assert spec[0] == pytest.approx(rot[0].T @ [0.0, 0.0, 9.81])
    assert gyro[0] == pytest.approx([0.0, 1.0, 0.0], abs=1e-12)
