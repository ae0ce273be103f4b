"""Per-sample support-phase labels from the two contact masks (indicators.md §2).

Double support is split by which foot was stance in the preceding single support (I3SA's fl_double / fr_double),
because the stance-foot velocity and the Table II window (right swing + the DS after it) need that distinction.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Phase(IntEnum):
    """Support phase of one sample. DS_FL = double support entered from left single support (right just landed)."""

    FLIGHT = 0
    SS_L = 1
    SS_R = 2
    DS_FL = 3
    DS_FR = 4
    DS = 5  # double support with no preceding single support (e.g. the start of a trial)


def phases_from_contacts(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """(n,) bool contact masks -> (n,) int8 `Phase` codes; DS takes the label of the last single support before it."""
    left = np.asarray(left, dtype=bool)
    right = np.asarray(right, dtype=bool)
    if left.shape != right.shape or left.ndim != 1:
        raise ValueError(f"contact masks must be 1-D and equal length, got {left.shape} and {right.shape}")
    phase = np.full(left.shape, Phase.FLIGHT, dtype=np.int8)
    phase[left & ~right] = Phase.SS_L
    phase[right & ~left] = Phase.SS_R
    single = np.where(left ^ right, phase, 0).astype(np.int8)
    idx = np.where(single > 0, np.arange(left.size), -1)
    last = np.maximum.accumulate(idx) if idx.size else idx
    prev = np.where(last >= 0, single[np.clip(last, 0, None)], 0)
    both = left & right
    phase[both] = np.where(prev[both] == Phase.SS_L, Phase.DS_FL, np.where(prev[both] == Phase.SS_R, Phase.DS_FR, Phase.DS))
    return phase


def stance_foot(phase: np.ndarray) -> np.ndarray:
    """(n,) `Phase` codes -> (n,) stance foot: 0 left, 1 right, -1 none or undetermined.

    In double support the stance foot is the one that was stance in the preceding single support (the trailing
    foot, about to toe off) — the I3SA convention of `foot_contact_velocity.py`, kept (indicators.md §9).
    """
    phase = np.asarray(phase)
    out = np.full(phase.shape, -1, dtype=np.int8)
    out[(phase == Phase.SS_L) | (phase == Phase.DS_FL)] = 0
    out[(phase == Phase.SS_R) | (phase == Phase.DS_FR)] = 1
    return out
