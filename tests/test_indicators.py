"""compute_indicators end to end on a robot model: a static stance (analytic answers) and a moving one
(every indicator equals its module applied to Pinocchio's own quantities)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from analysis.fpe import foot_placement_estimator
from analysis.indicators import IndicatorConfig, compute_indicators
from analysis.model import robot_model_from_config
from analysis.phases import Phase
from analysis.support import signed_distance_hull
from analysis.trial_data import TrialData, Wrench

N = 12


@pytest.fixture(scope="module")
def robot():
    from robot_config import load_robot_config

    return robot_model_from_config(load_robot_config("sim-reemc"))


def standing_q(robot) -> np.ndarray:
    model, data = robot.model, robot.create_data()
    q = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q)
    q[2] = -min(data.oMf[f].translation[2] for f in robot.sole_frames)
    return q


def trial(robot, q, v, left, right) -> TrialData:
    return TrialData(source="synthetic", t=np.arange(q.shape[0]) * 0.01, joint_names=robot.joint_names, q=q, v=v,
                     a=None, tau=None, left=left, right=right)


def static_wrenches(robot, q, share_left):
    """Foot wrenches (sole axes, about the sole origin) whose combined CoP is the CoM projection."""
    data = robot.create_data()
    com = pin.centerOfMass(robot.model, data, q)
    pin.framesForwardKinematics(robot.model, data, q)
    o = [data.oMf[f].translation for f in robot.sole_frames]
    weight = robot.mass * 9.81
    p_left = np.array([com[0] + 0.01, o[0][1] - 0.01, o[0][2]])
    p_right = (np.array([com[0], com[1], o[1][2]]) - share_left * p_left) / (1 - share_left) if share_left < 1 else p_left
    out = []
    for share, p, origin, f in ((share_left, p_left, o[0], robot.sole_frames[0]), (1 - share_left, p_right, o[1], robot.sole_frames[1])):
        force = np.array([0.0, 0.0, share * weight])
        rot = data.oMf[f].rotation
        out.append(Wrench(np.tile(rot.T @ force, (N, 1)), np.tile(rot.T @ np.cross(p - origin, force), (N, 1))))
    return com, o, out


def test_static_double_support(robot):
    q = np.tile(standing_q(robot), (N, 1))
    com, soles, (left, right) = static_wrenches(robot, q[0], 0.6)
    ind = compute_indicators(robot, trial(robot, q, np.zeros((N, robot.model.nv)), left, right),
                             np.ones(N, bool), np.ones(N, bool), IndicatorConfig(leg_length=0.86, smoothing_lam=1e-3))
    assert np.all(ind.phase == Phase.DS)
    np.testing.assert_allclose(ind.cop[:, :2], np.tile(com[:2], (N, 1)), atol=1e-12)
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, q[0])
    corners = [data.oMf[f].act(np.array([x, y, 0.0]))[:2] for f, poly in zip(robot.sole_frames, robot.polygons, strict=True)
               for x, y in poly]
    expected = signed_distance_hull(com[:2], np.array(corners))
    np.testing.assert_allclose(ind.d_bp, expected, atol=1e-12)
    np.testing.assert_allclose(ind.d_bc, expected, atol=1e-12)  # at rest CP = FPE = CoM projection
    np.testing.assert_allclose(ind.d_bf, expected, atol=1e-12)
    np.testing.assert_allclose(ind.fpe[:, :2], np.tile(com[:2], (N, 1)), atol=1e-12)
    np.testing.assert_allclose(ind.am, 0.0, atol=1e-15)
    inner = np.isfinite(ind.dd_bf)  # 12 samples at 100 Hz: only the centres whose ±48 ms window fits the phase
    np.testing.assert_array_equal(np.flatnonzero(inner), [5, 6])
    np.testing.assert_allclose(ind.dd_bf[inner], 0.0, atol=1e-9)
    pivot = 0.5 * (soles[0] + soles[1])
    h = com[2] - pivot[2]
    np.testing.assert_allclose(ind.orbital_energy, np.tile(-9.81 / (2 * h) * (com[:2] - pivot[:2]) ** 2, (N, 1)), atol=1e-12)
    assert np.all(ind.stance == -1) and np.all(np.isnan(ind.foot_angular_velocity))


def test_static_left_single_support_uses_the_left_sole_only(robot):
    q = np.tile(standing_q(robot), (N, 1))
    _, _, (left, right) = static_wrenches(robot, q[0], 1.0)
    contact_left, contact_right = np.ones(N, bool), np.zeros(N, bool)
    ind = compute_indicators(robot, trial(robot, q, np.zeros((N, robot.model.nv)), left, right), contact_left,
                             contact_right, IndicatorConfig(leg_length=0.86, smoothing_lam=1e-3))
    assert np.all(ind.phase == Phase.SS_L) and np.all(ind.stance == 0)
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, q[0])
    sole = data.oMf[robot.left_sole]
    local = sole.actInv(ind.cop[0])
    np.testing.assert_allclose(local[:2], [pin.centerOfMass(robot.model, data, q[0])[0] + 0.01 - sole.translation[0], -0.01], atol=1e-12)
    corners = np.array([sole.act(np.array([x, y, 0.0]))[:2] for x, y in robot.left_polygon])
    np.testing.assert_allclose(ind.d_bp, signed_distance_hull(ind.cop[0, :2], corners), atol=1e-12)
    np.testing.assert_allclose(ind.foot_angular_velocity, 0.0, atol=1e-15)


def test_moving_robot_matches_pinocchio_quantities(robot):
    rng = np.random.default_rng(7)
    q0 = standing_q(robot)
    q = np.tile(q0, (N, 1))
    q[:, 7:] += rng.normal(0, 0.05, (N, robot.model.nq - 7))
    v = rng.normal(0, 0.3, (N, robot.model.nv))
    _, _, (left, right) = static_wrenches(robot, q0, 0.5)
    contact_left = np.array([True] * 6 + [True] * 6)
    contact_right = np.array([False] * 6 + [True] * 6)
    config = IndicatorConfig(leg_length=0.86, norm_mass=77.5, cp_variant="V1", smoothing_lam=1e-3)
    ind = compute_indicators(robot, trial(robot, q, v, left, right), contact_left, contact_right, config)
    assert ind.phase.tolist() == [Phase.SS_L] * 6 + [Phase.DS_FL] * 6
    model, data = robot.model, robot.create_data()
    for i in (0, 9):
        hg = pin.computeCentroidalMomentum(model, data, q[i], v[i])
        np.testing.assert_allclose(ind.am[i], hg.angular / (77.5 * 0.86**2), atol=1e-12)
        np.testing.assert_allclose(ind.vcom[i], data.vcom[0], atol=1e-12)
        pin.forwardKinematics(model, data, q[i], v[i])
        pin.updateFramePlacements(model, data)
        omega = pin.getFrameVelocity(model, data, robot.left_sole, pin.LOCAL_WORLD_ALIGNED).angular
        np.testing.assert_allclose(ind.foot_angular_velocity[i], omega, atol=1e-12)
        soles = [data.oMf[f].translation.copy() for f in robot.sole_frames]
        r_s = soles[0] if i < 6 else 0.5 * (soles[0] + soles[1])
        pin.ccrba(model, data, q[i], v[i])
        ref = foot_placement_estimator(robot.mass, data.com[0], data.vcom[0], data.Ig.inertia, data.hg.angular, r_s,
                                       gravity=model.gravity.linear, omega_small=1e-6, solver="brentq")
        np.testing.assert_allclose(ind.fpe[i], ref.r_f[0], atol=1e-12)
        h = data.com[0][2] - r_s[2]
        expected_cp = np.r_[data.com[0][:2] + data.vcom[0][:2] * np.sqrt(h / 9.81), r_s[2]]
        np.testing.assert_allclose(ind.cp[i], expected_cp, atol=1e-12)


def test_bad_input_is_named(robot):
    q = np.tile(standing_q(robot), (N, 1))
    _, _, (left, right) = static_wrenches(robot, q[0], 0.5)
    ones = np.ones(N, bool)
    config = IndicatorConfig(leg_length=0.86)
    with pytest.raises(ValueError, match="synthetic: no velocities"):
        compute_indicators(robot, trial(robot, q, None, left, right), ones, ones, config)
    with pytest.raises(ValueError, match="contact masks must have shape"):
        compute_indicators(robot, trial(robot, q, np.zeros((N, robot.model.nv)), left, right), ones[:3], ones, config)
    with pytest.raises(ValueError, match="capture-point variant 'V9'"):
        compute_indicators(robot, trial(robot, q, np.zeros((N, robot.model.nv)), left, right), ones, ones,
                           IndicatorConfig(leg_length=0.86, cp_variant="V9", smoothing_lam=1e-3))
    with pytest.raises(ValueError, match="d/dt d_BF method 'fd'"):
        compute_indicators(robot, trial(robot, q, np.zeros((N, robot.model.nv)), left, right), ones, ones,
                           IndicatorConfig(leg_length=0.86, dd_bf_method="fd"))


def test_reference_spline_method_still_selectable(robot):
    """dd_bf_method='spline' is I3SA's per-phase smoothing spline: defined on every sample of a ≥ 5-sample phase."""
    q = np.tile(standing_q(robot), (N, 1))
    _, _, (left, right) = static_wrenches(robot, q[0], 0.6)
    ind = compute_indicators(robot, trial(robot, q, np.zeros((N, robot.model.nv)), left, right), np.ones(N, bool),
                             np.ones(N, bool), IndicatorConfig(leg_length=0.86, dd_bf_method="spline", smoothing_lam=1e-3))
    np.testing.assert_allclose(ind.dd_bf, 0.0, atol=1e-9)
