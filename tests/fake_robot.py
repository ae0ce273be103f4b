"""A tiny stand-in robot for link-level tests, run as its own process: `python tests/fake_robot.py --rate 500`.

It serves the walking-controller contract of conductor/run/walking.py (node `walking_controller`, parameters, Trigger
start/stop/reset, footsteps Path, String status) and publishes the four sensor topics at one rate. A walk is
`nsteps` alternating touch-downs (F_z 0 -> 400 N) `step_time / speed` apart; `--fall-after K` tips the IMU to 60
degrees after K steps and reports `fallen`; `--terse` replies only `ok` (a walk begun is then seen in the status
alone). On SIGINT/SIGTERM it writes the header stamps it published per
topic to `--stamps FILE` (JSON), so tests can count what a recording should hold.
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import threading
import time

import rclpy
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger

WEIGHT_N = 400.0


class FakeRobot(Node):
    """Publishes sensors on a fixed wall-clock grid and walks on command."""

    def __init__(self, args: argparse.Namespace) -> None:
        super().__init__("walking_controller")
        self.args = args
        self.declare_parameter("nsteps", 4)
        self.declare_parameter("step_length", 0.2)
        self.declare_parameter("step_time", 1.0)
        reliability = ReliabilityPolicy.BEST_EFFORT if args.best_effort else ReliabilityPolicy.RELIABLE
        qos = QoSProfile(depth=1000, reliability=reliability)
        self.pubs = {
            "/joint_states": self.create_publisher(JointState, "/joint_states", qos),
            "/left_ankle_ft": self.create_publisher(WrenchStamped, "/left_ankle_ft", qos),
            "/right_ankle_ft": self.create_publisher(WrenchStamped, "/right_ankle_ft", qos),
            "/base_imu": self.create_publisher(Imu, "/base_imu", qos),
        }
        self.status_pub = self.create_publisher(String, "/walking_controller/status", 10)
        self.create_service(Trigger, "/walking_controller/start", self.on_start)
        self.create_service(Trigger, "/walking_controller/stop", self.on_stop)
        self.create_service(Trigger, "/walking_controller/reset", self.on_reset)
        self.create_subscription(Path, "/walking_controller/footsteps", self.on_footsteps, 10)
        self.stamps: dict[str, list[int]] = {name: [] for name in self.pubs}
        self.lock = threading.Lock()
        self.status = "idle"
        self.walk_start = 0.0
        self.nsteps = 0
        self.step_time = 1.0
        self.tilt = 0.0
        self.calls: list[str] = []
        self.create_timer(0.05, self.publish_status)

    def publish_status(self) -> None:
        if not self.args.no_status:
            self.status_pub.publish(String(data=self.status))

    def begin_walk(self, nsteps: int, step_time: float) -> None:
        with self.lock:
            self.nsteps, self.step_time = nsteps, step_time / self.args.speed
            self.walk_start = time.monotonic()
            self.status = "walking"

    def on_start(self, _req, resp):
        self.calls.append("start")
        if self.status == "fallen":
            resp.success, resp.message = False, "robot has fallen; reset first"
            return resp
        self.begin_walk(int(self.get_parameter("nsteps").value), float(self.get_parameter("step_time").value))
        resp.success, resp.message = True, "ok" if self.args.terse else f"walking {self.nsteps} steps"
        return resp

    def on_footsteps(self, msg: Path) -> None:
        self.calls.append("footsteps:" + ",".join(p.header.frame_id for p in msg.poses))
        self.begin_walk(len(msg.poses), float(self.get_parameter("step_time").value))

    def on_stop(self, _req, resp):
        self.calls.append("stop")
        with self.lock:
            if self.status == "walking":
                self.status = "idle"
        resp.success, resp.message = True, "ok" if self.args.terse else "stopped"
        return resp

    def on_reset(self, _req, resp):
        self.calls.append("reset")
        with self.lock:
            self.status, self.tilt = "idle", 0.0
        resp.success, resp.message = True, "ok" if self.args.terse else "standing at the start line"
        return resp

    def feet_forces(self, now: float) -> tuple[float, float]:
        """(left, right) F_z: both feet loaded at rest; while walking one foot swings in each step's first half."""
        with self.lock:
            if self.status != "walking":
                return (WEIGHT_N / 2, WEIGHT_N / 2) if self.tilt == 0 else (0.0, 0.0)
            k, phase = divmod((now - self.walk_start) / self.step_time, 1.0)
            if self.args.fall_after is not None and k >= self.args.fall_after:
                self.status, self.tilt = "fallen", math.radians(60)
                return 0.0, 0.0
            if k >= self.nsteps:
                self.status = "done"
                return WEIGHT_N / 2, WEIGHT_N / 2
            swing_right = int(k) % 2 == 0
            if phase < 0.5:
                return (WEIGHT_N, 0.0) if swing_right else (0.0, WEIGHT_N)
            return WEIGHT_N / 2, WEIGHT_N / 2

    def publish_loop(self, stop: threading.Event) -> None:
        """Publish every topic at --rate on a wall-clock grid, catching up after a stall."""
        period = 1.0 / self.args.rate
        js = JointState(name=[f"j{i}" for i in range(12)], position=[0.0] * 12, velocity=[0.0] * 12)
        left, right, imu = WrenchStamped(), WrenchStamped(), Imu()
        left.header.frame_id, right.header.frame_id, imu.header.frame_id = "l_ft", "r_ft", "base_link"
        next_t = time.monotonic()
        while not stop.is_set() and rclpy.ok():
            now = time.monotonic()
            if now < next_t:
                time.sleep(min(next_t - now, 0.002))
                continue
            next_t += period
            stamp_ns = time.time_ns()
            stamp = rclpy.time.Time(nanoseconds=stamp_ns).to_msg()
            fl, fr = self.feet_forces(now)
            left.wrench.force.z, right.wrench.force.z = fl, fr
            imu.orientation.x, imu.orientation.w = math.sin(self.tilt / 2), math.cos(self.tilt / 2)
            for name, msg in (("/joint_states", js), ("/left_ankle_ft", left), ("/right_ankle_ft", right),
                              ("/base_imu", imu)):
                msg.header.stamp = stamp
                self.pubs[name].publish(msg)
                self.stamps[name].append(stamp_ns)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rate", type=float, default=200.0, help="sensor rate, Hz, every topic")
    parser.add_argument("--speed", type=float, default=1.0, help="walk speed factor")
    parser.add_argument("--fall-after", type=int, default=None, help="tip over after this many steps")
    parser.add_argument("--no-status", action="store_true", help="publish no controller status")
    parser.add_argument("--best-effort", action="store_true", help="offer the sensors best-effort only")
    parser.add_argument("--terse", action="store_true", help="reply only 'ok' to start, stop and reset")
    parser.add_argument("--stamps", default=None, help="write published header stamps here on exit")
    args = parser.parse_args(argv)
    rclpy.init()
    node = FakeRobot(args)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    publisher = threading.Thread(target=node.publish_loop, args=(stop,), daemon=True)
    publisher.start()
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    print("fake robot ready", flush=True)
    while not stop.is_set():
        executor.spin_once(timeout_sec=0.05)
    publisher.join(timeout=2)
    if args.stamps:
        with open(args.stamps, "w", encoding="utf-8") as fh:
            json.dump({"stamps": node.stamps, "calls": node.calls}, fh)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
