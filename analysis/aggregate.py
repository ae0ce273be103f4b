"""Per-cycle curves and Table II figures of a trial, and their aggregation per level (indicators.md §11).

Curves: each indicator normalised to 101 points per cycle. Per level the pointwise mean, SD (ddof 1) and a
95 % band are taken over all cycles of all successful trials. [DECISION] the band is the t-distribution
confidence interval of the mean, μ ± t(0.975, n−1)·σ/√n: with the handful of cycles per level (n ≈ 10–30) the
normal approximation would be too narrow (1.42× at n = 5), and a μ ± σ band would answer another question
(spread, not where the mean lies). Table II figures per cycle are extrema over the raw samples (not the 101
resampled ones, which can miss a peak) of the right swing plus the double support after it ([TO_R, TO_L));
"max d/dt d_BF" is the signed maximum (how fast the FPE moves inward at most), the AM ones are max |·|.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, SupportsFloat

import numpy as np
from scipy.special import stdtrit

from analysis.band import Band
from analysis.cycles import SAMPLES, Cycle
from analysis.names import TABLE2_KEYS

if TYPE_CHECKING:
    from analysis.indicators import Indicators


def indicator_series(ind: Indicators) -> dict[str, np.ndarray]:
    """The per-sample scalar series of an `Indicators` under the curve names."""
    return {
        "d_bp": ind.d_bp, "d_bc": ind.d_bc, "d_bf": ind.d_bf, "dd_bf": ind.dd_bf,
        "am_x": ind.am[:, 0], "am_y": ind.am[:, 1], "am_z": ind.am[:, 2],
        "fpe_projection_error": ind.fpe_projection_error,
        "foot_omega_x": ind.foot_angular_velocity[:, 0], "foot_omega_y": ind.foot_angular_velocity[:, 1],
        "orbital_energy_x": ind.orbital_energy[:, 0], "orbital_energy_y": ind.orbital_energy[:, 1],
    }


def _nan_extreme(values: np.ndarray, fn: Callable[[np.ndarray], SupportsFloat]) -> float:
    finite = values[np.isfinite(values)]
    return float(fn(finite)) if finite.size else float("nan")


def table2_row(series: dict[str, np.ndarray], cycle: Cycle) -> dict[str, float]:
    """The seven Table II figures of one cycle (SI units), over its [TO_R, TO_L) raw samples."""
    return table2_figures(series, cycle.table2_window)


def table2_figures(series: dict[str, np.ndarray], w: slice) -> dict[str, float]:
    """The seven Table II figures (SI units) over the raw samples `w` (a cycle's window, or a fall's part of it)."""
    return {
        "min_d_bp": _nan_extreme(series["d_bp"][w], np.min),
        "min_d_bc": _nan_extreme(series["d_bc"][w], np.min),
        "min_d_bf": _nan_extreme(series["d_bf"][w], np.min),
        "max_dd_bf": _nan_extreme(series["dd_bf"][w], np.max),
        "max_abs_am_x": _nan_extreme(np.abs(series["am_x"][w]), np.max),
        "max_abs_am_y": _nan_extreme(np.abs(series["am_y"][w]), np.max),
        "max_abs_am_z": _nan_extreme(np.abs(series["am_z"][w]), np.max),
    }


def band(curves: np.ndarray, level: float = 0.95) -> Band:
    """(n_cycles, 101) curves -> `Band`; NaN samples are left out pointwise; fewer than 2 cycles give NaN SD/band."""
    curves = np.asarray(curves, dtype=float).reshape(-1, SAMPLES)
    n = np.sum(np.isfinite(curves), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        total = np.nansum(curves, axis=0)
        mean = np.where(n > 0, total / np.maximum(n, 1), np.nan)
        dev = np.where(np.isfinite(curves), curves - mean, 0.0)
        sd = np.where(n > 1, np.sqrt(np.sum(dev**2, axis=0) / np.maximum(n - 1, 1)), np.nan)
        tq = np.where(n > 1, stdtrit(np.maximum(n - 1, 1), 0.5 + level / 2), np.nan)
        half = tq * sd / np.sqrt(np.maximum(n, 1))
    return Band(mean, mean - half, mean + half, sd, n)


def summarise_table2(rows: list[dict[str, float]]) -> dict[str, dict[str, float]]:
    """Mean and SD (ddof 1) over cycles of each Table II figure: {key: {'mean', 'sd', 'n'}}."""
    out = {}
    for key in TABLE2_KEYS:
        values = np.array([r[key] for r in rows], dtype=float)
        values = values[np.isfinite(values)]
        out[key] = {
            "mean": float(values.mean()) if values.size else float("nan"),
            "sd": float(values.std(ddof=1)) if values.size > 1 else float("nan"),
            "n": int(values.size),
        }
    return out
