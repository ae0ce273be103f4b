"""RBDL emulated base coordinates -> Pinocchio free-flyer: checked against Pinocchio's own kinematics."""

import numpy as np
import pinocchio as pin

from analysis import base_coordinates as bc


def trajectory(t):
    """Smooth base coordinates (tx, ty, tz, rz, ry, rx), their rates and second derivatives."""
    amp = np.array([0.3, -0.2, 0.1, 0.8, 0.4, -0.5])
    freq = np.array([1.1, 0.7, 1.9, 0.5, 1.3, 0.9])
    x = amp * np.sin(freq * t[:, None])
    dx = amp * freq * np.cos(freq * t[:, None])
    ddx = -amp * freq**2 * np.sin(freq * t[:, None])
    return x, dx, ddx


def test_velocity_matches_pinocchio_difference():
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    h = 1e-6
    t = np.array([0.3, 1.7, 4.2])
    x0, dx, _ = trajectory(t)
    x1, _, _ = trajectory(t + h)
    q0, q1 = bc.base_configuration(x0), bc.base_configuration(x1)
    v = bc.base_velocity(x0, dx)
    for k in range(t.size):
        np.testing.assert_allclose(pin.difference(model, q0[k], q1[k]) / h, v[k], atol=1e-5)


def test_rotation_is_rz_ry_rx():
    x, _, _ = trajectory(np.array([0.8]))
    rz, ry, rx = x[0, 3:]
    expected = pin.rpy.rpyToMatrix(0, 0, rz) @ pin.rpy.rpyToMatrix(0, ry, 0) @ pin.rpy.rpyToMatrix(rx, 0, 0)
    quat = bc.base_configuration(x)[0, 3:]
    np.testing.assert_allclose(pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix(), expected, atol=1e-12)


def test_acceleration_gives_classical_world_acceleration():
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    model.addFrame(pin.Frame("b", joint, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    data = model.createData()
    t = np.array([0.4, 2.5])
    x, dx, ddx = trajectory(t)
    q, v, a = bc.base_configuration(x), bc.base_velocity(x, dx), bc.base_acceleration(x, dx, ddx)
    h = 1e-6
    xp, dxp, _ = trajectory(t + h)
    v_next = bc.base_velocity(xp, dxp)
    np.testing.assert_allclose((v_next - v) / h, a, atol=1e-4)
    for k in range(t.size):
        pin.forwardKinematics(model, data, q[k], v[k], a[k])
        pin.updateFramePlacements(model, data)
        acc = pin.getFrameClassicalAcceleration(model, data, 1, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(acc.linear, ddx[k, :3], atol=1e-9)


def test_generalized_force_preserves_power():
    x, dx, _ = trajectory(np.array([0.2, 1.1, 3.3]))
    rng = np.random.default_rng(1)
    tau_coords = rng.normal(size=(3, 6))
    tau_ff = bc.base_generalized_force(x, tau_coords)
    v = bc.base_velocity(x, dx)
    np.testing.assert_allclose(np.sum(tau_ff * v, axis=1), np.sum(tau_coords * dx, axis=1), atol=1e-10)


def test_quaternions_are_made_continuous():
    quat = np.array([[0, 0, 0, 1.0], [0, 0, 0, -1.0], [0, 0, 0.1, -0.99]])
    out = bc.continuous_quaternions(quat)
    assert np.all(out[:, 3] > 0)
