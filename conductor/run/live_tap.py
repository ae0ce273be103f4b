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
        store = typestore()
        if sample.topic == self._imu:
            msg = store.deserialize_cdr(sample.data, "sensor_msgs/msg/Imu")
            q, w = msg.orientation, msg.angular_velocity
            return monitor.imu(t, tilt_deg(q.x, q.y, q.z, q.w) if (q.x or q.y or q.z or q.w) else 0.0,
                               math.sqrt(w.x * w.x + w.y * w.y + w.z * w.z))
        side = self._sides[sample.topic]
        msg = store.deserialize_cdr(sample.data, "geometry_msgs/msg/WrenchStamped")
        f, tq = msg.wrench.force, msg.wrench.torque
        cop = foot_cop((f.x, f.y, f.z), (tq.x, tq.y, tq.z), self._wrench_specs[side].sole_offset)
        self._feet[side] = (f.z, cop)
        return monitor.wrench(side, t, f.z)

    def support_margin(self) -> float | None:
        """The live CoP margin to the sole edge of the more loaded foot (`live_metrics.support_margin`)."""
        return support_margin(self._feet["left"], self._feet["right"], self._soles.left, self._soles.right)
