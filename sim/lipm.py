"""CoM trajectories of the linear inverted pendulum that realise a ZMP reference exactly.

The discretised LIPM x - (z_c/g) x'' = p is solved as a two-point boundary-value problem (a tridiagonal
system): the CoM starts and ends where it is told to, and its ZMP equals the reference at every inner sample,
like an infinite-horizon preview controller. `com_from_state` starts from a moving CoM (a stop command) by
adding a ZMP bump near the start that absorbs the difference in divergent component of motion.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded


def solve_com(zmp: np.ndarray, dt: float, omega2: float, x_start: np.ndarray, x_end: np.ndarray) -> np.ndarray:
    """CoM (n, d) with x[0] = x_start, x[-1] = x_end and x - x''/omega2 = zmp at the inner samples."""
    zmp = np.asarray(zmp, dtype=float)
    n = zmp.shape[0]
    if n < 3:
        raise ValueError("need at least 3 samples")
    c = 1.0 / (omega2 * dt * dt)
    m = n - 2
    ab = np.zeros((3, m))
    ab[0, 1:] = -c
    ab[1, :] = 1.0 + 2.0 * c
    ab[2, :-1] = -c
    rhs = zmp[1:-1].copy()
    rhs[0] += c * np.asarray(x_start)
    rhs[-1] += c * np.asarray(x_end)
    inner = solve_banded((1, 1), ab, rhs)
    return np.vstack([np.asarray(x_start)[None], inner, np.asarray(x_end)[None]])


def zmp_of(com: np.ndarray, dt: float, omega2: float) -> np.ndarray:
    """The LIPM ZMP of a CoM trajectory at the inner samples (n - 2, d)."""
    acc = (com[2:] - 2 * com[1:-1] + com[:-2]) / (dt * dt)
    return com[1:-1] - acc / omega2


def com_from_state(zmp: np.ndarray, dt: float, omega2: float, x0: np.ndarray, v0: np.ndarray,
                   bump_time: float, bump_start: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """CoM starting at (x0, v0) and ending at rest over zmp[-1]; returns (com, the ZMP it realises).

    The reference is changed by a smooth bump lasting `bump_time` seconds from `bump_start`, sized so that
    the initial velocity matches v0.
    """
    n = zmp.shape[0]
    k = max(3, min(n - 2, int(round(bump_time / dt))))
    k0 = min(max(0, int(round(bump_start / dt))), n - 2 - k)
    s = (np.arange(n) - k0) / k
    bump = np.where((s > 0.0) & (s < 1.0), np.sin(np.pi * np.clip(s, 0, 1)) ** 2, 0.0)[:, None]
    base = solve_com(zmp, dt, omega2, x0, zmp[-1])
    unit = solve_com(bump * np.ones((1, zmp.shape[1])), dt, omega2, np.zeros_like(x0), np.zeros_like(x0))
    v_base = (base[1] - base[0]) / dt
    v_unit = (unit[1] - unit[0]) / dt
    delta = (np.asarray(v0) - v_base) / v_unit
    com = base + unit * delta
    return com, zmp + bump * delta
