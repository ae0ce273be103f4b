"""LIPM orbital energy per horizontal axis (Kajita et al. 2001; indicators.md §7).

E_a = ½ ẋ_a² − (g / 2z_c) x_a², x_a = c_a − p_a: > 0 the CoM passes over the pivot, < 0 it falls back, 0 captured.
[DECISION] pivot p = the center of support r_S of §5 (stance sole centre in SS; in DS the midpoint of both sole
centres, the same point the capture point and FPE use, so E = 0 ⇔ CP on the pivot holds throughout), and z_c =
the instantaneous CoM height h above the support plane. Units m²/s² (multiply by m for joules).
"""

from __future__ import annotations

import numpy as np


def orbital_energy(com: np.ndarray, vcom: np.ndarray, pivot: np.ndarray, z_c: float | np.ndarray,
                   g: float = 9.81) -> np.ndarray:
    """(n, 2) orbital energy (x, y) of the CoM relative to `pivot` (n, 3), z_c scalar or (n,) pendulum height."""
    x = (com - pivot)[:, :2]
    z_c = np.broadcast_to(np.asarray(z_c, dtype=float), (com.shape[0],))
    energy: np.ndarray = 0.5 * vcom[:, :2] ** 2 - (g / (2.0 * z_c))[:, None] * x**2
    return energy
