"""Stance-foot angular velocity (indicators.md §9): ω of the stance sole frame in world axes (LOCAL_WORLD_ALIGNED).

[DECISION] stance foot: the single stance foot in SS; in DS the foot that was stance in the preceding SS (the
trailing foot, about to toe off), the I3SA convention (`analysis.phases.stance_foot`). NaN without a stance foot.
"""

from __future__ import annotations

import numpy as np


def stance_angular_velocity(left: np.ndarray, right: np.ndarray, stance: np.ndarray) -> np.ndarray:
    """(n, 3) angular velocity of the stance foot, choosing per sample from the left/right (n, 3) foot velocities."""
    out = np.where((stance == 0)[:, None], left, right)
    out[stance < 0] = np.nan
    return out


def horizontal_magnitude(omega: np.ndarray) -> np.ndarray:
    """(n,) |ω_h| = √(ω_x² + ω_y²) (roll and pitch rate of the foot)."""
    rate: np.ndarray = np.hypot(omega[:, 0], omega[:, 1])
    return rate
