"""3D Foot Placement Estimator (Millard, McPhee, Kubica 2012), vectorised over samples (indicators.md §6).

The whole body is lumped into one rigid body (m, c, ċ, J_C, H_C), projected on the vertical plane normal to the
horizontal part of H_P; the leg angle φ solves f(φ) = N²/(J cos²φ + m h²) − 2 m g h cosφ (1 − cosφ) = 0.
[DECISION] solver: "bracketed" (default) scans f on a grid over [0, π/2(1 − 1e-9)], takes the first sign change
(so the spurious root φ → π/2 is excluded) and refines it by vectorised bisection to 1e-15 rad — the same root as
scipy brentq (also available, "brentq", per sample) at a fraction of the Python cost. "pattern15" is RBDL's
15-step |f|-minimising search used by I3SA (to reproduce the reference). f(0) ≤ 0 gives φ = 0. A sample with
no sign change on the grid gets NaN. Also returns the projection error ε = |k·H_P| / max(|H_P|, |H_small|).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import overload

import numpy as np
from numpy.typing import ArrayLike

PHI_MAX = 0.5 * np.pi * (1.0 - 1e-9)

Values = np.ndarray | float
"""Per-sample values (n,) or one sample's scalar: the planar FPE formulas broadcast over either."""


@dataclass(frozen=True)
class FpeResult:
    """Per-sample FPE outputs (n rows): r_f the FPE point on the ground, u/n the plane axes, and the planar state."""

    r_f: np.ndarray
    phi: np.ndarray
    ground_point: np.ndarray
    h: np.ndarray
    u: np.ndarray
    n: np.ndarray
    projection_error: np.ndarray
    leg_length: np.ndarray
    energy: np.ndarray
    omega_plus: np.ndarray
    h_p: np.ndarray
    inertia: np.ndarray
    omega: np.ndarray
    v_u: np.ndarray
    v_k: np.ndarray


@overload
def residual(phi: np.ndarray, j: Values, w: Values, m: Values, h: Values, v_u: Values, v_k: Values,
             g: float) -> np.ndarray: ...
@overload
def residual(phi: float, j: float, w: float, m: float, h: float, v_u: float, v_k: float, g: float) -> float: ...
def residual(phi: Values, j: Values, w: Values, m: Values, h: Values, v_u: Values, v_k: Values, g: float) -> Values:
    """f(φ) of §6 step 8 (J), broadcasting over arrays."""
    c, s = np.cos(phi), np.sin(phi)
    num = j * w * c * c + m * h * c * (v_u * c + v_k * s)
    return num * num / (j * c * c + m * h * h) - 2.0 * m * g * h * c * (1.0 - c)


def _omega_plus(phi: np.ndarray, j: np.ndarray, w: np.ndarray, m: np.ndarray, h: np.ndarray, v_u: np.ndarray,
                v_k: np.ndarray) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    omega: np.ndarray = (j * w * c * c + m * h * c * (v_u * c + v_k * s)) / (j * c * c + m * h * h)
    return omega


def solve_bracketed(j: np.ndarray, w: np.ndarray, m: np.ndarray, h: np.ndarray, v_u: np.ndarray, v_k: np.ndarray,
                    g: float, grid: int = 129, chunk: int = 4096) -> np.ndarray:
    """First root of f in (0, π/2): grid scan then vectorised bisection; 0 where f(0) ≤ 0, NaN if no bracket."""
    n = j.shape[0]
    phi = np.full(n, np.nan)
    nodes = np.linspace(0.0, PHI_MAX, grid)
    for s in range(0, n, chunk):
        sl = slice(s, s + chunk)
        a = (j[sl], w[sl], m[sl], h[sl], v_u[sl], v_k[sl])
        f = residual(nodes[None, :], j[sl, None], w[sl, None], m[sl, None], h[sl, None], v_u[sl, None],
                     v_k[sl, None], g)
        pos = f > 0.0
        change = pos[:, :-1] & ~pos[:, 1:]
        has = change.any(axis=1)
        k = np.argmax(change, axis=1)
        lo, hi = nodes[k], nodes[k + 1]
        out = np.full(lo.shape, np.nan)
        for _ in range(64):
            mid = 0.5 * (lo + hi)
            fm = residual(mid, *a, g)
            up = fm > 0.0
            lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)
            if np.all(hi[has] - lo[has] <= 1e-15):
                break
        out[has] = 0.5 * (lo + hi)[has]
        out[~pos[:, 0]] = 0.0
        phi[sl] = out
    return phi


