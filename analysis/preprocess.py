"""Complete a `TrialData` for the indicators: base pose, velocities, accelerations, torques where not recorded.

- Base pose: kept when recorded (odometry or the CSV base coordinates); otherwise reconstructed from the IMU
  orientation and stance-leg kinematics: the stance sole is flat and fixed on the ground (z = 0) during its
  contact; at every touch-down the landing sole is anchored where the current estimate puts it; the stance
  foot is the one `phases.stance_foot` names (in double support the trailing foot, until it lifts), so the
  anchors chain across steps. The world origin is the midpoint of the two soles at the first sample (the start
  line, as the simulated robot's world), on the ground.
- Velocities / accelerations: derivatives of cubic smoothing splines (`analysis.smoothing`) of q where not
  recorded; the base angular velocity is the IMU gyro rotated into the base frame (the IMU's mounting comes from
  the model), or without an IMU the quaternion spline's (w = 2 conj(q) dq/dt). Free-flyer rates are body-frame (Pinocchio).
- [DECISION] smoothing λ: the data term sums over samples, so λ = f_s · λ' keeps the filter independent of
  the rate; the spline then acts like a low-pass 1 / (1 + λ' ω⁴). By default λ' = (2π · 6 Hz)^-4, a 6 Hz
  cut-off (the usual one for gait kinematics; walking content is below ~5 Hz). GCV (`lam=None`) is available
  but costs ~0.5 ms per sample, too slow for 1 kHz recordings. `reference_lambda` gives the reference's
  csaps(smooth=0.99) at its 50 Hz (a ~1.3 Hz cut-off), which the pipeline passes for
  the reference's optional d/dt d_BF spline (`IndicatorConfig.dd_bf_method="spline"`); the default is
  `smoothing.phase_slope`.
- Torques: `pin.rnea` per sample where not recorded (tau[:6] is then the residual base wrench).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Literal

import numpy as np
import pinocchio as pin
from scipy.interpolate import make_smoothing_spline
from scipy.spatial.transform import Rotation

from analysis.base_coordinates import continuous_quaternions
from analysis.model import RobotModel
from analysis.phases import phases_from_contacts, stance_foot
from analysis.smoothing import smoothed_derivative
from analysis.trial_data import TrialData
from i3sa_errors import I3saError

if TYPE_CHECKING:
    from scipy.interpolate import BSpline

REFERENCE_LAMBDA = (1 - 0.99) / 0.99  # csaps smooth=0.99, t in seconds (indicators.md §10)
REFERENCE_RATE = 50.0  # Hz, the eb_hum_bench REEM-C logs
CUTOFF = 6.0  # Hz


class PreprocessError(ValueError, I3saError):
    """The recording lacks what the indicators need and it cannot be reconstructed; names the source."""


def sample_rate(t: np.ndarray) -> float:
    """Median sample rate (Hz) of the time base `t`."""
    return 1.0 / float(np.median(np.diff(t)))


def default_lambda(t: np.ndarray, cutoff: float = CUTOFF) -> float:
    """Smoothing λ for samples at times `t` giving a `cutoff` Hz low-pass: f_s / (2π cutoff)^4."""
    return sample_rate(t) / (2 * np.pi * cutoff) ** 4


def reference_lambda(t: np.ndarray) -> float:
    """The reference's csaps(smooth=0.99) λ, rate-scaled from its 50 Hz to the rate of `t`."""
    return REFERENCE_LAMBDA * sample_rate(t) / REFERENCE_RATE


