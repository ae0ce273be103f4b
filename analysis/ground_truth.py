"""Comparison of analysed quantities with a simulator's ground-truth topics (`/sim/ground_truth/cop`, `/com`).

The simulated robot publishes the true CoP and CoM (geometry_msgs/PointStamped, world frame); the bag reader
keeps them in `TrialData.extras` as recorded. Errors are horizontal (xy) distances after interpolating the truth
onto the analysis time base, reported as a percentile (the acceptance check uses the 95th: 5 mm).
"""

from __future__ import annotations

import numpy as np

from analysis.trial_data import TrialData

COP_TOPIC = "/sim/ground_truth/cop"
COM_TOPIC = "/sim/ground_truth/com"


def truth_on(trial: TrialData, topic: str, t: np.ndarray) -> np.ndarray:
    """(n, 3) ground-truth points of `topic` interpolated at `t` (NaN outside the recorded span)."""
    if topic not in trial.extras:
        raise KeyError(f"{trial.source}: no ground-truth topic {topic} in the recording")
    ts, values = trial.extras[topic]
    out = np.column_stack([np.interp(t, ts, values[:, i], left=np.nan, right=np.nan) for i in range(3)])
    return out


def horizontal_error(estimate: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None,
                     percentile: float = 95.0) -> float:
    """The `percentile` of the xy distance between estimate and truth over the finite (and masked) samples."""
    d = np.linalg.norm(estimate[:, :2] - truth[:, :2], axis=1)
    ok = np.isfinite(d) if mask is None else np.isfinite(d) & mask
    if not ok.any():
        raise ValueError("no sample where both the estimate and the ground truth are defined")
    return float(np.percentile(d[ok], percentile))