def solve_brentq(j: np.ndarray, w: np.ndarray, m: np.ndarray, h: np.ndarray, v_u: np.ndarray, v_k: np.ndarray,
                 g: float, grid: int = 2001) -> np.ndarray:
    """Per-sample grid scan + scipy `brentq(xtol=1e-14)` (the spec's recommended solver; slow in Python)."""
    from scipy.optimize import brentq

    nodes = np.linspace(0.0, PHI_MAX, grid)
    phi = np.full(j.shape[0], np.nan)
    for i in range(j.shape[0]):
        a = (j[i], w[i], m[i], h[i], v_u[i], v_k[i], g)
        f = residual(nodes, *a)
        if not f[0] > 0.0:
            phi[i] = 0.0
            continue
        idx = np.flatnonzero((f[:-1] > 0.0) & ~(f[1:] > 0.0))
        if idx.size:
            phi[i] = brentq(residual, nodes[idx[0]], nodes[idx[0] + 1], args=a, xtol=1e-14)
    return phi


def solve_pattern15(j: np.ndarray, w: np.ndarray, m: np.ndarray, h: np.ndarray, v_u: np.ndarray, v_k: np.ndarray,
                    g: float, steps: int = 15) -> np.ndarray:
    """RBDL BalanceToolkit's search: from φ = π/4, δ = π/8, keep the best of φ−δ, φ, φ+δ by |f| (left wins ties), halve δ."""
    phi = np.full(j.shape[0], 0.25 * np.pi)
    delta = 0.125 * np.pi
    for _ in range(steps):
        cand = np.stack([phi - delta, phi, phi + delta])
        err = np.abs(residual(cand, j, w, m, h, v_u, v_k, g))
        phi = cand[np.argmin(err, axis=0), np.arange(phi.size)]
        delta *= 0.5
    return phi


SOLVERS = {"bracketed": solve_bracketed, "brentq": solve_brentq, "pattern15": solve_pattern15}


def foot_placement_estimator(
    mass: ArrayLike,
    com: np.ndarray,
    vcom: np.ndarray,
    inertia_com: np.ndarray,
    h_com: np.ndarray,
    support_point: np.ndarray,
    gravity: ArrayLike = (0.0, 0.0, -9.81),
    omega_small: float = 1e-6,
    solver: str = "bracketed",
) -> FpeResult:
    """FPE of n samples: mass scalar or (n,), com/vcom/h_com/support_point (n, 3), inertia_com (n, 3, 3) world axes."""
    if solver not in SOLVERS:
        raise ValueError(f"unknown FPE solver '{solver}' (expected one of {', '.join(SOLVERS)})")
    com, vcom, h_com = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (com, vcom, h_com))
    inertia_com = np.asarray(inertia_com, dtype=float).reshape(-1, 3, 3)
    support_point = np.broadcast_to(np.asarray(support_point, dtype=float), com.shape)
    n = com.shape[0]
    m = np.broadcast_to(np.asarray(mass, dtype=float), (n,)).astype(float)
    gvec = np.asarray(gravity, dtype=float)
    g = float(np.linalg.norm(gvec))
    k = -gvec / g
    w_bar = np.linalg.solve(inertia_com, h_com[:, :, None])[:, :, 0]
    h = (com - support_point) @ k
    p = com - h[:, None] * k
    r_pc = com - p
    h_p = h_com + np.cross(r_pc, m[:, None] * vcom)
    rx = np.zeros((n, 3, 3))
    rx[:, 0, 1], rx[:, 0, 2], rx[:, 1, 2] = -r_pc[:, 2], r_pc[:, 1], -r_pc[:, 0]
    rx -= np.transpose(rx, (0, 2, 1))
    j_p = inertia_com + m[:, None, None] * rx @ np.transpose(rx, (0, 2, 1))
    h_small = np.linalg.norm(j_p @ np.full(3, omega_small), axis=1)
    h_horiz = h_p - (h_p @ k)[:, None] * k
    nvec = h_horiz / np.maximum(np.linalg.norm(h_horiz, axis=1), h_small)[:, None]
    u = np.cross(nvec, k)
    j = np.einsum("ni,nij,nj->n", nvec, inertia_com, nvec)
    w = np.einsum("ni,ni->n", nvec, w_bar)
    v_u = np.einsum("ni,ni->n", u, vcom)
    v_k = vcom @ k
    eps = np.abs(h_p @ k) / np.maximum(np.linalg.norm(h_p, axis=1), h_small)
    phi = SOLVERS[solver](j, w, m, h, v_u, v_k, g)
    with np.errstate(invalid="ignore"):
        r_f = p + (h * np.tan(phi))[:, None] * u
        leg = h / np.cos(phi)
    return FpeResult(
        r_f=r_f, phi=phi, ground_point=p, h=h, u=u, n=nvec, projection_error=eps, leg_length=leg,
        energy=m * g * leg, omega_plus=_omega_plus(phi, j, w, m, h, v_u, v_k), h_p=h_p, inertia=j, omega=w,
        v_u=v_u, v_k=v_k,
    )
