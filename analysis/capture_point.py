"""Instantaneous capture point of the LIPM (indicators.md §5), textbook (V1) and the I3SA code's variant (V2).

V1: ξ = P + ċ_h / ω₀ with ω₀ = √(g/h), P the CoM ground projection and ċ_h the horizontal CoM velocity.
V2 (eb_hum_bench `cap.py`): ξ = P + (u·ċ) √(h/g) u with u the FPE step direction (§6); only the velocity along u.
h is the CoM height above the support plane through r_S (the "center of support": stance sole centre in SS, the
midpoint of both sole centres in DS). [DECISION] the pipeline default is V2, to reproduce I3SA (spec §5); V1 is
available and the REEM-C comparison (`docs/reemc-table2.md`) reports both.
"""

from __future__ import annotations

import numpy as np

UP = np.array([0.0, 0.0, 1.0])


def ground_projection(com: np.ndarray, support_point: np.ndarray, up: np.ndarray = UP) -> tuple[np.ndarray, np.ndarray]:
    """(P, h): the CoM projected on the plane through support_point with normal `up`, and the CoM height above it."""
    h = (com - support_point) @ up
    return com - h[:, None] * up, h


def capture_point_v1(com: np.ndarray, vcom: np.ndarray, support_point: np.ndarray, g: float = 9.81) -> np.ndarray:
    """(n, 3) textbook ICP ξ = P + ċ_h √(h/g) on the support plane."""
    p, h = ground_projection(com, support_point)
    v_h = vcom - (vcom @ UP)[:, None] * UP
    with np.errstate(invalid="ignore"):
        xi: np.ndarray = p + v_h * np.sqrt(h / g)[:, None]
    return xi


def capture_point_v2(
    com: np.ndarray, vcom: np.ndarray, support_point: np.ndarray, u: np.ndarray, g: float = 9.81
) -> np.ndarray:
    """(n, 3) I3SA capture point ξ = P + (u·ċ) √(h/g) u, u (n, 3) the FPE direction of travel."""
    p, h = ground_projection(com, support_point)
    v_u = np.einsum("ni,ni->n", u, vcom)
    with np.errstate(invalid="ignore"):
        xi: np.ndarray = p + (v_u * np.sqrt(h / g))[:, None] * u
    return xi


def support_point(phase_stance: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray, both: np.ndarray) -> np.ndarray:
    """(n, 3) center of support: the stance sole centre in SS, the midpoint of both sole centres where `both`.

    phase_stance: (n,) 0 left / 1 right / -1 none (NaN row), both: (n,) bool double support.
    """
    out = np.where((phase_stance == 0)[:, None], left_sole, right_sole)
    out = np.where(both[:, None], 0.5 * (left_sole + right_sole), out)
    out[(phase_stance < 0) & ~both] = np.nan
    return out
