"""Centroidal angular momentum normalised by m_n l² (indicators.md §8), in 1/s, world axes.

H_C comes from `pin.computeCentroidalMomentum` (angular part, about the CoM). m_n and l are the robot's
normalisation constants (REEM-C: 77.5 kg, 0.85853 m), not the model mass, as in the old I3SA `metrics.py`.
"""

from __future__ import annotations

import numpy as np


def normalised_angular_momentum(h_com: np.ndarray, mass: float, leg_length: float) -> np.ndarray:
    """(n, 3) H_C / (m l²)."""
    if mass <= 0 or leg_length <= 0:
        raise ValueError(f"normalisation needs mass > 0 and leg length > 0, got {mass} and {leg_length}")
    return np.asarray(h_com, dtype=float) / (mass * leg_length**2)
