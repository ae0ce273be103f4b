"""Test helpers for the simulated robot: run `python -m sim` as a child process and listen to it over DDS.

`sim_config` writes a variant of a shipped robot config (other rates, capability, seed) to a temp dir;
`start_sim` starts the sim with the conductor's `SimProcess` on a private ROS domain; `SimListener` records every sensor and ground-truth topic with its
header stamp, calls the Trigger services and sets the walking parameters.
"""

from __future__ import annotations

import os
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from conductor.run.sim_process import SimProcess
from testkit.ros_domains import private_domain

REPO = Path(__file__).resolve().parent.parent
CONFIGS = REPO / "configs" / "robots"


def sim_config(tmp: Path, base: str = "sim-reemc", **sim: object) -> Path:
    """A copy of `configs/robots/<base>.yaml` with the `sim:` keys in `sim` replaced; returns its path."""
    data = yaml.safe_load((CONFIGS / f"{base}.yaml").read_text())
    data["model"]["file"] = str((CONFIGS / data["model"]["file"]).resolve())
    data["sim"].update(sim)
    path = tmp / f"{base}-test.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


STOP_GRACE_S = 20.0
"""How long a test sim gets to exit on SIGINT (a busy machine slows its shutdown) before SIGTERM."""


def start_sim(config: Path, env: dict[str, str], speed: float = 4.0, seed: int | None = None,
              domain: int | None = None, log_path: Path | None = None, args: tuple[str, ...] = ()) -> SimProcess:
    """`python -m sim --robot CONFIG --speed F` started on ROS domain `domain` (a private one by default),
    logging to `log_path` (a temp file by default): the conductor's own `SimProcess`."""
    env = dict(env, ROS_DOMAIN_ID=str(private_domain() if domain is None else domain))
    if log_path is None:
        log_path = Path(tempfile.mkdtemp(prefix="i3sa-sim-")) / "sim.log"
    extra = (("--seed", str(seed)) if seed is not None else ()) + tuple(args)
    return SimProcess(config, speed, extra, env=env, log_path=log_path).start()


def ready(proc: SimProcess, timeout: float = 60.0) -> None:
    """Wait for the sim's ready line; fail with its log."""
    problem = proc.wait_ready(timeout)
    if problem is not None:
        proc.stop()
        raise RuntimeError(f"sim did not start ({problem}):\n" + "\n".join(proc.lines()))


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process `pid` so far, from /proc/<pid>/stat."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def walk_parameters(nsteps: int, step_length: float, step_time: float) -> list:
    """The controller's walking parameters as rcl_interfaces/Parameter messages (for SetParameters)."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue

    return [
        Parameter(name="nsteps", value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=nsteps)),
        Parameter(name="step_length", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                           double_value=step_length)),
        Parameter(name="step_time", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                         double_value=step_time)),
    ]


@dataclass
class Recording:
    """Messages of one topic: header stamps (ns) and one row of numbers per message."""

    stamps: list[int] = field(default_factory=list)
    rows: list[list[float]] = field(default_factory=list)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(stamps, rows) as arrays."""
        return np.asarray(self.stamps, dtype=np.int64), np.asarray(self.rows, dtype=float)


