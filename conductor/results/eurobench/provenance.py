"""Which exported columns were recorded and which derived, and how: what `index.yaml` says of each run.

A PI manager that reads an accelerations column must know whether a sensor measured it or a spline made it (the
reference data ship derivatives of their own, `vel.csv` lagging `pos.csv` by ~70 ms). `derived_columns()` looks
at the recording as read (before `analysis.preprocess` fills in what is missing) and names, per exported file
type, each group of columns that was not recorded as it is written, with the method that made it.
"""

from __future__ import annotations

import numpy as np

from analysis.trial_data import TrialData

BASE = "reconstructed from the IMU orientation and the stance leg's kinematics (analysis.preprocess)"
SPLINE_RATE = "derivative of a cubic smoothing spline of the positions (6 Hz cut-off, analysis.preprocess)"
SPLINE_ACCELERATION = "second derivative of a cubic smoothing spline of the positions (6 Hz cut-off)"
INVERSE_DYNAMICS = "inverse dynamics (Pinocchio RNEA) of the model over the positions, velocities, accelerations"
MODEL = "computed from the model over the joint states (Pinocchio)"
AT_SOLE = "the measured wrench moved to the sole centre, world axes"
REFERENCE_FILES = ("pos", "vel", "acc", "trq", "ftl", "ftr")


def _recorded(values: np.ndarray | None, columns: slice) -> bool:
    """Whether `values` holds finite samples in every one of `columns`."""
    return values is not None and bool(np.all(np.isfinite(values[:, columns])))


def derived_columns(trial: TrialData) -> dict[str, dict[str, str]]:
    """Per exported file type (`jointStates`, `com`, `angularMomentum`, `eb_hum_bench/acc.csv`, ...) the column
    groups that are derived, each with how; a file type or group not named holds recorded values."""
    base, joints = slice(0, 6), slice(6, None)
    joint_state: dict[str, str] = {}
    reference: dict[str, dict[str, str]] = {name: {} for name in REFERENCE_FILES}
    if not (trial.has_base_pose and _recorded(trial.q, slice(0, 7))):
        reference["pos"]["base"] = BASE
    if not _recorded(trial.v, joints):
        joint_state["*_vel"] = reference["vel"]["joints"] = SPLINE_RATE
    if not _recorded(trial.v, base):
        reference["vel"]["base"] = "from the IMU gyro, or " + SPLINE_RATE
    if not _recorded(trial.a, joints):
        joint_state["*_acc"] = reference["acc"]["joints"] = SPLINE_ACCELERATION
    if not _recorded(trial.a, base):
        reference["acc"]["base"] = SPLINE_ACCELERATION
    if not _recorded(trial.tau, joints):
        reference["trq"]["joints"] = INVERSE_DYNAMICS
    if not _recorded(trial.tau, base):
        reference["trq"]["base"] = "the residual base wrench of " + INVERSE_DYNAMICS
    reference["ftl"]["all"] = reference["ftr"]["all"] = AT_SOLE
    derived: dict[str, dict[str, str]] = {"jointStates": joint_state} if joint_state else {}
    derived["com"] = {"all": MODEL}
    derived["angularMomentum"] = {"all": MODEL}
    derived.update({f"eb_hum_bench/{name}.csv": groups for name, groups in reference.items() if groups})
    return derived
