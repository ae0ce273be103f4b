"""Units checks: foot torques, joint torques, joint angles and joint rates in the units the analysis assumes.

The analysis takes N m, rad and rad/s (indicators.md: SI throughout). A driver or converter that writes N·mm or
degrees gives numbers that look like data: CoPs tens of metres from the foot, knees bent by 36 "rad". Each
check compares a recording's magnitudes with what the robot's own size allows, with bounds far from both the
right unit and the wrong one, so real data pass (the eb_hum_bench REEM-C runs and the simulator measured below)
and a unit slip is refused naming the stream, the number and the bound.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.model import RobotModel
from analysis.plausibility.findings import Finding, Severity
from analysis.plausibility.streams import StreamNames
from analysis.trial_data import TrialData, Wrench

G = 9.81
LOADED_SHARE = 0.2
COP_REACH_FACTOR = 3.0
COP_PERCENTILE = 95.0
MIN_LOADED_SAMPLES = 10
TORQUE_LEVER_FACTOR = 5.0
RANGE_TOLERANCE = 0.1
UNBOUNDED = 1e10
MOVING_RANGE = 0.05
RATE_SCALE_BOUNDS = (1 / 3, 3.0)


def sole_reach(model: RobotModel) -> float:
    """The farthest sole corner from its sole centre, m (either foot): how far a CoP can be from the centre."""
    return float(max(np.max(np.linalg.norm(p, axis=1)) for p in model.polygons))


def cop_distances(wrench: Wrench, loaded: np.ndarray) -> np.ndarray:
    """Horizontal distance of the CoP from the sensor's axis, |τ_xy| / F_z, at the `loaded` samples (m when the
    torques are N m)."""
    return np.asarray(np.hypot(wrench.torque[loaded, 0], wrench.torque[loaded, 1]) / wrench.force[loaded, 2])


def foot_torque_units(trial: TrialData, model: RobotModel, mass: float, names: StreamNames) -> list[Finding]:
    """Refuse a foot wrench whose torques put its CoP more than `COP_REACH_FACTOR` (3) sole reaches from the sensor.

    Measured while the foot carries at least `LOADED_SHARE` (20 %) of the weight, where the CoP is well defined, as
    the 95th percentile over those samples (`COP_PERCENTILE`): the CoP lies under the sole, so it stays within
    about the sole's reach (REEM-C runs: 0.08-0.10 m for a reach of 0.14 m; the simulator, whose CoP is its ZMP
    near the ankle: 0.01-0.08 m). Three reaches leave room for a sensor mounted off the sole centre; torques in
    N·mm put the CoP 10³ times farther (10-100 m).
    """
    reach = sole_reach(model)
    bound = COP_REACH_FACTOR * reach
    findings = []
    for name, wrench in ((names.left_wrench, trial.left), (names.right_wrench, trial.right)):
        loaded = np.isfinite(wrench.force[:, 2]) & (wrench.force[:, 2] > LOADED_SHARE * mass * G)
        if int(np.count_nonzero(loaded)) < MIN_LOADED_SAMPLES:
            continue
        distance = float(np.percentile(cop_distances(wrench, loaded), COP_PERCENTILE))
        if math.isfinite(distance) and distance > bound:
            findings.append(Finding(
                "torque-units", Severity.REFUSE, name, distance, bound,
                f"{name}: its torques put the CoP up to {distance:.2f} m from the sensor (95th percentile, "
                f"{distance / reach:.0f} times the sole's reach of {reach:.2f} m; bound {bound:.2f} m): torques in "
                "N·mm instead of N m?"))
    return findings


def joint_torque_units(trial: TrialData, mass: float, leg_length: float, names: StreamNames) -> list[Finding]:
    """Refuse recorded joint torques above `TORQUE_LEVER_FACTOR` (5) × m g l.

    The whole weight on a leg-length lever, m g l, is more than any joint of a walking robot carries (REEM-C:
    at most 119 N m recorded against m g l = 653 N m; its leg actuators are rated 43-138 N m); five times that
    leaves room for impacts, and N·mm gives 10³ times the true torque.
    """
    if trial.tau is None or trial.tau.shape[1] <= 6:
        return []
    joints = trial.tau[:, 6:]
    finite = np.isfinite(joints)
    if not finite.any():
        return []
    magnitude = np.where(finite, np.abs(joints), 0.0)
    k, j = np.unravel_index(int(np.argmax(magnitude)), magnitude.shape)
    largest = float(magnitude[k, j])
    bound = TORQUE_LEVER_FACTOR * mass * G * leg_length
    if largest <= bound:
        return []
    joint = trial.joint_names[j] if j < len(trial.joint_names) else f"joint {j}"
    at = float(trial.t[k])
    return [Finding("torque-units", Severity.REFUSE, f"{names.joint_torques} {joint}", largest, bound,
                    f"{names.joint_torques}: {joint} carries {largest:.0f} (read as N m) at {at:.2f} s, more than "
                    f"{TORQUE_LEVER_FACTOR:g} × m g l = {bound:.0f} N m (mass {mass:g} kg, leg {leg_length:g} m): "
                    "joint torques in N·mm instead of N m?", (at, at))]


def joint_ranges(model: RobotModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lower, upper, stated) per joint in q order: the model's position limits, or ±π for a revolute joint the
    model leaves unbounded (no walking joint turns past half a turn; `stated` False there), ±inf for an
    unbounded prismatic joint."""
    m = model.model
    lower = np.asarray(m.lowerPositionLimit, dtype=float)[7:].copy()
    upper = np.asarray(m.upperPositionLimit, dtype=float)[7:].copy()
    stated = np.isfinite(lower) & np.isfinite(upper) & (np.abs(lower) < UNBOUNDED) & (np.abs(upper) < UNBOUNDED) \
        & (upper > lower)
    revolute = np.array([str(m.joints[j].shortname()).startswith(("JointModelR", "JointModelRevolute"))
                         for j in range(2, m.njoints)], dtype=bool)
    lower[~stated] = np.where(revolute[~stated], -math.pi, -math.inf)
    upper[~stated] = np.where(revolute[~stated], math.pi, math.inf)
    return lower, upper, stated


