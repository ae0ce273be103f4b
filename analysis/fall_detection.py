"""Falls found in the data, and the end of a walk at rest: the evidence behind a *detected* trial outcome.

Pure functions of per-sample arrays on one time base (no model, no I/O), so that a bag and its EUROBENCH export,
which carry the same arrays, get the same answer.

**A fall** [DECISION]. The signal is the base tilt: the angle between the base z axis and the vertical, from the
recorded base orientation (EUROBENCH CSV) or the IMU's (bags). A walking humanoid keeps its trunk within a few
degrees of upright (the REEM-C runs: at most 2.3°; the simulated robot: 0°); tipping over is a rotation of the
whole body about a foot edge, which the trunk follows. A recording shows a fall when, after the walk started
(first toe-off), either
1. the tilt passes the robot config's `fall_detection.tilt_threshold_deg` (45° by default, the live monitor's
   threshold): no humanoid brings its centre of mass back over its feet from there, so this holds even if the
   recording then shows the robot lifted up again; or
2. the recording *ends* with the tilt past `lean_deg` (10°, five times the largest walking tilt of the REEM-C
   runs) and the robot not standing on its feet: no foot loaded (lying, hanging in the harness), or the capture
   point outside the base of support of the feet in contact (the body diverges, or something other than the feet
   holds it). This is the fall a personnel lift or safety rope catches before 45°, and a recording cut mid-fall.

**The tipping time** [DECISION] is the start of the rotation that ends in the fall, the paper's "moment of no
return" (Fig. 4's ×): from the first sample of the final excursion past `lean_deg`, go back while the
(40 ms moving-average) tilt keeps falling and stays above the walking level, i.e. the median tilt before the
excursion plus `onset_margin_deg` (0.5°, well above the IMU orientation noise and below the REEM-C walking sway);
the tipping time is where the tilt crosses that level, interpolated between samples. On the simulated robot,
whose base is upright until the tip-over starts at >= 0.4 rad/s, this lands within ~20 ms of the true start.

**At rest** [DECISION]: for the last `rest_time` seconds (the config's `fall_detection.rest_time`, 0.5 s) both feet
are in contact without a contact change, the capture point is inside their base of support (the robot can stand
without another step) and the tilt stays below `lean_deg`. A centre-of-mass speed limit is not used: the REEM-C
runs still settle at 1-3 cm/s half a second after their last touch-down, yet their capture point is well inside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from robot_config.schema import FallDetectionSpec

FALL_TILT_DEG = 45.0
LEAN_DEG = 10.0
ONSET_MARGIN_DEG = 0.5
SMOOTHING_S = 0.04
REST_TIME_S = 0.5


@dataclass(frozen=True)
class FallThresholds:
    """The detector's thresholds (module docstring); `from_config` takes the robot config's where it has them."""

    tilt_deg: float = FALL_TILT_DEG
    lean_deg: float = LEAN_DEG
    onset_margin_deg: float = ONSET_MARGIN_DEG
    rest_time: float = REST_TIME_S

    @classmethod
    def from_config(cls, spec: FallDetectionSpec, lean_deg: float = LEAN_DEG) -> FallThresholds:
        """Thresholds from a `robot_config.schema.FallDetectionSpec` (tilt threshold and rest time)."""
        return cls(tilt_deg=float(spec.tilt_threshold_deg), lean_deg=min(lean_deg, float(spec.tilt_threshold_deg)),
                   rest_time=float(spec.rest_time))


@dataclass(frozen=True)
class FallFinding:
    """What the detector saw: whether the trial fell, by which criterion, its tipping time (s) and a sentence."""

    fell: bool
    tipping_time: float | None
    by: str
    max_tilt_deg: float
    detail: str


def base_tilt(quat: np.ndarray) -> np.ndarray:
    """(n,) angle (rad) between the base z axis and the world vertical, from (n, 4) quaternions (x, y, z, w)."""
    x, y = quat[:, 0], quat[:, 1]
    n = np.linalg.norm(quat, axis=1)
    cos_tilt = 1.0 - 2.0 * (x * x + y * y) / (n * n)
    tilt: np.ndarray = np.arccos(np.clip(cos_tilt, -1.0, 1.0))
    return tilt


def smoothed(t: np.ndarray, values: np.ndarray, window_s: float = SMOOTHING_S) -> np.ndarray:
    """Centred moving average over about `window_s` seconds (at the median sample period), edges shrunk."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    half = max(0, int(round(window_s / dt / 2)))
    if half == 0 or values.size == 0:
        return values.astype(float)
    csum = np.concatenate([[0.0], np.cumsum(values, dtype=float)])
    idx = np.arange(values.size)
    lo, hi = np.clip(idx - half, 0, values.size), np.clip(idx + half + 1, 0, values.size)
    mean: np.ndarray = (csum[hi] - csum[lo]) / (hi - lo)
    return mean


def _excursion_start(tilt: np.ndarray, index: int, lean: float) -> int:
    """First sample of the run of samples above `lean` that contains `index`."""
    below = np.flatnonzero(tilt[: index + 1] <= lean)
    return int(below[-1]) + 1 if below.size else 0


