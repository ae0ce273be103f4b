"""The live tap of a recording trial: the monitored raw samples (foot wrenches, IMU, controller status) queued
from the link's threads, decoded on the runner's watch thread and fed to the trial monitor.

It keeps the last load and CoP of each foot for the live support margin (`conductor.run.live_metrics`).
"""

from __future__ import annotations

import math
import queue
import time
from dataclasses import dataclass

from conductor.run.bag_writer import typestore
from conductor.run.cdr_fields import imu_fields, wrench_fields
from conductor.run.live_metrics import Point, foot_cop, support_margin, tilt_deg
from conductor.run.monitor import MonitorEvent, TrialMonitor
from robot_config.schema import RobotConfig

STATUS = "status"
"""The tap's name for controller status samples (which come as text, not CDR)."""


@dataclass(frozen=True)
class Sample:
    """One queued sample: its topic (or `STATUS`), receive time (ns) and raw CDR bytes (or the status text)."""

    topic: str
    t_ns: int
    data: bytes | str


class LiveTap:
    """Queues the monitored samples (any thread) and decodes them into the monitor (the watch thread)."""

    def __init__(self, config: RobotConfig) -> None:
        topics = config.topics
        self._sides = {topics.left_wrench.name: "left", topics.right_wrench.name: "right"}
        self._wrench_specs = {"left": topics.left_wrench, "right": topics.right_wrench}
        self._imu = topics.imu.name
        self._soles = config.sole
        self._queue: queue.SimpleQueue[Sample] = queue.SimpleQueue()
        self._feet: dict[str, tuple[float, Point | None]] = {"left": (0.0, None), "right": (0.0, None)}

    def put(self, topic: str, t_ns: int, raw: bytes) -> None:
        """Queue a recorded message if the monitor reads its topic (the link's thread: only enqueues)."""
        if topic in self._sides or topic == self._imu:
            self._queue.put(Sample(topic, t_ns, raw))

    def put_status(self, status: str) -> None:
        """Queue a controller status, stamped now."""
        self._queue.put(Sample(STATUS, time.time_ns(), status))

    def drain(self, timeout: float) -> list[Sample]:
        """Every queued sample, oldest first, after waiting up to `timeout` seconds for the first."""
        try:
            out = [self._queue.get(timeout=timeout)]
        except queue.Empty:
            return []
        while True:
            try:
                out.append(self._queue.get_nowait())
            except queue.Empty:
                return out

    def feed(self, monitor: TrialMonitor, sample: Sample) -> list[MonitorEvent]:
        """Decode one sample into the monitor; its findings."""
        t = sample.t_ns / 1e9
        if sample.topic == STATUS:
            return monitor.controller_status(t, sample.data)
        if sample.topic == self._imu:
            (qx, qy, qz, qw), (wx, wy, wz) = imu_fields(sample.data) or _imu_fallback(sample.data)
            return monitor.imu(t, tilt_deg(qx, qy, qz, qw) if (qx or qy or qz or qw) else 0.0,
                               math.sqrt(wx * wx + wy * wy + wz * wz))
        side = self._sides[sample.topic]
        force, torque = wrench_fields(sample.data) or _wrench_fallback(sample.data)
        cop = foot_cop(force, torque, self._wrench_specs[side].sole_offset)
        self._feet[side] = (force[2], cop)
        return monitor.wrench(side, t, force[2])

    def support_margin(self) -> float | None:
        """The live CoP margin to the sole edge of the more loaded foot (`live_metrics.support_margin`)."""
        return support_margin(self._feet["left"], self._feet["right"], self._soles.left, self._soles.right)


def _imu_fallback(raw: bytes) -> tuple[tuple[float, float, float, float], tuple[float, float, float]]:
    """Orientation and rate through the full deserialiser (not little-endian CDR)."""
    msg = typestore().deserialize_cdr(raw, "sensor_msgs/msg/Imu")
    o, v = msg.orientation, msg.angular_velocity
    return (o.x, o.y, o.z, o.w), (v.x, v.y, v.z)


def _wrench_fallback(raw: bytes) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Force and torque through the full deserialiser (not little-endian CDR)."""
    w = typestore().deserialize_cdr(raw, "geometry_msgs/msg/WrenchStamped").wrench
    return (w.force.x, w.force.y, w.force.z), (w.torque.x, w.torque.y, w.torque.z)
