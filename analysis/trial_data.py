"""`TrialData`: one recording as time-aligned numpy arrays, the single input of every analysis step.

Every source (rosbag2, ROS 1 bag, EUROBENCH / eb_hum_bench CSV folder) is turned into this, so the rest
of the pipeline never sees a file format. Arrays share one time base `t` (seconds from the trial start).
Configuration vectors follow Pinocchio's free-flyer layout: q = [x, y, z, qx, qy, qz, qw, joints...],
v = [base linear (body frame), base angular (body frame), joint rates...].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from analysis.gait_events import GaitEvents


@dataclass(frozen=True)
class Wrench:
    """A foot's force/torque samples as measured: force and torque (N, N m) in the sensor frame, about its origin."""

    force: np.ndarray  # (n, 3)
    torque: np.ndarray  # (n, 3)


@dataclass(frozen=True)
class Imu:
    """Base IMU samples: orientation quaternion (x, y, z, w), angular velocity (rad/s), specific force (m/s^2)."""

    orientation: np.ndarray  # (n, 4)
    angular_velocity: np.ndarray  # (n, 3)
    linear_acceleration: np.ndarray  # (n, 3)


@dataclass(frozen=True)
class TrialData:
    """One trial, resampled onto the common time base `t`.

    `q`/`v`/`a`/`tau` are in the model's Pinocchio order (`joint_names` lists the joints after the free-flyer).
    `q` holds NaN base coordinates when the source has no base pose (preprocessing reconstructs it).
    """

    source: str
    t: np.ndarray  # (n,) seconds, strictly increasing
    joint_names: tuple[str, ...]
    q: np.ndarray  # (n, 7 + nj)
    v: np.ndarray | None  # (n, 6 + nj)
    a: np.ndarray | None  # (n, 6 + nj)
    tau: np.ndarray | None  # (n, 6 + nj)
    left: Wrench
    right: Wrench
    imu: Imu | None = None
    has_base_pose: bool = True
    meta: dict[str, str] = field(default_factory=dict)
    gait_events: GaitEvents | None = None  # events shipped with the recording (e.g. gaitEvents.yaml)
    extras: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)  # topic -> (t, values), as recorded
    gaps: tuple[tuple[float, float], ...] = ()  # (start, end) s of stretches without samples (interpolated over)
    warnings: tuple[str, ...] = ()  # what the reader found doubtful (gaps, metadata edited after recording)
    notes: tuple[str, ...] = ()  # what it noticed that does not touch the data (the conductor's lag)
    recorded_joints: tuple[str, ...] = ()  # every joint the recording names, the model's or not (() unknown)

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])
