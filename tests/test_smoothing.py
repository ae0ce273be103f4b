"""Derivatives (indicators.md §10): smoothing splines (GCV accuracy, piecewise fits) and the per-phase local-quadratic
slope of d/dt d_BF (exact inside phases, NaN across jumps and in short phases, independent of the sample rate)."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.smoothing import (
    DD_BF_CUTOFF,
    halfwidth_for_cutoff,
    phase_slope,
    piecewise_derivative,
    runs,
    smoothed_derivative,
)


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


W = halfwidth_for_cutoff(DD_BF_CUTOFF)
# an analytic d_BF: per phase a quadratic (value, derivative), with jumps at the boundaries (s).
PHASES = ((0.0, 0.64, 1, lambda t: (0.04 - 0.1 * t - 0.2 * t**2, -0.1 - 0.4 * t)),
          (0.64, 0.90, 3, lambda t: (0.10 + 0.05 * (t - 0.64) - 0.6 * (t - 0.64)**2, 0.05 - 1.2 * (t - 0.64))),
          (0.90, 1.70, 2, lambda t: (0.06 + 0.3 * (t - 0.9)**2, 0.6 * (t - 0.9))),
          (1.70, 1.78, 4, lambda t: (0.09 + 0.2 * t, 0.2 + 0 * t)))


def analytic_d_bf(rate: float, jitter: float = 0.0, seed: int = 0):
    """Samples of the PHASES signal at `rate` Hz (times optionally jittered): t, y, dy/dt, labels, phase boundaries."""
    t = np.arange(0.0, 1.78, 1.0 / rate)
    t = t + np.random.default_rng(seed).uniform(-jitter, jitter, t.size) / rate
    y, dy, labels = np.empty_like(t), np.empty_like(t), np.empty(t.size, int)
    for a, b, label, f in PHASES:
        m = (t >= a) & (t < b)
        y[m], dy[m] = f(t[m])
        labels[m] = label
    return t, y, dy, labels


@pytest.mark.parametrize("rate, jitter", [(50.0, 0.0), (50.0, 0.03), (500.0, 0.0), (1000.0, 0.2)])
def test_phase_slope_is_exact_inside_phases_and_nan_across_jumps(rate, jitter):
    """A local quadratic is exact on quadratics, on any sample times."""
    t, y, dy, labels = analytic_d_bf(rate, jitter)
    d = phase_slope(t, y, labels, W)
    dt = 1.0 / rate
    for a, b, label, _ in PHASES:
        m = labels == label
        ts = t[m]
        inside = (ts - W >= ts[0] - dt / 2) & (ts + W <= ts[-1] + dt / 2)
        assert np.all(np.isnan(d[m][~inside]))  # windows reaching across a jump: no derivative
        if label == 4:  # 80 ms phase, shorter than the 2w = 96 ms window: nothing inside, at any rate
            assert not inside.any()
            continue
        assert inside.sum() >= (b - a - 2 * W) * rate - 1
        np.testing.assert_allclose(d[m][inside], dy[m][inside], atol=1e-9)


def test_short_phases_are_dropped_by_duration_not_sample_count():
    """At 1 kHz a 80 ms phase has 80 samples, but no ±48 ms window fits in it; a 120 ms one has a few centres."""
    t = np.arange(0.0, 0.5, 0.001)
    labels = np.where(t < 0.08, 1, np.where(t < 0.2, 3, 2))
    d = phase_slope(t, 0.3 * t + labels, labels, W)
    assert np.all(np.isnan(d[labels == 1]))
    mid = d[labels == 3]
    assert 20 <= np.isfinite(mid).sum() <= 30
    np.testing.assert_allclose(mid[np.isfinite(mid)], 0.3, atol=1e-9)


@pytest.mark.parametrize("seed", range(3))
def test_max_slope_is_independent_of_the_sample_rate(seed):
    """The same motion sampled at 50 Hz and 500 Hz gives the same per-phase maximum within 1.5 % (reached ≤ 0.6 %;
    a window of fixed sample count or a fixed, not rate-scaled spline λ miss by 5–70 %)."""
    rng = np.random.default_rng(seed)
    amp, freq, phase0 = rng.uniform(0.005, 0.02, 3), rng.uniform(0.5, 3.0, 3), rng.uniform(0, 2 * np.pi, 3)

    def signal(rate):
        t = np.arange(0.0, 3.0, 1.0 / rate)
        labels = np.searchsorted([0.7, 0.95, 1.75, 1.95], t, side="right")
        y = (amp[:, None] * np.sin(2 * np.pi * freq[:, None] * t + phase0[:, None])).sum(0) + 0.03 * labels
        return t, y, labels

    maxima = []
    for rate in (50.0, 500.0):
        t, y, labels = signal(rate)
        d = phase_slope(t, y, labels, W)
        maxima.append([np.nanmax(d[labels == k]) for k in range(5)])
    scale = np.max(np.abs(maxima[1]))
    np.testing.assert_allclose(maxima[0], maxima[1], atol=0.015 * scale)


def test_phase_slope_gain_is_minus_3_db_at_the_cut_off():
    t = np.arange(0.0, 2.0, 0.0005)
    omega = 2 * np.pi * DD_BF_CUTOFF
    d = phase_slope(t, np.sin(omega * t), np.zeros(t.size, int), W)
    assert np.nanmax(np.abs(d)) / omega == pytest.approx(2**-0.5, abs=0.005)
    d_low = phase_slope(t, np.sin(omega / 6 * t), np.zeros(t.size, int), W)
    assert np.nanmax(np.abs(d_low)) / (omega / 6) == pytest.approx(1.0, abs=0.01)


def test_phase_slope_nan_samples_and_bad_input():
    t = np.arange(0.0, 1.0, 0.02)
    y = 2.0 * t
    y[25] = np.nan
    d = phase_slope(t, y, np.zeros(t.size, int), W)
    assert np.all(np.isnan(d[23:28])) and np.isfinite(d[[22, 28]]).all()
    np.testing.assert_allclose(d[np.isfinite(d)], 2.0, atol=1e-9)
    with pytest.raises(ValueError, match="fewer than 5 samples at 20 Hz"):
        phase_slope(np.arange(0.0, 1.0, 0.05), np.zeros(20), np.zeros(20, int), W)
    with pytest.raises(ValueError, match="equal length"):
        phase_slope(t, y[:-1], np.zeros(t.size, int), W)
    with pytest.raises(ValueError, match="cut-off must be positive"):
        halfwidth_for_cutoff(0.0)


def test_fixed_lambda_higher_orders_fit_all_columns_at_once_identically():
    from scipy.interpolate import make_smoothing_spline

    t = np.linspace(0.0, 1.0, 60)
    y = np.column_stack([np.sin(4 * t), t**3, np.exp(t)])
    ours = smoothed_derivative(t, y, lam=1e-4, order=3)
    ref = np.column_stack([make_smoothing_spline(t, y[:, i], lam=1e-4)(t, nu=3) for i in range(3)])
    np.testing.assert_array_equal(ours, ref)
