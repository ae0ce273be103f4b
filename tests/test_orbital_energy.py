"""LIPM orbital energy (indicators.md §7): conserved on the analytic LIPM, zero when captured, the CP identity."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.capture_point import capture_point_v1
from analysis.orbital_energy import orbital_energy

G, ZC = 9.81, 0.8
W0 = np.sqrt(G / ZC)


def lipm(x0, v0, t):
    x = x0 * np.cosh(W0 * t) + v0 / W0 * np.sinh(W0 * t)
    v = x0 * W0 * np.sinh(W0 * t) + v0 * np.cosh(W0 * t)
    z = np.zeros_like(t)
    return np.column_stack([x, -0.5 * x, z + ZC]), np.column_stack([v, -0.5 * v, z])


def test_energy_is_conserved_and_matches_the_spec_value():
    t = np.linspace(0.0, 1.0, 101)
    com, vcom = lipm(-0.05, 0.3, t)
    e = orbital_energy(com, vcom, np.zeros((t.size, 3)), ZC, G)
    assert np.ptp(e[:, 0]) < 1e-12
    assert e[0, 0] == pytest.approx(0.0296719, abs=5e-8)
    assert e[0, 1] == pytest.approx(0.25 * e[0, 0], rel=1e-12)


def test_captured_motion_has_zero_energy():
    t = np.linspace(0.0, 1.0, 11)
    com, vcom = lipm(-0.3 / W0, 0.3, t)
    np.testing.assert_allclose(orbital_energy(com, vcom, np.zeros((t.size, 3)), ZC, G), 0.0, atol=1e-12)


def test_identity_with_the_capture_point():
    rng = np.random.default_rng(2)
    com = np.column_stack([rng.normal(0, 0.1, 20), rng.normal(0, 0.1, 20), np.full(20, ZC)])
    vcom = np.column_stack([rng.normal(0, 0.3, 20), rng.normal(0, 0.3, 20), np.zeros(20)])
    pivot = np.column_stack([rng.normal(0, 0.05, 20), rng.normal(0, 0.05, 20), np.zeros(20)])
    e = orbital_energy(com, vcom, pivot, ZC, G)
    xi_rel = (capture_point_v1(com, vcom, pivot, G) - pivot)[:, :2]
    x = (com - pivot)[:, :2]
    np.testing.assert_allclose(e, 0.5 * W0 * xi_rel * (vcom[:, :2] - W0 * x), atol=1e-14)
