"""Comparison of analysed quantities with a simulator's ground-truth topics (`/sim/ground_truth/cop`, `/com`,
`/base`).

The simulated robot publishes the true CoP and CoM (geometry_msgs/PointStamped, world frame) and base
(nav_msgs/Odometry); the bag reader keeps them in `TrialData.extras` as recorded. Errors are horizontal (xy)
distances after interpolating the truth onto the analysis time base, reported as a percentile (the acceptance
check uses the 95th: 5 mm). `fall_start` finds where a simulated fall begins from the true base motion.
"""

from __future__ import annotations

import numpy as np

from analysis.trial_data import TrialData

COP_TOPIC = "/sim/ground_truth/cop"
COM_TOPIC = "/sim/ground_truth/com"
BASE_TOPIC = "/sim/ground_truth/base"
FALL_RATE = 0.1  # rad/s: the walking sim never rotates its base; its tip-over starts at >= 0.4 rad/s (sim.fall)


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


def fall_start(trial: TrialData, topic: str = BASE_TOPIC, rate: float = FALL_RATE) -> float | None:
    """Time (s, analysis time base) of the first true base sample rotating faster than `rate`: where the
    simulator's tip-over starts (`sim.trajectory`: the base is kept upright while walking); None if it never does."""
    key = f"{topic}#angular"
    if key not in trial.extras:
        raise KeyError(f"{trial.source}: no ground-truth base {topic} in the recording")
    ts, omega = trial.extras[key]
    moving = np.flatnonzero(np.linalg.norm(omega, axis=1) > rate)
    return float(ts[moving[0]]) if moving.size else None