def sole_offsets(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """(2, n, 3) sole-centre positions relative to the base origin, in base axes (base at identity)."""
    model, data = robot.model, robot.create_data()
    qb = np.array(q, dtype=float, copy=True)
    qb[:, :7] = [0, 0, 0, 0, 0, 0, 1]
    out = np.empty((2, qb.shape[0], 3))
    for k in range(qb.shape[0]):
        pin.framesForwardKinematics(model, data, qb[k])
        out[0, k] = data.oMf[robot.left_sole].translation
        out[1, k] = data.oMf[robot.right_sole].translation
    return out


def imu_mounting(robot: RobotModel, imu_frame: str, base_frame: str) -> np.ndarray | None:
    """Rotation of the IMU frame in the base frame (None when the IMU is the base frame); the IMU must be rigidly
    attached to the base link."""
    if imu_frame == base_frame:
        return None
    model = robot.model
    for name in (imu_frame, base_frame):
        if not model.existFrame(name):
            raise PreprocessError(f"{robot.source}: IMU/base frame '{name}' is not in the model")
    fi, fb = model.getFrameId(imu_frame), model.getFrameId(base_frame)
    if model.frames[fi].parentJoint != model.frames[fb].parentJoint:
        raise PreprocessError(f"{robot.source}: IMU frame '{imu_frame}' is not rigidly attached to '{base_frame}'")
    mounting: np.ndarray = model.frames[fb].placement.rotation.T @ model.frames[fi].placement.rotation
    return mounting


def base_orientation(imu_quat: np.ndarray, mounting: np.ndarray | None) -> np.ndarray:
    """(n, 4) base quaternions from IMU quaternions: R_world_base = R_world_imu R_base_imu^T."""
    quat = imu_quat / np.linalg.norm(imu_quat, axis=1)[:, None]
    if mounting is not None:
        quat = (Rotation.from_quat(quat) * Rotation.from_matrix(mounting).inv()).as_quat()
    return continuous_quaternions(quat)


def reconstruct_base(robot: RobotModel, trial: TrialData, contact_left: np.ndarray, contact_right: np.ndarray,
                     mounting: np.ndarray | None = None) -> np.ndarray:
    """(n, 7) base configuration from IMU orientation + stance-leg kinematics (module docstring)."""
    if trial.imu is None:
        raise PreprocessError(f"{trial.source}: no base pose, no odometry and no IMU: cannot reconstruct the base")
    quat = base_orientation(trial.imu.orientation, mounting)
    rot = Rotation.from_quat(quat).as_matrix()
    local = sole_offsets(robot, trial.q)
    r = np.einsum("nij,fnj->fni", rot, local)  # sole offsets in world axes
    stance = stance_foot(phases_from_contacts(contact_left, contact_right)).astype(int)
    # samples before any single support (initial DS) and flights: keep the previous stance foot, left at the start
    for k in range(stance.size):
        if stance[k] < 0:
            stance[k] = stance[k - 1] if k else 0
    contacts = (np.asarray(contact_left, bool), np.asarray(contact_right, bool))
    pos = np.empty((trial.n, 3))
    mid = 0.5 * (r[0, 0] + r[1, 0])
    p0 = np.array([-mid[0], -mid[1], -min(r[0, 0, 2], r[1, 0, 2])])
    anchors = [p0 + r[0, 0], p0 + r[1, 0]]
    for j in (0, 1):
        anchors[j][2] = 0.0
    edges = np.flatnonzero(np.diff(stance)) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [trial.n]])
    for a, b in zip(starts, stops, strict=True):
        foot = stance[a]
        pos[a:b] = anchors[foot] - r[foot, a:b]
        other = 1 - foot
        m = contacts[other][a:b]
        touch = np.flatnonzero(m & ~np.concatenate([[contacts[other][a - 1] if a else m[0]], m[:-1]]))
        if touch.size:
            k = a + touch[-1]
            anchor = pos[k] + r[other, k]
            anchor[2] = 0.0
            anchors[other] = anchor
    return np.hstack([pos, quat])


def spline(t: np.ndarray, y: np.ndarray, lam: float | None) -> BSpline | None:
    """One cubic smoothing spline through every column of y (n, k) at once (a fixed λ shares the fit's
    system across columns; GCV needs one fit per column and goes through `analysis.smoothing`)."""
    if lam is None:
        return None
    return make_smoothing_spline(t, y, lam=lam, axis=0)


def derivatives(t: np.ndarray, y: np.ndarray, lam: float | None, orders: tuple[int, ...]) -> list[np.ndarray]:
    """The requested derivatives of the smoothing spline(s) of y (n, k), evaluated at t."""
    if y.shape[1] == 0:
        return [np.zeros_like(y) for _ in orders]
    fit = spline(t, y, lam)
    if fit is None:
        return [smoothed_derivative(t, y, lam=None, order=o) for o in orders]
    return [fit(t, nu=o) for o in orders]


def quaternion_body_rate(t: np.ndarray, quat: np.ndarray, lam: float | None) -> np.ndarray:
    """(n, 3) body-frame angular velocity from a quaternion (x, y, z, w) trajectory: 2 conj(q) dq/dt."""
    (dq,) = derivatives(t, quat, lam, (1,))
    x, y, z, w = quat.T
    dx, dy, dz, dw = dq.T
    return 2 * np.column_stack([w * dx - x * dw - y * dz + z * dy,
                                w * dy + x * dz - y * dw - z * dx,
                                w * dz - x * dy + y * dx - z * dw])


