"""The live tap of a recording trial: the monitored raw samples (foot wrenches, IMU, controller status) queued
from the link's threads, decoded on the runner's watch thread and fed to the trial monitor.

It keeps the last load and CoP of each foot for the live support margin (`conductor.run.live_metrics`), and
the robot stamps and receive times of what the current trial's monitor took (`intake_times`).
"""

from __future__ import annotations

import math
import queue
import time
from dataclasses import dataclass

from conductor.run.bag_writer import typestore
from conductor.run.cdr_fields import imu_fields, wrench_fields
from conductor.run.live_metrics import Point, foot_cop, support_margin, tilt_deg
from conductor.run.liveness import header_stamp_ns
from conductor.run.monitor import MonitorEvent, TrialMonitor
from conductor.run.session_events import IntakeTimes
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
        self._intake: _Intake | None = None
        self._drained_ns = 0  # when the samples being fed were taken from the queue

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
        self._drained_ns = time.time_ns()
        while True:
            try:
                out.append(self._queue.get_nowait())
            except queue.Empty:
                return out

    def feed(self, monitor: TrialMonitor, sample: Sample) -> list[MonitorEvent]:
        """Decode one sample into the monitor; its findings."""
        t = sample.t_ns / 1e9
        intake = self._intake_of(monitor)
        if sample.topic == STATUS:
            intake.status_received_ns = sample.t_ns
            return monitor.controller_status(t, sample.data)
        intake.took(sample, self._drained_ns)
        if sample.topic == self._imu:
            (qx, qy, qz, qw), (wx, wy, wz) = imu_fields(sample.data) or _imu_fallback(sample.data)
            return monitor.imu(t, tilt_deg(qx, qy, qz, qw) if (qx or qy or qz or qw) else 0.0,
                               math.sqrt(wx * wx + wy * wy + wz * wz))
        side = self._sides[sample.topic]
        force, torque = wrench_fields(sample.data) or _wrench_fallback(sample.data)
        cop = foot_cop(force, torque, self._wrench_specs[side].sole_offset)
        self._feet[side] = (force[2], cop)
        findings = monitor.wrench(side, t, force[2])
        if any(f.kind == "touch_down" for f in findings):
            intake.touchdown_received_ns = sample.t_ns
        return findings

    def _intake_of(self, monitor: TrialMonitor) -> _Intake:
        """The intake record of `monitor`'s trial (a new monitor is a new trial: a fresh record)."""
        if self._intake is None or self._intake.monitor is not monitor:
            self._intake = _Intake(monitor)
        return self._intake

    def intake_times(self, monitor: TrialMonitor) -> IntakeTimes | None:
        """The stamps and receive times of what `monitor` took, None before its first sample."""
        intake = self._intake
        return intake.times() if intake is not None and intake.monitor is monitor else None

    def support_margin(self) -> float | None:
        """The live CoP margin to the sole edge of the more loaded foot (`live_metrics.support_margin`)."""
        return support_margin(self._feet["left"], self._feet["right"], self._soles.left, self._soles.right)


class _Intake:
    """What one trial's monitor took: its first and newest robot stamps, the lag of the newest sample, and when
    the latest status and touch-down arrived (`session_events.IntakeTimes`)."""

    def __init__(self, monitor: TrialMonitor) -> None:
        self.monitor = monitor
        self.first_stamp_ns: int | None = None
        self.newest: Sample | None = None
        self.newest_taken_ns = 0
        self.status_received_ns: int | None = None
        self.touchdown_received_ns: int | None = None

    def took(self, sample: Sample, taken_ns: int) -> None:
        """A sensor sample was taken from the queue at `taken_ns` (its stamp is read only when asked for: this
        runs for every sample)."""
        if self.first_stamp_ns is None:
            self.first_stamp_ns = _stamp(sample)
        self.newest, self.newest_taken_ns = sample, taken_ns

    def times(self) -> IntakeTimes:
        newest = self.newest
        lag = 0.0 if newest is None else max(0.0, (self.newest_taken_ns - newest.t_ns) / 1e9)
        return IntakeTimes(self.first_stamp_ns, None if newest is None else _stamp(newest), lag,
                           self.status_received_ns, self.touchdown_received_ns, time.time_ns())


def _stamp(sample: Sample) -> int | None:
    """A sensor sample's header stamp, None when it has none (0: a robot that does not stamp)."""
    return header_stamp_ns(sample.data) or None if isinstance(sample.data, bytes) else None


def _imu_fallback(raw: bytes) -> tuple[tuple[float, float, float, float], tuple[float, float, float]]:
    """Orientation and rate through the full deserialiser (not little-endian CDR)."""
    msg = typestore().deserialize_cdr(raw, "sensor_msgs/msg/Imu")
    o, v = msg.orientation, msg.angular_velocity
    return (o.x, o.y, o.z, o.w), (v.x, v.y, v.z)


def _wrench_fallback(raw: bytes) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Force and torque through the full deserialiser (not little-endian CDR)."""
    w = typestore().deserialize_cdr(raw, "geometry_msgs/msg/WrenchStamped").wrench
    return (w.force.x, w.force.y, w.force.z), (w.torque.x, w.torque.y, w.torque.z)
