"""Capture point (indicators.md §5): LIPM exponential divergence, at rest, captured, V1 offset and the V2 variant."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.capture_point import capture_point_v1, capture_point_v2, ground_projection, support_point

G, ZC = 9.81, 0.8
W0 = np.sqrt(G / ZC)


def lipm(x0, v0, t):
    """Analytic LIPM CoM (x, 0, z_c) and velocity about a pivot at the origin."""
    x = x0 * np.cosh(W0 * t) + v0 / W0 * np.sinh(W0 * t)
    v = x0 * W0 * np.sinh(W0 * t) + v0 * np.cosh(W0 * t)
    z = np.zeros_like(t)
    return np.column_stack([x, z, z + ZC]), np.column_stack([v, z, z])


def test_constants():
    assert W0 == pytest.approx(3.50179, abs=5e-6)
    assert np.sqrt(ZC / G) == pytest.approx(0.285569, abs=5e-7)


def test_lipm_capture_point_diverges_exponentially():
    t = np.linspace(0.0, 1.0, 51)
    com, vcom = lipm(-0.05, 0.3, t)
    xi = capture_point_v1(com, vcom, np.zeros((t.size, 3)), G)
    xi0 = -0.05 + 0.3 / W0
    np.testing.assert_allclose(xi[:, 0], xi0 * np.exp(W0 * t), rtol=1e-12)
    np.testing.assert_allclose(xi[:, 1:], 0.0, atol=1e-15)


def test_captured_motion_has_capture_point_on_the_pivot():
    t = np.linspace(0.0, 2.0, 41)
    com, vcom = lipm(-0.3 / W0, 0.3, t)
    np.testing.assert_allclose(capture_point_v1(com, vcom, np.zeros((t.size, 3)), G), 0.0, atol=1e-12)


def test_at_rest_capture_point_is_com_projection():
    com = np.array([[0.1, -0.05, 0.8]])
    xi = capture_point_v1(com, np.zeros((1, 3)), np.array([[0.0, 0.0, 0.02]]), G)
    np.testing.assert_allclose(xi[0], [0.1, -0.05, 0.02])


@pytest.mark.parametrize("v", [0.01, 0.1, 0.5, 1.0, 2.0])
def test_point_mass_offset_is_v_sqrt_h_over_g(v):
    com, vcom = np.array([[0.0, 0.0, ZC]]), np.array([[v, 0.0, 0.0]])
    xi = capture_point_v1(com, vcom, np.zeros((1, 3)), G)
    assert xi[0, 0] == pytest.approx(v * 0.285568625, rel=1e-8)


def test_v2_equals_v1_along_the_velocity_and_drops_the_normal_part():
    com = np.array([[0.0, 0.0, ZC], [0.0, 0.0, ZC]])
    vcom = np.array([[0.3, 0.1, 0.05], [0.3, 0.1, 0.0]])
    u_along = np.array([[0.3, 0.1, 0.0], [0.3, 0.1, 0.0]]) / np.hypot(0.3, 0.1)
    np.testing.assert_allclose(capture_point_v2(com, vcom, np.zeros((2, 3)), u_along, G),
                               capture_point_v1(com, vcom, np.zeros((2, 3)), G), atol=1e-15)
    u_x = np.array([[1.0, 0.0, 0.0]] * 2)
    xi = capture_point_v2(com, vcom, np.zeros((2, 3)), u_x, G)
    np.testing.assert_allclose(xi[:, 0], 0.3 * np.sqrt(ZC / G))
    np.testing.assert_allclose(xi[:, 1], 0.0)


def test_ground_projection_and_support_point():
    p, h = ground_projection(np.array([[0.2, 0.1, 0.9]]), np.array([[0.0, 0.0, 0.1]]))
    np.testing.assert_allclose(p, [[0.2, 0.1, 0.1]])
    assert h[0] == pytest.approx(0.8)
    left, right = np.array([[0.0, 0.1, 0.0]] * 4), np.array([[0.2, -0.1, 0.0]] * 4)
    out = support_point(np.array([0, 1, 0, -1]), left, right, np.array([False, False, True, False]))
    np.testing.assert_allclose(out[:3], [[0.0, 0.1, 0.0], [0.2, -0.1, 0.0], [0.1, 0.0, 0.0]])
    assert np.all(np.isnan(out[3]))
