"""Cubic smoothing splines for derivatives (indicators.md §10), whole-signal or piecewise per support phase.

scipy `make_smoothing_spline` minimises Σ (y − f)² + λ ∫ f''²; λ = None picks it by GCV. λ depends on the time
unit, so times are always seconds; csaps' smooth p corresponds to λ = (1 − p)/p. [DECISION] d/dt d_BF is fitted
piecewise per contiguous run of one support phase (d_BF jumps at every TD/TO as the BoS changes); runs shorter
than `min_samples` (≥ 5, the spline's minimum) or containing NaN get NaN derivatives.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_smoothing_spline


def smoothed_derivative(t: np.ndarray, y: np.ndarray, lam: float | None = None, order: int = 1) -> np.ndarray:
    """Derivative of the given order of the cubic smoothing spline through (t, y); y (n,) or (n, d)."""
    t = np.asarray(t, dtype=float)
    if t.shape[0] < 5:
        raise ValueError(f"a smoothing spline needs at least 5 samples, got {t.shape[0]}")
    y = np.asarray(y, dtype=float)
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
