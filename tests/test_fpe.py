"""3D foot placement estimator (indicators.md §6): RBDL/fpe3d regression case, Pinocchio twin, point-mass table,
rigid-body cubic, small-velocity limit, invariance, projection error, solvers."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from analysis.fpe import foot_placement_estimator, residual

G = 9.81
OMEGA_S = np.sqrt(np.finfo(float).eps)
C = np.array([0.60039, 0.21677, 0.59576])
CD = np.array([0.30208, 0.02088, 0.02757])
HC = np.array([-0.02005, 6.26806, -0.08467])
JC = np.array([[5.16541, 0.05842, 0.44505], [0.05842, 6.11022, -0.18486], [0.44505, -0.18486, 2.09909]])


def fpe(mass, com, vcom, inertia, h, support=(0.0, 0.0, 0.0), solver="bracketed", omega_small=OMEGA_S):
    return foot_placement_estimator(mass, np.atleast_2d(com), np.atleast_2d(vcom), np.reshape(inertia, (-1, 3, 3)),
                                    np.atleast_2d(h), support, omega_small=omega_small, solver=solver)


@pytest.mark.parametrize("solver", ["bracketed", "brentq"])
def test_regression_case(solver):
    r = fpe(100.0, C, CD, JC, HC, solver=solver)
    np.testing.assert_allclose(r.h_p[0], [-1.26399688, 24.26477808, -0.08467], atol=5e-9)
    np.testing.assert_allclose(r.n[0], [-0.052021304, 0.998645975, 0.0], atol=5e-10)
    np.testing.assert_allclose(r.u[0], [0.998645975, 0.052021304, 0.0], atol=5e-10)
    assert r.inertia[0] == pytest.approx(6.101593200827201, abs=1e-12)
    assert r.v_u[0] == pytest.approx(0.3027571810381615, abs=1e-14)
    assert r.h[0] == pytest.approx(0.59576, abs=1e-15)
    assert r.phi[0] == pytest.approx(0.1551340426396078, abs=1e-9)
    np.testing.assert_allclose(r.r_f[0], [0.6934351408607322, 0.2216168923704711, 0.0], atol=1e-9)
    assert r.projection_error[0] == pytest.approx(3.484674002384912e-3, abs=1e-12)
    assert r.energy[0] == pytest.approx(591.5445196560693, abs=1e-7)
    assert abs(residual(r.phi[0], r.inertia[0], r.omega[0], 100.0, r.h[0], r.v_u[0], r.v_k[0], G)) < 1e-10


def test_rbdl_pattern_search_reproduces_i3sa_within_its_resolution():
    r = fpe(100.0, C, CD, JC, HC, solver="pattern15")
    assert r.phi[0] == pytest.approx(0.155123807, abs=1e-9)
    assert abs(r.phi[0] - 0.1551340426396078) < np.pi / 4 * 2**-15


def test_regression_case_through_pinocchio_single_body():
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(joint, pin.Inertia(100.0, np.zeros(3), JC), pin.SE3.Identity())
    data = model.createData()
    q = np.concatenate([C, [0.0, 0.0, 0.0, 1.0]])
    v = np.concatenate([CD, np.linalg.solve(JC, HC)])
    pin.ccrba(model, data, q, v)
    r = fpe(data.Ig.mass, data.com[0], data.hg.linear / data.Ig.mass, data.Ig.inertia, data.hg.angular)
    assert r.phi[0] == pytest.approx(0.1551340426396078, abs=1e-9)
    np.testing.assert_allclose(r.r_f[0], [0.6934351408607322, 0.2216168923704711, 0.0], atol=1e-9)


def test_at_rest():
    r = fpe(70.0, [0.1, -0.2, 0.8], np.zeros(3), np.diag([5.0, 6.0, 2.0]), np.zeros(3))
    assert r.phi[0] == 0.0 and r.projection_error[0] == 0.0
    np.testing.assert_allclose(r.r_f[0], [0.1, -0.2, 0.0])


POINT_MASS = [(0.01, 0.002855673), (0.10, 0.028543243), (0.50, 0.141154267), (1.00, 0.273987604), (2.00, 0.504606147)]


@pytest.mark.parametrize(("v", "s_expected"), POINT_MASS)
def test_point_mass_table_and_cardano(v, s_expected):
    h = 0.8
    r = fpe(100.0, [0.0, 0.0, h], [v, 0.0, 0.0], np.eye(3) * 1e-12, np.zeros(3), omega_small=1e-9)
    s = r.r_f[0, 0]
    p, q = 2 * G * h / v**2, -2 * G * h / v**2
    root = np.sqrt(q**2 / 4 + p**3 / 27)
    c = np.cbrt(-q / 2 + root) + np.cbrt(-q / 2 - root)
    assert s == pytest.approx(h * np.sqrt(1 - c**2) / c, rel=1e-8)
    assert s == pytest.approx(s_expected, abs=5e-9)
    assert r.r_f[0, 1] == pytest.approx(0.0, abs=1e-15)


def test_rigid_body_cubic():
    m, j, h, v = 77.5, 8.0, 0.8, 0.05
    r = fpe(m, [0.0, 0.0, h], [v, 0.0, 0.0], np.eye(3) * j, np.zeros(3))
    a = m * h * v
    roots = np.roots([a**2 + 2 * m * G * h * j, -2 * m * G * h * j, 2 * m**2 * G * h**3, -2 * m**2 * G * h**3])
    c = max(x.real for x in roots if abs(x.imag) < 1e-12 and 0 < x.real <= 1)
    assert r.r_f[0, 0] == pytest.approx(h * np.sqrt(1 - c**2) / c, rel=1e-9)
    assert r.r_f[0, 0] == pytest.approx(0.013248713, abs=5e-10)
    linear = h * (m * h * v) / np.sqrt(m * G * h * (j + m * h**2))
    assert linear == pytest.approx(0.013249823, abs=5e-10)


def test_small_velocity_limit_with_rotation():
    m, j, h, v, w = 60.0, 5.0, 0.9, 1e-4, 2e-4
    r = fpe(m, [0.0, 0.0, h], [v, 0.0, 0.0], np.eye(3) * j, [0.0, j * w, 0.0], omega_small=1e-9)
    linear = h * (j * w + m * h * v) / np.sqrt(m * G * h * (j + m * h**2))
    assert r.r_f[0, 0] == pytest.approx(linear, rel=1e-3)


def test_invariance_under_vertical_rotation_and_horizontal_translation():
    rot = Rotation.from_euler("z", 1.1).as_matrix()
    shift = np.array([0.4, -1.3, 0.0])
    base = fpe(100.0, C, CD, JC, HC)
    moved = fpe(100.0, rot @ C + shift, rot @ CD, rot @ JC @ rot.T, rot @ HC, support=shift)
    np.testing.assert_allclose(moved.r_f[0] - moved.ground_point[0], rot @ (base.r_f[0] - base.ground_point[0]), atol=1e-12)
    np.testing.assert_allclose(moved.r_f[0], rot @ base.r_f[0] + shift, atol=1e-12)
    assert moved.phi[0] == pytest.approx(base.phi[0], abs=1e-13)


def test_projection_error_of_a_vertical_spin():
    m, h, v, hz = 50.0, 0.7, 0.4, 3.0
    r = fpe(m, [0.0, 0.0, h], [v, 0.0, 0.0], np.diag([4.0, 4.0, 2.0]), [0.0, 0.0, hz])
    np.testing.assert_allclose(r.h_p[0], [0.0, m * h * v, hz], atol=1e-13)
    assert r.projection_error[0] == pytest.approx(hz / np.hypot(m * h * v, hz), rel=1e-12)
    np.testing.assert_allclose(r.u[0], [1.0, 0.0, 0.0], atol=1e-15)


def test_vectorised_solver_equals_brentq_on_random_states():
    rng = np.random.default_rng(5)
    n = 200
    com = np.column_stack([rng.normal(0, 0.1, n), rng.normal(0, 0.1, n), rng.uniform(0.5, 1.0, n)])
    vcom = rng.normal(0, 0.5, (n, 3))
    a = rng.normal(size=(n, 3, 3))
    inertia = a @ np.transpose(a, (0, 2, 1)) + np.eye(3)
    h = rng.normal(0, 2.0, (n, 3))
    fast = foot_placement_estimator(70.0, com, vcom, inertia, h, np.zeros(3), solver="bracketed")
    slow = foot_placement_estimator(70.0, com, vcom, inertia, h, np.zeros(3), solver="brentq")
    np.testing.assert_allclose(fast.phi, slow.phi, atol=1e-12)
    assert np.all((fast.phi >= 0) & (fast.phi < np.pi / 2))


def test_unknown_solver():
    with pytest.raises(ValueError, match="unknown FPE solver 'newton'"):
        fpe(1.0, C, CD, JC, HC, solver="newton")
