"""Live stability figures against analytic cases."""

from __future__ import annotations

import math

import pytest

from conductor.run.live_metrics import foot_cop, polygon_margin, support_margin, tilt_deg

SQUARE = [(-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)]


def test_tilt_of_rotations_about_horizontal_and_vertical_axes() -> None:
    assert tilt_deg(0, 0, 0, 1) == pytest.approx(0.0, abs=1e-6)
    a = math.radians(30)
    assert tilt_deg(math.sin(a / 2), 0, 0, math.cos(a / 2)) == pytest.approx(30.0)
    assert tilt_deg(0, math.sin(a / 2), 0, math.cos(a / 2)) == pytest.approx(30.0)
    assert tilt_deg(0, 0, math.sin(1.0), math.cos(1.0)) == pytest.approx(0.0, abs=1e-6)
    with pytest.raises(ValueError):
        tilt_deg(0, 0, 0, 0)


def test_cop_of_a_point_force_seen_by_a_sensor_above_the_sole() -> None:
    # A vertical 500 N force at (0.03, -0.02) on the sole; the sensor 0.04 m above the sole origin sees
    # torque r x F with r = (0.03, -0.02, -0.04): tx = -0.02*500 = -10, ty = -0.03*500 = -15.
    assert foot_cop((0, 0, 500), (-10, -15, 0), (0, 0, 0.04)) == pytest.approx((0.03, -0.02))
    # A horizontal force component at the sole adds torque through the lever d: r x F with F = (50, 0, 500).
    fx, fz, d = 50.0, 500.0, 0.04
    rx, ry, rz = 0.03, -0.02, -d
    torque = (ry * fz - rz * 0, rz * fx - rx * fz, rx * 0 - ry * fx)
    assert foot_cop((fx, 0, fz), torque, (0, 0, d)) == pytest.approx((0.03, -0.02))
    assert foot_cop((0, 0, 5), (0, 0, 0), (0, 0, 0.04)) is None


def test_polygon_margin_inside_outside_and_orientation() -> None:
    assert polygon_margin((0.0, 0.0), SQUARE) == pytest.approx(0.05)
    assert polygon_margin((0.09, 0.0), SQUARE) == pytest.approx(0.01)
    assert polygon_margin((0.13, 0.0), SQUARE) == pytest.approx(-0.03)
    assert polygon_margin((0.13, 0.09), SQUARE) == pytest.approx(-0.05)
    assert polygon_margin((0.0, 0.0), list(reversed(SQUARE))) == pytest.approx(0.05)


def test_support_margin_uses_the_more_loaded_foot() -> None:
    assert support_margin((400, (0.0, 0.0)), (100, (0.09, 0.0)), SQUARE, SQUARE) == pytest.approx(0.05)
    assert support_margin((100, (0.0, 0.0)), (400, (0.09, 0.0)), SQUARE, SQUARE) == pytest.approx(0.01)
    assert support_margin((0, None), (400, (0.09, 0.0)), SQUARE, SQUARE) == pytest.approx(0.01)
    assert support_margin((0, None), (0, None), SQUARE, SQUARE) is None
