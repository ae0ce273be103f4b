"""Test helper: plausible per-level analysis results (curves with bands, DS windows, a fall) for reports."""

from __future__ import annotations

import numpy as np

from conductor.results.session_analysis import Band, FallCurve, LevelAnalysis

CURVE_NAMES = ("d_bp", "d_bc", "d_bf", "dd_bf", "am_x", "am_y", "am_z", "fpe_projection_error",
               "foot_omega_x", "foot_omega_y", "orbital_energy_x", "orbital_energy_y")
S = np.linspace(0.0, 1.0, 101)
DS = ((0.40, 0.51), (0.90, 1.0))


def curve(name: str, k: int) -> np.ndarray:
    """A smooth cycle-shaped curve whose amplitude grows with the level index k."""
    amp = 1.0 + 0.3 * k
    base = {"d_bp": 0.03, "d_bc": -0.02, "d_bf": -0.02, "dd_bf": 0.02, "am_x": 0.01, "am_y": 0.02, "am_z": 0.005,
            "fpe_projection_error": 0.0005, "foot_omega_x": 0.05, "foot_omega_y": 0.08,
            "orbital_energy_x": -0.05, "orbital_energy_y": 0.02}[name]
    return base * amp * np.cos(2 * np.pi * S * 2) + (0.01 if name.startswith("d_b") else 0.0)


def fall_curves(k: int, tip: float, dive: float = 0.0) -> dict[str, tuple[float, ...]]:
    """A fall's curves on the s grid, NaN after `tip`; `dive` (in curve amplitudes) pulls each down to the tip."""
    keep = S <= tip + 1e-9
    out = {}
    for n in CURVE_NAMES:
        c = curve(n, k + 2) - 0.04 * S * (n.startswith("d_b")) - dive * np.abs(curve(n, 0)).max() * (S / tip) ** 3
        out[n] = tuple(np.where(keep, c, np.nan))
    return out


def level(k: int, leg_length: float, *, fall: bool = False, trial_id: int = 99, cycles: int = 12,
          tip: float = 0.62, dive: float = 0.0) -> LevelAnalysis:
    """Level k (ratio 0.20 + 0.05 k) with bands from `curve`; with `fall`, a fall trial tipping at s = `tip`."""
    ratio = round(0.2 + 0.05 * k, 9)
    curves = {}
    for name in CURVE_NAMES:
        c = curve(name, k)
        half = 0.15 * np.abs(c).max()
        curves[name] = Band(tuple(c), tuple(c - half), tuple(c + half))
    table2 = {"min_d_bp": (0.0169 + 0.001 * k, 0.002), "min_d_bc": (-0.0593 - 0.03 * k, 0.01),
              "min_d_bf": (-0.0606 - 0.03 * k, 0.01), "max_dd_bf": (0.0401, 0.005),
              "max_abs_am_x": (0.035, 0.004), "max_abs_am_y": (0.046, 0.004), "max_abs_am_z": (0.010, 0.001)}
    fall_curve = None
    if fall:
        fall_curve = FallCurve(trial_id, tip, tuple(S), fall_curves(k, tip, dive))
    return LevelAnalysis(ratio, ratio * leg_length, cycles, table2, curves, DS, fall_curve)
