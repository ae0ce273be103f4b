"""Cubic smoothing splines for derivatives (indicators.md §10), whole-signal or piecewise per support phase.

scipy `make_smoothing_spline` minimises Σ (y − f)² + λ ∫ f''²; λ = None picks it by GCV. λ depends on the time
unit, so times are always seconds; csaps' smooth p corresponds to λ = (1 − p)/p. [DECISION] d/dt d_BF is fitted
piecewise per contiguous run of one support phase (d_BF jumps at every TD/TO as the BoS changes); runs shorter
than `min_samples` (≥ 5, the spline's minimum) or containing NaN get NaN derivatives.
With a fixed λ the fit is Reinsch's banded solve (Green & Silverman 1994, §2.3.3), O(n) and vectorised over
columns — the same spline as `make_smoothing_spline` (tested to 1e-9) without its per-sample Python loop;
λ = None (GCV) uses scipy.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_smoothing_spline
from scipy.linalg import solveh_banded


def reinsch_fit(t: np.ndarray, y: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Natural cubic smoothing spline at the knots t: values g (n, d) and second derivatives γ (n, d)."""
    h = np.diff(t)
    n = t.size
    inv = 1.0 / h
    # Q (n × n-2): column j has 1/h_j, -(1/h_j + 1/h_{j+1}), 1/h_{j+1} at rows j, j+1, j+2.
    q0, q1, q2 = inv[:-1], -(inv[:-1] + inv[1:]), inv[1:]
    # QᵀQ: pentadiagonal; R: tridiagonal (h_j + h_{j+1})/3 on the diagonal, h_{j+1}/6 off it.
    ab = np.zeros((3, n - 2))
    ab[2] = (h[:-1] + h[1:]) / 3.0 + lam * (q0**2 + q1**2 + q2**2)
    ab[1, 1:] = h[1:-1] / 6.0 + lam * (q1[:-1] * q0[1:] + q2[:-1] * q1[1:])
    ab[0, 2:] = lam * (q2[:-2] * q0[2:])
    qty = q0[:, None] * y[:-2] + q1[:, None] * y[1:-1] + q2[:, None] * y[2:]
    gamma_in = solveh_banded(ab, qty)
    q_gamma = np.zeros_like(y)
    q_gamma[:-2] += q0[:, None] * gamma_in
    q_gamma[1:-1] += q1[:, None] * gamma_in
    q_gamma[2:] += q2[:, None] * gamma_in
    gamma = np.zeros_like(y)
    gamma[1:-1] = gamma_in
    return y - lam * q_gamma, gamma


def _knot_derivative(t: np.ndarray, g: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """First derivative at the knots of the natural cubic spline with values g and second derivatives γ."""
    h = np.diff(t)[:, None]
    slope = np.diff(g, axis=0) / h
    out = np.empty_like(g)
    out[:-1] = slope - h * (2.0 * gamma[:-1] + gamma[1:]) / 6.0
    out[-1] = slope[-1] + h[-1] * (gamma[-2] + 2.0 * gamma[-1]) / 6.0
    return out


def smoothed_derivative(t: np.ndarray, y: np.ndarray, lam: float | None = None, order: int = 1) -> np.ndarray:
    """Derivative of the given order of the cubic smoothing spline through (t, y); y (n,) or (n, d)."""
    t = np.asarray(t, dtype=float)
    if t.shape[0] < 5:
        raise ValueError(f"a smoothing spline needs at least 5 samples, got {t.shape[0]}")
    y = np.asarray(y, dtype=float)
    if lam is not None and order in (0, 1, 2):
        g, gamma = reinsch_fit(t, y.reshape(t.size, -1), float(lam))
        out = g if order == 0 else (_knot_derivative(t, g, gamma) if order == 1 else gamma)
        return out.reshape(y.shape)
    if y.ndim == 1:
        return make_smoothing_spline(t, y, lam=lam)(t, nu=order)
    return np.column_stack([make_smoothing_spline(t, y[:, i], lam=lam)(t, nu=order) for i in range(y.shape[1])])


def runs(labels: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index ranges of the contiguous runs of equal labels."""
    labels = np.asarray(labels)
    if labels.size == 0:
        return []
    edges = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [labels.size]])
    return list(zip(starts.tolist(), stops.tolist()))


def piecewise_derivative(
    t: np.ndarray, y: np.ndarray, labels: np.ndarray, lam: float | None = None, min_samples: int = 5
) -> np.ndarray:
    """(n,) first derivative of y, with one smoothing spline per contiguous run of `labels`."""
    y = np.asarray(y, dtype=float)
    out = np.full(y.shape, np.nan)
    for start, stop in runs(labels):
        seg = slice(start, stop)
        if stop - start >= max(min_samples, 5) and np.all(np.isfinite(y[seg])):
            out[seg] = smoothed_derivative(t[seg], y[seg], lam=lam)
    return out
