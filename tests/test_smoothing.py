"""Cubic smoothing splines (indicators.md §10): GCV derivative accuracy, piecewise fits across jumps."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.smoothing import piecewise_derivative, runs, smoothed_derivative


def test_gcv_derivative_of_noisy_sine():
    """Spec: RMS derivative error about 0.017 on the interior; it ranges 0.017–0.067 over noise seeds."""
    t = np.linspace(0.0, 2.0, 201)
    errors, naive = [], []
    for seed in range(10):
        y = np.sin(3 * t) + np.random.default_rng(seed).normal(0.0, 0.01, t.size)
        d = smoothed_derivative(t, y)
        errors.append(np.sqrt(np.mean((d[10:-10] - 3 * np.cos(3 * t[10:-10])) ** 2)))
        naive.append(np.sqrt(np.mean((np.gradient(y, t)[10:-10] - 3 * np.cos(3 * t[10:-10])) ** 2)))
    assert np.median(errors) < 0.04 and max(errors) < 0.08
    assert np.median(errors) < 0.1 * np.median(naive)


def test_fixed_lambda_and_multi_column():
    t = np.linspace(0.0, 1.0, 50)
    y = np.column_stack([2 * t + 1, -t])
    np.testing.assert_allclose(smoothed_derivative(t, y, lam=1e-3), [[2.0, -1.0]] * 50, atol=1e-8)


def test_piecewise_fit_ignores_the_jumps_between_phases():
    t = np.linspace(0.0, 3.0, 301)
    labels = np.repeat([1, 3, 2], [100, 100, 101])
    y = np.where(labels == 1, 0.5 * t, np.where(labels == 3, 2.0 - t, 0.25 * t - 4.0))
    d = piecewise_derivative(t, y, labels, lam=1e-4)
    np.testing.assert_allclose(d, np.where(labels == 1, 0.5, np.where(labels == 3, -1.0, 0.25)), atol=1e-7)


def test_short_or_nan_runs_give_nan():
    t = np.arange(12) * 0.01
    labels = np.array([1] * 3 + [2] * 9)
    y = t.copy()
    y[10] = np.nan
    d = piecewise_derivative(t, y, labels)
    assert np.all(np.isnan(d))
    assert runs(labels) == [(0, 3), (3, 12)]


def test_too_few_samples():
    with pytest.raises(ValueError, match="at least 5 samples"):
        smoothed_derivative(np.arange(4.0), np.arange(4.0))


@pytest.mark.parametrize("lam", [1e-5, 1e-3, 0.0101, 1.0])
def test_banded_fit_equals_scipy_smoothing_spline(lam):
    from scipy.interpolate import make_smoothing_spline

    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.01, 0.03, 300))
    y = np.column_stack([np.sin(3 * t) + rng.normal(0, 0.01, 300), np.cos(t)])
    for order in (0, 1, 2):
        ours = smoothed_derivative(t, y, lam=lam, order=order)
        ref = np.column_stack([make_smoothing_spline(t, y[:, i], lam=lam)(t, nu=order) for i in range(2)])
        np.testing.assert_allclose(ours, ref, atol=1e-9 * max(1.0, np.abs(ref).max()))
    np.testing.assert_allclose(smoothed_derivative(t, y[:, 0], lam=lam), make_smoothing_spline(t, y[:, 0], lam=lam)(t, nu=1),
                               atol=1e-9)