def _ns(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


class SimListener:
    """An rclpy node in the test process with its own context on `domain`, spun by a background thread.

    With `sensors=False` it only follows the status (for CPU measurements of the sim alone).
    """

    def __init__(self, domain: int, sensors: bool = True) -> None:
        import rclpy
        from geometry_msgs.msg import PointStamped, WrenchStamped
        from nav_msgs.msg import Odometry
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from sensor_msgs.msg import Imu, JointState
        from std_msgs.msg import String

        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("sim_test_listener", context=self.context)
        self.lock = threading.Lock()
        self.rec: dict[str, Recording] = {}
        self.joint_names: list[str] = []
        self.statuses: list[tuple[float, str]] = []
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)

        def keep(topic: str, row_of):
            self.rec[topic] = Recording()

            def cb(msg) -> None:
                with self.lock:
                    r = self.rec[topic]
                    r.stamps.append(_ns(msg.header))
                    r.rows.append(row_of(msg))
            return cb

        def js_row(m) -> list[float]:
            if not self.joint_names:
                self.joint_names = list(m.name)
            return list(m.position) + list(m.velocity)

        def wrench_row(m) -> list[float]:
            f, t = m.wrench.force, m.wrench.torque
            return [f.x, f.y, f.z, t.x, t.y, t.z]

        def imu_row(m) -> list[float]:
            o, w, a = m.orientation, m.angular_velocity, m.linear_acceleration
            return [o.x, o.y, o.z, o.w, w.x, w.y, w.z, a.x, a.y, a.z]

        def point_row(m) -> list[float]:
            return [m.point.x, m.point.y, m.point.z]

        def odom_row(m) -> list[float]:
            p, o = m.pose.pose.position, m.pose.pose.orientation
            v, w = m.twist.twist.linear, m.twist.twist.angular
            return [p.x, p.y, p.z, o.x, o.y, o.z, o.w, v.x, v.y, v.z, w.x, w.y, w.z]

        self.frames: dict[str, str] = {}

        def framed(topic: str, row_of):
            inner = keep(topic, row_of)

            def cb(msg) -> None:
                self.frames[topic] = msg.header.frame_id
                inner(msg)
            return cb

        n = self.node
        topics = [
            (JointState, "/joint_states", keep("/joint_states", js_row)),
            (WrenchStamped, "/left_ankle_ft", framed("/left_ankle_ft", wrench_row)),
            (WrenchStamped, "/right_ankle_ft", framed("/right_ankle_ft", wrench_row)),
            (Imu, "/base_imu", framed("/base_imu", imu_row)),
            (PointStamped, "/sim/ground_truth/com", keep("/sim/ground_truth/com", point_row)),
            (PointStamped, "/sim/ground_truth/cop", keep("/sim/ground_truth/cop", point_row)),
            (Odometry, "/sim/ground_truth/base", keep("/sim/ground_truth/base", odom_row)),
        ]
        for msg_type, topic, cb in topics if sensors else []:
            n.create_subscription(msg_type, topic, cb, qos)
        n.create_subscription(String, "/walking_controller/status", self._on_status, latched)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(n)
        self._running = True
        self._spinner = threading.Thread(target=self._spin, daemon=True)
        self._spinner.start()

    def _spin(self) -> None:
        while self._running:
            self.executor.spin_once(timeout_sec=0.02)

    def _on_status(self, msg) -> None:
        with self.lock:
            if not self.statuses or self.statuses[-1][1] != msg.data:
                self.statuses.append((time.monotonic(), msg.data))

    @property
    def status(self) -> str | None:
        """The last status heard."""
        with self.lock:
            return self.statuses[-1][1] if self.statuses else None

    def wait_for(self, predicate, timeout: float, what: str) -> None:
        """Poll `predicate()` until true; fail with `what` after `timeout` s."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return
            time.sleep(0.02)
        raise AssertionError(f"timed out after {timeout} s waiting for {what} (status {self.status})")

    def check_alone(self, timeout: float = 10.0) -> None:
        """Fail clearly when another sim publishes on this domain too (its messages would mix with ours)."""
        self.wait_for(lambda: self.node.count_publishers("/joint_states") >= 1, timeout, "the sim's joint states")
        time.sleep(0.5)
        count = self.node.count_publishers("/joint_states")
        assert count == 1, f"{count} publishers of /joint_states on this ROS domain: another sim is running"

    def wait_status(self, status: str, timeout: float = 60.0) -> None:
        """Wait until the last status heard is `status`."""
        self.wait_for(lambda: self.status == status, timeout, f"status {status!r}")

    def latest_stamp(self, topic: str) -> int:
        """Stamp (ns) of the last message heard on `topic`, 0 before any."""
        with self.lock:
            r = self.rec[topic]
            return r.stamps[-1] if r.stamps else 0

    def trigger(self, service: str, timeout: float = 30.0):
        """Call a std_srvs/Trigger service; returns the response."""
        from std_srvs.srv import Trigger

        client = self.node.create_client(Trigger, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise AssertionError(f"service {service} not available")
            future = client.call_async(Trigger.Request())
            self.wait_for(future.done, timeout, f"the reply of {service}")
            return future.result()
        finally:
            self.node.destroy_client(client)

    def set_walk(self, nsteps: int, step_length: float, step_time: float, timeout: float = 30.0) -> None:
        """Set nsteps/step_length/step_time on /walking_controller through rcl_interfaces SetParameters."""
        from rcl_interfaces.srv import SetParameters

        client = self.node.create_client(SetParameters, "/walking_controller/set_parameters")
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise AssertionError("/walking_controller/set_parameters not available")
            req = SetParameters.Request(parameters=walk_parameters(nsteps, step_length, step_time))
            future = client.call_async(req)
            self.wait_for(future.done, timeout, "set_parameters")
            results = future.result().results
            assert all(r.successful for r in results), [r.reason for r in results]
        finally:
            self.node.destroy_client(client)

    def publish_footsteps(self, steps: list[tuple[str, float, float]]) -> None:
        """Publish a nav_msgs/Path footstep plan: (side, x, y) per step, side `left`/`right`."""
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Path as PathMsg

        pub = self.node.create_publisher(PathMsg, "/walking_controller/footsteps", 10)
        self.wait_for(lambda: pub.get_subscription_count() > 0, 30.0, "the footsteps subscriber")
        msg = PathMsg()
        msg.header.frame_id = "world"
        for side, x, y in steps:
            pose = PoseStamped()
            pose.header.frame_id = side
            pose.pose.position.x, pose.pose.position.y = x, y
            pose.pose.orientation.w = 1.0
            msg.poses.append(pose)
        pub.publish(msg)

    def snapshot(self, topic: str, since: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(stamps, rows) of a topic, from stamp `since` on."""
        with self.lock:
            stamps, rows = self.rec[topic].arrays()
        keep = stamps >= since
        return stamps[keep], rows[keep]

    def close(self) -> None:
        """Stop spinning and shut the listener's context down."""
        self._running = False
        self._spinner.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


