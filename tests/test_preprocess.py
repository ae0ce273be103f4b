"""Preprocessing: base reconstruction from IMU + stance kinematics, spline rates, inverse dynamics."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from analysis.preprocess import PreprocessError, default_lambda, inverse_dynamics, preprocess, rates
from analysis.trial_data import Imu, TrialData, Wrench
from testkit import synthetic_trial as st


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    return st.load_biped(tmp_path_factory.mktemp("biped"))


def stepping_trial(robot):
    """Two steps with the base upright (identity IMU): in single support the stance leg inclines from -θ to +θ
    (hip/ankle pitch), the swing leg from +θ to -θ with a lift; pitch sums stay 0, so trunk and soles stay level,
    and both legs have the same height at touch-down (2 L cos 0.2 cos θ), so the motion is consistent."""
    t = np.arange(0, 4.0, 0.01)
    left = ~((t >= 2.0) & (t < 2.6))
    right = ~((t >= 1.0) & (t < 1.6))
    q = np.zeros((t.size, 19))
    q[:, 3:7] = np.nan
    leg = {"left": slice(7, 13), "right": slice(13, 19)}
    for side in leg:
        q[:, leg[side]] = [0, 0, -0.2, 0.4, -0.2, 0]
    theta = -0.15  # negative pitch inclines the legs so that the walk goes along +x
    lean = {"left": np.interp(t, [1.0, 1.6, 2.0, 2.6], [0, theta, theta, -theta]),
            "right": np.interp(t, [1.0, 1.6, 2.0, 2.6], [0, -theta, -theta, theta])}
    for side in leg:
        q[:, leg[side].start + 2] -= lean[side]
        q[:, leg[side].start + 4] += lean[side]
    for a, swing in ((1.0, "right"), (2.0, "left")):
        m = (t >= a) & (t < a + 0.6)
        lift = 0.3 * np.sin(np.pi * (t[m] - a) / 0.6)
        q[m, leg[swing].start + 2] += -lift
        q[m, leg[swing].start + 3] += 2 * lift
        q[m, leg[swing].start + 4] += -lift
    q[:, :3] = np.nan
    n = t.size
    zero = np.zeros((n, 3))
    imu = Imu(np.tile([0, 0, 0, 1.0], (n, 1)), zero, np.tile([0, 0, 9.81], (n, 1)))
    trial = TrialData("synthetic", t, robot.joint_names, q, None, None, None, Wrench(zero, zero), Wrench(zero, zero),
                      imu=imu, has_base_pose=False)
    return trial, left, right


def test_reconstructed_base_keeps_stance_soles_fixed(robot):
    trial, left, right = stepping_trial(robot)
    out = preprocess(robot, trial, left, right, torques=False)
    data = robot.create_data()
    soles = np.empty((2, trial.n, 3))
    for k in range(trial.n):
        pin.framesForwardKinematics(robot.model, data, out.q[k])
        soles[0, k] = data.oMf[robot.left_sole].translation
        soles[1, k] = data.oMf[robot.right_sole].translation
    for j, mask in enumerate((left, right)):
        edges = np.flatnonzero(np.diff(mask.astype(int))) + 1
        for a, b in zip(np.concatenate([[0], edges]), np.concatenate([edges, [trial.n]]), strict=True):
            if mask[a]:
                np.testing.assert_allclose(soles[j, a:b], np.tile(soles[j, a], (b - a, 1)), atol=1e-9)
                assert abs(soles[j, a, 2]) < 1e-9
    assert out.q[-1, 0] - out.q[0, 0] > 0.05  # the leaning moved the base forward
    np.testing.assert_allclose(out.q[:, 3:7], np.tile([0, 0, 0, 1.0], (trial.n, 1)), atol=1e-12)
    assert np.all(np.isfinite(out.v))


def test_no_base_and_no_imu_is_refused(robot):
    trial, left, right = stepping_trial(robot)
    with pytest.raises(PreprocessError, match="no IMU"):
        preprocess(robot, dataclasses.replace(trial, imu=None), left, right)


def test_spline_rates_match_analytic_body_velocities():
    t = np.arange(0, 3.0, 0.005)
    yaw = 0.4 * np.sin(t)
    q = np.column_stack([0.3 * t, 0.1 * np.sin(t), 0.8 + 0 * t, 0 * t, 0 * t, np.sin(yaw / 2), np.cos(yaw / 2),
                         np.sin(2 * t)])
    v, a = rates(t, q, None, default_lambda(t))
    inner = slice(40, -40)
    c, s = np.cos(yaw), np.sin(yaw)
    dp = np.column_stack([0.3 + 0 * t, 0.1 * np.cos(t)])
    body = np.column_stack([c * dp[:, 0] + s * dp[:, 1], -s * dp[:, 0] + c * dp[:, 1]])
    np.testing.assert_allclose(v[inner, :2], body[inner], atol=2e-3)
    np.testing.assert_allclose(v[inner, 5], 0.4 * np.cos(t)[inner], atol=2e-3)
    np.testing.assert_allclose(v[inner, 6], 2 * np.cos(2 * t)[inner], atol=5e-3)
    np.testing.assert_allclose(a[inner, 6], -4 * np.sin(2 * t)[inner], atol=5e-2)


def test_inverse_dynamics_of_a_static_robot_carries_its_weight(robot):
    q = np.zeros((3, robot.model.nq))
    q[:, 6] = 1.0
    q[:, 2] = 0.8
    tau = inverse_dynamics(robot, q, np.zeros((3, robot.model.nv)), np.zeros((3, robot.model.nv)))
    np.testing.assert_allclose(tau[:, 2], robot.mass * 9.81, rtol=1e-9)
    np.testing.assert_allclose(tau[:, :2], 0, atol=1e-9)


def test_recorded_values_are_kept(robot):
    trial, left, right = stepping_trial(robot)
    filled = preprocess(robot, trial, left, right, torques=True)
    again = preprocess(robot, filled, left, right, torques=True)
    np.testing.assert_array_equal(again.q, filled.q)
    np.testing.assert_array_equal(again.tau, filled.tau)


def test_imu_mounted_upside_down(tmp_path):
    """REEM-C's imu_link is rotated 180° about x on base_link: the base orientation and gyro must be un-rotated."""
    robot = st.load_biped(tmp_path)
    base = robot.model.getFrameId("base_link")
    mount = pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0)
    robot.model.addFrame(pin.Frame("imu_link", robot.model.frames[base].parentJoint, base,
                                   pin.SE3(mount, np.zeros(3)), pin.FrameType.OP_FRAME))
    from analysis.preprocess import imu_mounting

    r_bi = imu_mounting(robot, "imu_link", "base_link")
    np.testing.assert_allclose(r_bi, mount, atol=1e-12)
    trial, left, right = stepping_trial(robot)
    yaw = 0.3 * trial.t
    r_wb = Rotation.from_euler("z", yaw[:, None])
    imu_quat = (r_wb * Rotation.from_matrix(mount)).as_quat()
    gyro = np.tile(mount.T @ [0.0, 0.0, 0.3], (trial.n, 1))
    trial = dataclasses.replace(trial, imu=Imu(imu_quat, gyro, trial.imu.linear_acceleration))
    out = preprocess(robot, trial, left, right, torques=False, imu_mounting=r_bi)
    angle = (Rotation.from_quat(out.q[:, 3:7]) * r_wb.inv()).magnitude()
    assert np.max(angle) < 1e-9
    np.testing.assert_allclose(out.v[:, 3:6], np.tile([0, 0, 0.3], (trial.n, 1)), atol=1e-12)
