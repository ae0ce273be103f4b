"""Streaming a precomputed trial: the sim clock, which grid samples are due, and the sensor noise.

Sim time runs `speed` times faster than the wall clock, less what it slipped when the CPU could not keep up;
sample g of the sensor grid has the stamp epoch + g / base_rate (integer nanoseconds), whatever the speed.
Noise is seeded and drawn per batch.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from sim.params import NoiseStd
from sim.trajectory import Trial


class SimClock:
    """Maps the wall clock to sensor-grid sample indices."""

    def __init__(self, base_rate: float, speed: float, epoch_ns: int | None = None,
                 wall: float | None = None) -> None:
        if speed <= 0:
            raise ValueError(f"speed must be positive, got {speed}")
        self.base_rate = base_rate
        self.speed = speed
        self.epoch_ns = time.time_ns() if epoch_ns is None else epoch_ns
        self.wall0 = time.monotonic() if wall is None else wall
        self.lag = 0

    def index_at(self, wall: float) -> int:
        """The last grid index whose sim time has been reached at monotonic time `wall`."""
        return int(np.floor((wall - self.wall0) * self.speed * self.base_rate)) - self.lag

    def now_index(self) -> int:
        """The last grid index reached now."""
        return self.index_at(time.monotonic())

    def slip(self, samples: int) -> None:
        """Let the sim clock fall `samples` grid samples behind: sim time stops trying to catch them up."""
        self.lag += samples

    def stamp_ns(self, index: np.ndarray | int) -> np.ndarray:
        """Stamps (ns) of grid indices."""
        return self.epoch_ns + np.round(np.asarray(index, dtype=np.int64) * (1e9 / self.base_rate)).astype(np.int64)


def due(first: int, last: int, decimation: int) -> np.ndarray:
    """Grid indices in [first, last] at which a sensor publishing every `decimation` samples is due."""
    start = -(-first // decimation) * decimation
    return np.arange(start, last + 1, decimation, dtype=np.int64)


@dataclass(frozen=True, eq=False)
class Samples:
    """Sensor values at some grid indices, noise added (ground-truth fields stay exact)."""

    index: np.ndarray
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    wrench: np.ndarray
    imu_quat: np.ndarray
    imu_gyro: np.ndarray
    imu_acc: np.ndarray
    base_pos: np.ndarray
    base_vel_body: np.ndarray
    base_omega_body: np.ndarray
    com: np.ndarray
    cop: np.ndarray


def take(trial: Trial, rows: np.ndarray, index: np.ndarray, noise: NoiseStd, rng: np.random.Generator) -> Samples:
    """The trial's samples at `rows` (published at grid `index`), with seeded Gaussian sensor noise."""
    n = len(rows)
    q = trial.q[rows]
    jp = q[:, 7:] + rng.normal(0.0, noise.joint_position, (n, q.shape[1] - 7)) if noise.joint_position else q[:, 7:]
    jv = trial.joint_vel[rows]
    if noise.joint_velocity:
        jv = jv + rng.normal(0.0, noise.joint_velocity, jv.shape)
    w = trial.wrench[:, rows].copy()
    if noise.force:
        w[:, :, :3] += rng.normal(0.0, noise.force, (2, n, 3))
    if noise.torque:
        w[:, :, 3:] += rng.normal(0.0, noise.torque, (2, n, 3))
    gyro = trial.imu_gyro[rows] + (rng.normal(0.0, noise.gyro, (n, 3)) if noise.gyro else 0.0)
    acc = trial.imu_acc[rows] + (rng.normal(0.0, noise.accel, (n, 3)) if noise.accel else 0.0)
    quat = q[:, 3:7]
    rot = quat_to_matrix(quat)
    rt = np.transpose(rot, (0, 2, 1))
    vel_body = np.einsum("nij,nj->ni", rt, trial.base_vel[rows])
    omega_body = np.einsum("nij,nj->ni", rt, trial.base_omega[rows])
    return Samples(index, jp, jv, w, quat, gyro, acc, q[:, :3], vel_body, omega_body, trial.com[rows],
                   trial.cop[rows])


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4) in x, y, z, w order."""
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=1)
