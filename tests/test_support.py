"""Base of support and signed distance (indicators.md §4): the spec's table, DS hulls, staggered feet, scipy twin."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.support import signed_distance, signed_distance_hull

SOLE = np.array([[-0.09, -0.06], [0.12, -0.06], [0.12, 0.08], [-0.09, 0.08]])
LEFT = np.array([[-0.09, 0.04], [0.12, 0.04], [0.12, 0.18], [-0.09, 0.18]])
RIGHT = LEFT * [1.0, -1.0]


def dist(points, vertices):
    return signed_distance(np.asarray(points, float)[None], np.asarray(vertices, float)[None])[0]


def test_single_sole_table():
    np.testing.assert_allclose(dist([[0.015, 0.01], [0.22, 0.01], [0.15, 0.12]], SOLE), [0.07, -0.1, -0.05], atol=1e-15)


def test_corner_order_does_not_matter():
    shuffled = SOLE[[2, 0, 3, 1]]
    np.testing.assert_allclose(dist([[0.015, 0.01], [0.15, 0.12]], shuffled), [0.07, -0.05], atol=1e-15)


def test_double_support_aligned_feet():
    verts = np.vstack([LEFT, RIGHT])
    np.testing.assert_allclose(dist([[0.015, 0.0], [0.2, 0.0]], verts), [0.105, -0.08], atol=1e-15)


def test_double_support_staggered_feet():
    verts = np.vstack([LEFT + [0.3, 0.0], RIGHT])
    expected = abs(0.30 * 0.18 - 0.22 * 0.09) / np.hypot(0.30, 0.22)
    assert expected == pytest.approx(0.091930, abs=5e-7)
    assert dist([[0.21, 0.0]], verts)[0] == pytest.approx(expected, abs=1e-15)


def test_point_on_the_edge_is_zero_and_inside():
    assert dist([[0.12, 0.0]], SOLE)[0] == pytest.approx(0.0, abs=1e-15)


def test_matches_scipy_hull_on_random_sets():
    rng = np.random.default_rng(0)
    verts = rng.normal(size=(300, 8, 2))
    points = rng.normal(size=(300, 2, 2))
    fast = signed_distance(points, verts)
    slow = np.array([[signed_distance_hull(p, v) for p in ps] for ps, v in zip(points, verts, strict=True)])
    np.testing.assert_allclose(fast, slow, atol=1e-12)


def test_nan_samples_stay_nan():
    verts = np.stack([SOLE, SOLE])
    points = np.array([[[0.0, 0.0]], [[np.nan, 0.0]]])
    out = signed_distance(points, verts)
    assert out[0, 0] == pytest.approx(0.06) and np.isnan(out[1, 0])