def joint_angle_units(trial: TrialData, model: RobotModel, names: StreamNames) -> list[Finding]:
    """Refuse joint angles in degrees; warn of joints outside the model's range by more than `RANGE_TOLERANCE`.

    Degrees: some joint is out of range, the largest angle exceeds a full turn (2π, which no wrapped radian value
    reaches) and every joint's angles times π/180 fit the ranges. Otherwise each joint past its range by more than
    0.1 rad (encoder offsets and soft limits are a few hundredths) is a warning: the model may be another robot's.
    The REEM-C runs (Lua model without limits: ±π) stay within 1.01 rad, the simulator within its URDF limits.
    """
    q = trial.q[:, 7:]
    if q.size == 0 or q.shape[1] != len(model.joint_names):
        return []
    lower, upper, stated = joint_ranges(model)
    low, high = np.nanmin(q, axis=0), np.nanmax(q, axis=0)
    excess = np.maximum(lower - low, high - upper)
    out = np.flatnonzero(excess > RANGE_TOLERANCE)
    if out.size == 0:
        return []
    largest = float(np.nanmax(np.abs(q)))
    scaled_low, scaled_high = np.radians(low), np.radians(high)
    fits = bool(np.all((scaled_low >= lower - RANGE_TOLERANCE) & (scaled_high <= upper + RANGE_TOLERANCE)))
    worst = int(out[np.argmax(excess[out])])
    if largest > 2 * math.pi + RANGE_TOLERANCE and fits:
        return [Finding("joint-units", Severity.REFUSE, f"{names.joints} {model.joint_names[worst]}", largest,
                        2 * math.pi,
                        f"{names.joints}: joint angles up to {largest:.1f}, past a full turn (2π); "
                        f"{model.joint_names[worst]} spans {low[worst]:.1f}..{high[worst]:.1f} against the model's "
                        f"{lower[worst]:.2f}..{upper[worst]:.2f} rad, and every joint fits its range times π/180: "
                        "joint angles in degrees instead of radians?")]
    findings = []
    for j in out:
        k = int(np.nanargmax(q[:, j])) if high[j] - upper[j] >= lower[j] - low[j] else int(np.nanargmin(q[:, j]))
        what = "the model's range" if stated[j] else "±π (the model states no limit)"
        findings.append(Finding(
            "joint-range", Severity.WARN, f"{names.joints} {model.joint_names[j]}", float(q[k, j]),
            float(upper[j] if q[k, j] > upper[j] else lower[j]),
            f"{names.joints}: {model.joint_names[j]} reaches {q[k, j]:.3f} rad at {trial.t[k]:.2f} s, outside "
            f"{what} {lower[j]:.3f}..{upper[j]:.3f} rad by {excess[j]:.3f} (tolerance {RANGE_TOLERANCE:g}): "
            "another robot's model, or an encoder offset?", (float(trial.t[k]), float(trial.t[k]))))
    return findings


def joint_rate_units(trial: TrialData, names: StreamNames) -> list[Finding]:
    """Refuse recorded joint rates whose scale against the positions' rate of change is outside 1/3..3.

    Per joint that moves (range over 0.05 rad), the least-squares scale k of the recorded rate on d/dt of the
    position; the median over those joints. Recorded rates are filtered and late (REEM-C: k = 0.80-0.83, its
    vel.csv lags pos.csv by 70 ms; the simulator: 1.00), never a factor 3 off; deg/s gives k ≈ 57.
    """
    if trial.v is None or trial.v.shape[1] <= 6 or trial.n < 3:
        return []
    q, v = trial.q[:, 7:], trial.v[:, 6:]
    if not (np.isfinite(v).all() and np.isfinite(q).all()):
        return []
    dq = np.gradient(q, trial.t, axis=0)
    scales = []
    for j in range(q.shape[1]):
        power = float(np.sum(dq[:, j] ** 2))
        if float(np.ptp(q[:, j])) > MOVING_RANGE and power > 0:
            scales.append(float(np.sum(v[:, j] * dq[:, j])) / power)
    if not scales:
        return []
    k = float(np.median(scales))
    low, high = RATE_SCALE_BOUNDS
    if low <= k <= high:
        return []
    hint = "joint rates in deg/s instead of rad/s?" if 20 <= k <= 150 else "the rates do not belong to these angles"
    return [Finding("joint-units", Severity.REFUSE, names.joint_rates, k, high if k > high else low,
                    f"{names.joint_rates}: the recorded joint rates are {k:.2f} times the rate of change of the "
                    f"joint angles (median over {len(scales)} moving joints; expected {low:.2f}..{high:.0f}): {hint}")]
