"""Derivatives of sampled signals: cubic smoothing splines (indicators.md §10) and per-phase local-quadratic slopes.

scipy `make_smoothing_spline` minimises Σ (y − f)² + λ ∫ f''²; λ = None picks it by GCV. λ depends on the time
unit, so times are always seconds; csaps' smooth p corresponds to λ = (1 − p)/p. With a fixed λ the fit is
Reinsch's banded solve (Green & Silverman 1994, §2.3.3), O(n) and vectorised over columns — the same spline as
`make_smoothing_spline` (tested to 1e-9) without its per-sample Python loop; λ = None (GCV) uses scipy.

[DECISION] d/dt d_BF (`phase_slope`). d_BF jumps at every TD/TO, so each contiguous run of one support phase is
differentiated on its own, and a derivative is reported only where the estimator is supported by that run alone:
the slope of a least-squares quadratic (Savitzky–Golay, on the real sample times) over the window t ± w, at
the samples whose whole window lies inside the run (the run covering its samples ± half a sample interval);
elsewhere, and in runs shorter than 2w, NaN. w is set in seconds from a cut-off frequency: the continuous
window's derivative gain is 3(sin x − x cos x)/x³ with x = 2πfw, −3 dB at x = 1.8148, so w = 0.2888 / f_c;
f_c = 6 Hz (w = 48 ms), the project's gait-kinematics cut-off (`analysis.preprocess`): it keeps the real ~3 Hz
sway of d_BF in swing, and its 96 ms window fits in a double support (below ~2.4 Hz it no longer does; the
figure grows with f_c, docs/reemc-table2.md §3). Everything is in seconds, so 50 Hz and 1 kHz recordings of one
motion give the same derivative (within a few % below the cut-off). Why not the spline: I3SA's
csaps p = 0.99 at 50 Hz is a 1.3 Hz low-pass whose boundary zone (±0.4 s) is longer than a double support
(0.04–0.30 s on REEM-C), so per phase it returns close to the least-squares line of the run (its end
derivatives set by the natural end conditions), not a rate; `piecewise_derivative` keeps it to reproduce I3SA.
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
    if y.ndim == 1 or lam is not None:
        derivative: np.ndarray = make_smoothing_spline(t, y, lam=lam, axis=0)(t, nu=order)
        return derivative
    # GCV picks λ per column: one fit over all columns (axis=0) would share a single λ.
    return np.column_stack([make_smoothing_spline(t, y[:, i], lam=lam)(t, nu=order) for i in range(y.shape[1])])


def runs(labels: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index ranges of the contiguous runs of equal labels."""
    labels = np.asarray(labels)
    if labels.size == 0:
        return []
    edges = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [labels.size]])
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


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


CUTOFF_X = 1.8148229770012287  # x with 3(sin x − x cos x)/x³ = 1/√2: −3 dB of the windowed-slope gain
DD_BF_CUTOFF = 6.0  # Hz
MIN_WINDOW_SAMPLES = 5


def halfwidth_for_cutoff(cutoff: float) -> float:
    """Half-width w (s) of the local-quadratic slope window whose derivative gain is −3 dB at `cutoff` Hz."""
    if not cutoff > 0:
        raise ValueError(f"derivative cut-off must be positive, got {cutoff} Hz")
    return CUTOFF_X / (2 * np.pi * cutoff)


def _window_slopes(t: np.ndarray, y: np.ndarray, centres: np.ndarray, first: np.ndarray, stop: np.ndarray,
                   halfwidth: float) -> np.ndarray:
    """Least-squares quadratic slope at t[centres] over the samples within ± halfwidth and within [first, stop)
    of each centre's run (NaN if any of them is NaN)."""
    tc = t[centres]
    lo = np.maximum(np.searchsorted(t, tc - halfwidth * (1 + 1e-9), side="left"), first)
    hi = np.minimum(np.searchsorted(t, tc + halfwidth * (1 + 1e-9), side="right"), stop)
    moments = np.zeros((5, centres.size))
    rhs = np.zeros((3, centres.size))
    bad = np.zeros(centres.size, dtype=bool)
    for k in range(int((hi - lo).max())):
        j = lo + k
        used = j < hi
        jj = np.where(used, j, centres)
        u = np.where(used, (t[jj] - tc) / halfwidth, 0.0)
        yj = y[jj]
        bad |= used & ~np.isfinite(yj)
        yj = np.where(used & np.isfinite(yj), yj, 0.0)
        power = used.astype(float)
        for m in range(5):
            moments[m] += power
            if m < 3:
                rhs[m] += power * yj
            power = power * u
    normal = np.stack([moments[i:i + 3] for i in range(3)]).transpose(2, 0, 1)
    coef = np.linalg.solve(normal, rhs.T[..., None])[..., 0]
    slope = coef[:, 1] / halfwidth
    slope[bad | (moments[0] < MIN_WINDOW_SAMPLES)] = np.nan
    return slope


def phase_slope(t: np.ndarray, y: np.ndarray, labels: np.ndarray, halfwidth: float) -> np.ndarray:
    """(n,) dy/dt per contiguous run of `labels`, only where the ± halfwidth window fits in the run (module doc)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.shape != y.shape or t.ndim != 1 or t.shape != np.shape(labels):
        raise ValueError(f"t, y and labels must be 1-D of equal length, got {t.shape}, {y.shape}, {np.shape(labels)}")
    out = np.full(y.shape, np.nan)
    if t.size < 2:
        return out
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        raise ValueError("sample times must increase")
    if 2 * np.floor(halfwidth / dt + 1e-6) + 1 < MIN_WINDOW_SAMPLES:
        raise ValueError(f"a ±{1000 * halfwidth:.0f} ms slope window holds fewer than {MIN_WINDOW_SAMPLES} samples at "
                         f"{1 / dt:.0f} Hz; widen it (lower the cut-off)")
    bounds = np.array(runs(labels))
    first = np.repeat(bounds[:, 0], bounds[:, 1] - bounds[:, 0])
    stop = np.repeat(bounds[:, 1], bounds[:, 1] - bounds[:, 0])
    centres = np.flatnonzero((t - halfwidth >= t[first] - dt / 2) & (t + halfwidth <= t[stop - 1] + dt / 2))
    if centres.size:
        out[centres] = _window_slopes(t, y, centres, first[centres], stop[centres], halfwidth)
    return out