def rates(t: np.ndarray, q: np.ndarray, gyro: np.ndarray | None, lam: float | None,
          accelerations: bool = True, joints: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """(v, a) of a configuration trajectory by smoothing splines; base rates in body axes.

    `joints=False` leaves the joint columns of v NaN (recorded ones are kept by the caller); `accelerations=False`
    returns a = None.
    """
    rot = Rotation.from_quat(q[:, 3:7]).as_matrix()
    orders = (1, 2) if accelerations else (1,)
    cols = q[:, :3] if not joints else np.hstack([q[:, :3], q[:, 7:]])
    fits = derivatives(t, cols, lam, orders)
    dp = fits[0][:, :3]
    w = gyro if gyro is not None else quaternion_body_rate(t, q[:, 3:7], lam)
    v_lin = np.einsum("nji,nj->ni", rot, dp)
    nj = q.shape[1] - 7
    dj = fits[0][:, 3:] if joints else np.full((t.size, nj), np.nan)
    v = np.hstack([v_lin, w, dj])
    if not accelerations:
        return v, None
    ddp = fits[1][:, :3]
    (dw,) = derivatives(t, w, lam, (1,))
    a_lin = np.einsum("nji,nj->ni", rot, ddp) - np.cross(w, v_lin)
    ddj = fits[1][:, 3:] if joints else np.full((t.size, nj), np.nan)
    return v, np.hstack([a_lin, dw, ddj])


def inverse_dynamics(robot: RobotModel, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """(n, nv) generalized forces by `pin.rnea` per sample (no external forces: tau[:6] is the base residual)."""
    data = robot.create_data()
    return np.array([pin.rnea(robot.model, data, q[k], v[k], a[k]) for k in range(q.shape[0])])


def preprocess(robot: RobotModel, trial: TrialData, contact_left: np.ndarray, contact_right: np.ndarray,
               lam: float | Literal["default"] | None = "default", torques: bool = True,
               imu_mounting: np.ndarray | None = None) -> TrialData:
    """A copy of `trial` with a finite base pose, v and a (and tau when `torques`) filled in where missing.

    `lam` "default" uses `default_lambda`, None GCV, a number that λ. `imu_mounting` is the IMU's rotation in
    the base frame (`imu_mounting()`; None: the IMU frame is the base frame).
    """
    if tuple(trial.joint_names) != robot.joint_names:
        raise PreprocessError(f"{trial.source}: joint order does not match the model {robot.source}")
    if trial.n < 5:
        raise PreprocessError(f"{trial.source}: {trial.n} samples, need at least 5")
    lam_value = default_lambda(trial.t) if lam == "default" else lam
    q = np.array(trial.q, dtype=float, copy=True)
    base_recorded = trial.has_base_pose and np.all(np.isfinite(q[:, :7]))
    if not base_recorded:
        q[:, :7] = reconstruct_base(robot, trial, contact_left, contact_right, imu_mounting)
    if not np.all(np.isfinite(q)):
        raise PreprocessError(f"{trial.source}: joint positions contain NaN")
    q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1)[:, None]
    v = None if trial.v is None else np.array(trial.v, dtype=float, copy=True)
    a = None if trial.a is None else np.array(trial.a, dtype=float, copy=True)
    need_v = v is None or not np.all(np.isfinite(v))
    need_a = torques and (a is None or not np.all(np.isfinite(a)))
    if need_v or need_a:
        gyro = None
        if trial.imu is not None:
            gyro = trial.imu.angular_velocity if imu_mounting is None else trial.imu.angular_velocity @ imu_mounting.T
        joints_needed = need_a or v is None or not np.all(np.isfinite(v[:, 6:]))
        v_fit, a_fit = rates(trial.t, q, gyro, lam_value, accelerations=need_a, joints=joints_needed)
        v = v_fit if v is None else np.where(np.isfinite(v), v, v_fit)
        if a_fit is not None:  # rates(accelerations=need_a) returns them exactly when asked
            a = a_fit if a is None else np.where(np.isfinite(a), a, a_fit)
    tau = trial.tau
    if torques and (tau is None or not np.all(np.isfinite(tau))):
        assert v is not None and a is not None, "v and a are filled in above whenever torques are"
        tau_id = inverse_dynamics(robot, q, v, a)
        tau = tau_id if tau is None else np.where(np.isfinite(tau), tau, tau_id)
    return dataclasses.replace(trial, q=q, v=v, a=a, tau=tau, has_base_pose=True)
