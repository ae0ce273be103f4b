"""CoP from foot wrenches (indicators.md §3): sensor offset and rotation, tilted sole, two loads, static robot."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from analysis.cop import combined_cop, foot_cop, wrench_cop

F1, C1 = np.array([12.0, -5.0, 400.0]), np.array([0.3, -0.1, 0.0])
F2, C2 = np.array([-3.0, 4.0, 250.0]), np.array([0.5, 0.15, 0.0])


def measured(force, point, sensor_pos, sensor_rot):
    """What a sensor at (sensor_pos, sensor_rot) reads for a point load `force` at `point`: (f_s, m_s) in sensor axes."""
    moment = np.cross(point - sensor_pos, force)
    return sensor_rot.T @ force, sensor_rot.T @ moment


def one(x):
    return np.asarray(x, dtype=float)[None]


def test_single_load_sensor_above_and_offset():
    p_s = C1 + np.array([0.02, -0.01, 0.08])
    f, m = measured(F1, C1, p_s, np.eye(3))
    np.testing.assert_allclose(m, np.cross(C1 - p_s, F1))
    sole_origin = np.array([0.25, -0.05, 0.0])
    cop = foot_cop(one(f), one(m), one(np.eye(3)), one(p_s), one(np.eye(3)), one(sole_origin))
    np.testing.assert_allclose(cop[0], C1, atol=1e-15)


def test_single_load_rotated_sensor():
    rot = Rotation.from_euler("zyx", [0.7, -0.2, 0.1]).as_matrix()
    p_s = C1 + np.array([0.02, -0.01, 0.08])
    f, m = measured(F1, C1, p_s, rot)
    cop = foot_cop(one(f), one(m), one(rot), one(p_s), one(np.eye(3)), one(C1 + [0.05, 0.0, 0.0]))
    np.testing.assert_allclose(cop[0], C1, atol=1e-14)


def test_tilted_sole_returns_the_load_point_on_its_plane():
    sole_rot = Rotation.from_euler("y", 0.3).as_matrix()  # toe-off roll about y
    origin = np.array([0.1, 0.0, 0.05])
    point = origin + sole_rot @ np.array([0.04, -0.02, 0.0])
    p_s = origin + sole_rot @ np.array([0.0, 0.0, 0.08])
    f, m = measured(F1, point, p_s, sole_rot)
    cop = foot_cop(one(f), one(m), one(sole_rot), one(p_s), one(sole_rot), one(origin))
    np.testing.assert_allclose(cop[0], point, atol=1e-14)


def test_two_loads_combined_equals_weighted_and_total_wrench():
    cops, fz = [], []
    for force, point, off in ((F1, C1, [0.02, -0.01, 0.08]), (F2, C2, [-0.01, 0.0, 0.08])):
        p_s = point + np.array(off)
        f, m = measured(force, point, p_s, np.eye(3))
        cops.append(foot_cop(one(f), one(m), one(np.eye(3)), one(p_s), one(np.eye(3)), one(point * [1, 1, 0])))
        fz.append([force[2]])
    combined = combined_cop(np.stack(cops), np.array(fz), np.ones((2, 1), bool))
    np.testing.assert_allclose(combined[0], (400 * C1 + 250 * C2) / 650, atol=1e-15)
    o = np.array([0.1, 0.2, 0.0])
    total_m = np.cross(C1 - o, F1) + np.cross(C2 - o, F2)
    np.testing.assert_allclose(wrench_cop(one(F1 + F2), one(total_m), one(o))[0], combined[0, :2], atol=1e-15)


def test_combined_uses_only_feet_in_contact_and_nan_without_contact():
    cops = np.array([[[0.1, 0.0, 0.0], [0.1, 0.0, 0.0]], [[np.nan, np.nan, np.nan], [0.3, 0.2, 0.0]]])
    fz = np.array([[300.0, 300.0], [0.0, 100.0]])
    out = combined_cop(cops, fz, np.array([[True, False], [False, False]]))
    np.testing.assert_allclose(out[0], [0.1, 0.0, 0.0])
    assert np.all(np.isnan(out[1]))


def test_static_robot_support_wrench_cop_is_com_projection():
    model = pin.buildSampleModelHumanoid(True)
    data = model.createData()
    q = pin.randomConfiguration(model)
    q[:3] = [0.3, -0.2, 1.1]
    tau = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))
    rot = pin.Quaternion(q[3:7]).toRotationMatrix()
    f_w = rot @ tau[:3]
    m_o = rot @ tau[3:6] + np.cross(q[:3], f_w)
    com = pin.centerOfMass(model, data, q)
    mass = sum(i.mass for i in model.inertias)
    np.testing.assert_allclose(wrench_cop(one(f_w), one(m_o), one(np.zeros(3)))[0], com[:2], atol=1e-10)
    np.testing.assert_allclose(f_w[2], mass * 9.81, rtol=1e-12)


def test_unloaded_foot_is_left_out_of_the_combined_cop():
    cops = np.array([[[0.1, 0.0, 0.0]], [[0.3, 0.2, 0.0]]])
    contact = np.ones((2, 1), bool)
    np.testing.assert_allclose(combined_cop(cops, np.array([[400.0], [-60.0]]), contact)[0], [0.1, 0.0, 0.0])
    np.testing.assert_allclose(combined_cop(cops, np.array([[400.0], [5.0]]), contact, min_force=10.0)[0], [0.1, 0.0, 0.0])
    np.testing.assert_allclose(combined_cop(cops, np.array([[100.0], [100.0]]), contact)[0], [0.2, 0.1, 0.0])