class StampListener:
    """Raw subscriptions to some sensor topics recording only their header stamps (parsed from the CDR
    bytes, as the recorder does), how far any stamp was ahead of the wall clock when it arrived (`lead_ns`),
    plus the status and the real-time-factor reports; spun by a thread."""

    TYPES = {"/joint_states": ("sensor_msgs.msg", "JointState"), "/base_imu": ("sensor_msgs.msg", "Imu"),
             "/left_ankle_ft": ("geometry_msgs.msg", "WrenchStamped"),
             "/right_ankle_ft": ("geometry_msgs.msg", "WrenchStamped"),
             "/sim/ground_truth/base": ("nav_msgs.msg", "Odometry")}

    def __init__(self, domain: int, topics: tuple[str, ...]) -> None:
        import importlib

        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from std_msgs.msg import Float64MultiArray, String

        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("sim_stamp_listener", context=self.context)
        self.lock = threading.Lock()
        self.stamps: dict[str, list[int]] = {t: [] for t in topics}
        self.lead_ns = -(1 << 62)
        self.statuses: list[str] = []
        self.rtf: list[tuple[float, float]] = []
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for topic in topics:
            module, name = self.TYPES[topic]
            msg_type = getattr(importlib.import_module(module), name)
            self.node.create_subscription(msg_type, topic, self._keep(topic), qos, raw=True)
        self.node.create_subscription(String, "/walking_controller/status", self._on_status, latched)
        self.node.create_subscription(Float64MultiArray, "/walking_controller/real_time_factor", self._on_rtf,
                                      latched)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._spinner = threading.Thread(target=self._spin, daemon=True)
        self._spinner.start()

    def _keep(self, topic: str):
        out = self.stamps[topic]

        def cb(raw: bytes) -> None:
            now = time.time_ns()
            sec, nsec = np.frombuffer(raw, dtype="<i4", count=2, offset=4)
            stamp = int(sec) * 1_000_000_000 + int(nsec)
            out.append(stamp)
            self.lead_ns = max(self.lead_ns, stamp - now)
        return cb

    def _on_status(self, msg) -> None:
        with self.lock:
            if not self.statuses or self.statuses[-1] != msg.data:
                self.statuses.append(msg.data)

    def _on_rtf(self, msg) -> None:
        with self.lock:
            self.rtf.append((float(msg.data[0]), float(msg.data[1])))

    def _spin(self) -> None:
        while self._running:
            self.executor.spin_once(timeout_sec=0.02)

    @property
    def status(self) -> str | None:
        """The last status heard."""
        with self.lock:
            return self.statuses[-1] if self.statuses else None

    def close(self) -> None:
        """Stop spinning and shut the listener's context down."""
        self._running = False
        self._spinner.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()