def tipping_time(t: np.ndarray, tilt_deg: np.ndarray, cross: int, margin_deg: float = ONSET_MARGIN_DEG) -> float:
    """Start of the tilt rise reaching sample `cross` (module docstring): back to the walking level, interpolated."""
    level = float(np.median(tilt_deg[: cross + 1])) + margin_deg if cross > 0 else tilt_deg[0] + margin_deg
    k = cross
    while k > 0 and tilt_deg[k - 1] > level and tilt_deg[k - 1] <= tilt_deg[k]:
        k -= 1
    if k == 0 or tilt_deg[k] <= level or tilt_deg[k - 1] > level:
        return float(t[k])
    frac = (level - tilt_deg[k - 1]) / (tilt_deg[k] - tilt_deg[k - 1])
    return float(t[k - 1] + frac * (t[k] - t[k - 1]))


def detect_fall(t: np.ndarray, tilt_rad: np.ndarray, loaded: np.ndarray, d_bc: np.ndarray, walk_start: int,
                thresholds: FallThresholds = FallThresholds()) -> FallFinding:
    """Whether the recording shows a fall and when it tipped (module docstring).

    `tilt_rad` base tilt per sample, `loaded` whether any foot is in contact, `d_bc` the capture point's signed
    distance to the base of support (NaN without contact), `walk_start` the first toe-off's sample index.
    """
    t = np.asarray(t, dtype=float)
    tilt = smoothed(t, np.degrees(np.nan_to_num(np.asarray(tilt_rad, dtype=float), nan=0.0)))
    max_tilt = float(np.max(tilt[walk_start:])) if tilt.size > walk_start else 0.0
    over = np.flatnonzero(tilt[walk_start:] > thresholds.tilt_deg)
    if over.size:
        first = walk_start + int(over[0])
        cross = _excursion_start(tilt, first, thresholds.lean_deg)
        tip = tipping_time(t, tilt, cross, thresholds.onset_margin_deg)
        return FallFinding(True, tip, "tilt", max_tilt,
                           f"base tilt {max_tilt:.1f}° passed {thresholds.tilt_deg:g}° at {t[first]:.2f} s, "
                           f"tipping from {tip:.2f} s")
    end = tilt.size - 1
    if end >= walk_start and tilt[end] > thresholds.lean_deg:
        margin = d_bc[end] if np.asarray(d_bc).size else math.nan
        standing = bool(loaded[end]) and np.isfinite(margin) and margin >= 0.0
        if not standing:
            cross = max(walk_start, _excursion_start(tilt, end, thresholds.lean_deg))
            tip = tipping_time(t, tilt, cross, thresholds.onset_margin_deg)
            why = "no foot loaded" if not loaded[end] else f"capture point {-margin * 100:.1f} cm outside the feet"
            return FallFinding(True, tip, "end_leaning", max_tilt,
                               f"recording ends leaning {tilt[end]:.1f}° (past {thresholds.lean_deg:g}°) with {why}, "
                               f"tipping from {tip:.2f} s")
    return FallFinding(False, None, "", max_tilt, f"no fall: largest base tilt {max_tilt:.1f}°")


def largest_lean_onset(t: np.ndarray, tilt_rad: np.ndarray, walk_start: int,
                       thresholds: FallThresholds = FallThresholds()) -> float | None:
    """For a fall stated but not detected: the start of the rise to the largest tilt after `walk_start`, if that
    tilt passes `lean_deg`; else None (nothing in the data looks like tipping)."""
    t = np.asarray(t, dtype=float)
    tilt = smoothed(t, np.degrees(np.nan_to_num(np.asarray(tilt_rad, dtype=float), nan=0.0)))
    if tilt.size <= walk_start:
        return None
    peak = walk_start + int(np.argmax(tilt[walk_start:]))
    if tilt[peak] <= thresholds.lean_deg:
        return None
    return tipping_time(t, tilt, _excursion_start(tilt, peak, thresholds.lean_deg), thresholds.onset_margin_deg)


def ends_at_rest(t: np.ndarray, left: np.ndarray, right: np.ndarray, d_bc: np.ndarray, tilt_rad: np.ndarray,
                 thresholds: FallThresholds = FallThresholds()) -> tuple[bool, str]:
    """(at rest, why not) for the last `rest_time` of the recording (module docstring)."""
    t = np.asarray(t, dtype=float)
    if t.size < 2 or t[-1] - t[0] < thresholds.rest_time:
        return False, f"the recording is shorter than {thresholds.rest_time:g} s"
    window = t >= t[-1] - thresholds.rest_time
    if not (np.all(left[window]) and np.all(right[window])):
        return False, f"not on both feet for its last {thresholds.rest_time:g} s"
    margin = np.asarray(d_bc, dtype=float)[window]
    if not np.all(np.isfinite(margin)) or np.any(margin < 0.0):
        return False, "the capture point leaves the feet in its last samples"
    if np.any(np.degrees(np.asarray(tilt_rad, dtype=float)[window]) > thresholds.lean_deg):
        return False, f"the base leans past {thresholds.lean_deg:g}° at the end"
    return True, ""
