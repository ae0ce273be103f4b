"""The sim's parameters, taken from a robot config (`sim:` section, topics, controller, soles, leg length).

A flat frozen dataclass so that the pure gait and sensor code depends on numbers, not on the config schema.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robot_config.loader import LoadedConfig


class SimConfigError(ValueError):
    """A robot config the sim cannot run; the message names the file and the key."""


@dataclass(frozen=True)
class NoiseStd:
    """Sensor noise standard deviations (SI units)."""

    joint_position: float = 1e-4
    joint_velocity: float = 1e-3
    force: float = 0.5
    torque: float = 0.05
    gyro: float = 1e-3
    accel: float = 1e-2


@dataclass(frozen=True)
class Topics:
    """Names and frames of everything the sim publishes and serves."""

    joint_states: str = "/joint_states"
    left_wrench: str = "/left_ankle_ft"
    right_wrench: str = "/right_ankle_ft"
    left_sensor_frame: str = "left_ankle_ft_link"
    right_sensor_frame: str = "right_ankle_ft_link"
    imu: str = "/base_imu"
    imu_frame: str = "base_link"
    start: str = "/walking_controller/start"
    stop: str = "/walking_controller/stop"
    reset: str = "/walking_controller/reset"
    footsteps: str = "/walking_controller/footsteps"
    status: str = "/walking_controller/status"


@dataclass(frozen=True)
class SimParams:
    """Everything the simulated robot needs besides its model."""

    leg_length: float = 0.86
    gravity: float = 9.81
    step_width: float = 0.15
    left_polygon: tuple[tuple[float, float], ...] = ((-0.09, -0.06), (0.12, -0.06), (0.12, 0.08), (-0.09, 0.08))
    right_polygon: tuple[tuple[float, float], ...] = ((-0.09, -0.08), (0.12, -0.08), (0.12, 0.06), (-0.09, 0.06))
    capability: float = 0.38
    fall_steepness: float = 60.0
    seed: int = 0
    rate_joint_states: float = 500.0
    rate_wrench: float = 1000.0
    rate_imu: float = 500.0
    noise: NoiseStd = field(default_factory=NoiseStd)
    ground_truth: bool = True
    wrench_sensor_height: float = 0.04
    double_support_ratio: float = 0.25
    swing_height_ratio: float = 0.07
    default_step_time: float = 1.0
    topics: Topics = field(default_factory=Topics)

    @property
    def base_rate(self) -> float:
        """The rate of the precomputed trajectory grid: the fastest sensor."""
        return max(self.rate_joint_states, self.rate_wrench, self.rate_imu)

    def decimation(self, rate: float) -> int:
        """Every how many grid samples a sensor of `rate` publishes."""
        return int(round(self.base_rate / rate))

    def checked(self, where: str = "sim") -> SimParams:
        """Self, after checking that every rate divides the fastest one."""
        for name, rate in (("joint_states", self.rate_joint_states), ("wrench", self.rate_wrench),
                           ("imu", self.rate_imu)):
            k = self.base_rate / rate
            if abs(k - round(k)) > 1e-9:
                raise SimConfigError(
                    f"{where}: sim.rates.{name} = {rate} Hz must divide the fastest rate {self.base_rate} Hz"
                )
        return self

    def polygon(self, side: int) -> np.ndarray:
        """Sole polygon (k, 2) of foot `side` (0 left, 1 right) in its sole frame."""
        return np.asarray(self.left_polygon if side == 0 else self.right_polygon, dtype=float)


def params_from_config(loaded: LoadedConfig) -> SimParams:
    """SimParams from a loaded robot config; a config without a `sim:` section is refused."""
    cfg = loaded.config
    sim = cfg.sim
    if sim is None:
        raise SimConfigError(f"{loaded.path}: sim: missing (this robot config is not a simulated robot)")
    t = cfg.topics
    c = cfg.controller
    for key, offset in (("topics.left_wrench.sole_offset", t.left_wrench.sole_offset),
                        ("topics.right_wrench.sole_offset", t.right_wrench.sole_offset)):
        if abs(offset[0]) > 1e-9 or abs(offset[1]) > 1e-9 or abs(offset[2] - sim.wrench_sensor_height) > 1e-6:
            raise SimConfigError(
                f"{loaded.path}: {key}: expected (0, 0, sim.wrench_sensor_height = {sim.wrench_sensor_height}),"
                f" got {tuple(offset)}"
            )
    topics = Topics(
        joint_states=t.joint_states.name,
        left_wrench=t.left_wrench.name,
        right_wrench=t.right_wrench.name,
        left_sensor_frame=t.left_wrench.sensor_frame,
        right_sensor_frame=t.right_wrench.sensor_frame,
        imu=t.imu.name,
        imu_frame=t.imu.frame,
        start=c.start_service,
        stop=c.stop_service,
        reset=c.reset_service or f"{c.node}/reset",
        footsteps=c.footsteps_topic,
        status=c.status_topic or f"{c.node}/status",
    )
    n = sim.noise
    params = SimParams(
        leg_length=cfg.leg_length,
        gravity=cfg.gravity,
        step_width=c.step_width,
        left_polygon=tuple(tuple(p) for p in cfg.sole.left),
        right_polygon=tuple(tuple(p) for p in cfg.sole.right),
        capability=sim.capability,
        fall_steepness=sim.fall_steepness,
        seed=sim.seed,
        rate_joint_states=sim.rates.joint_states,
        rate_wrench=sim.rates.wrench,
        rate_imu=sim.rates.imu,
        noise=NoiseStd(n.joint_position, n.joint_velocity, n.force, n.torque, n.gyro, n.accel),
        ground_truth=sim.ground_truth,
        wrench_sensor_height=sim.wrench_sensor_height,
        default_step_time=cfg.step_time(cfg.protocol.start_ratio),
        topics=topics,
    )
    return params.checked(f"{loaded.path}")
