"""Clients of a running sim for the benchmark: a recorder-like raw listener, and a command-latency prober.

`RawListener` subscribes with `raw=True` to every topic the sim publishes (what the conductor's recorder
does: bytes in, nothing deserialised), counts messages and keeps the real-time-factor reports and status.
`python -m benchmarks.sim_client ROUNDS` runs in its own process, calls start/stop/reset ROUNDS times and
prints, per command, the round trips and the sim's answer times in ms as JSON on stdout. The answer time is
from the request being sent to the sim writing its reply (the reply's DDS source timestamp, on this machine's
clock): how long the sim took to answer, without the time the reply then took to reach this process.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from dataclasses import dataclass

SENSOR_TOPICS = {
    "/joint_states": "sensor_msgs.msg:JointState",
    "/left_ankle_ft": "geometry_msgs.msg:WrenchStamped",
    "/right_ankle_ft": "geometry_msgs.msg:WrenchStamped",
    "/base_imu": "sensor_msgs.msg:Imu",
    "/sim/ground_truth/com": "geometry_msgs.msg:PointStamped",
    "/sim/ground_truth/cop": "geometry_msgs.msg:PointStamped",
    "/sim/ground_truth/base": "nav_msgs.msg:Odometry",
}
NODE = "/walking_controller"


def _type(spec: str):
    import importlib

    module, name = spec.split(":")
    return getattr(importlib.import_module(module), name)


def trigger_client(node, clients: dict[str, object], service: str, timeout: float):
    """The Trigger client of `service` on `node`, made once (kept in `clients`) and matched with its server."""
    from std_srvs.srv import Trigger

    client = clients.get(service)
    if client is None:
        client = clients[service] = node.create_client(Trigger, service)
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {service} not available")
        time.sleep(0.5)  # the server may not have matched this client's reply reader yet: a first reply can be lost
    return client


class RawListener:
    """A spinning rclpy node on `domain`: raw subscriptions to every sensor (optional), status and RTF."""

    def __init__(self, domain: int, sensors: bool = True, name: str = "sim_bench_listener") -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from std_msgs.msg import Float64MultiArray, String

        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.count = 0
        self.rtf: list[tuple[float, float, float]] = []
        self.status: str | None = None
        self.clients: dict[str, object] = {}
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for topic, spec in SENSOR_TOPICS.items() if sensors else ():
            self.node.create_subscription(_type(spec), topic, self._on_raw, qos, raw=True)
        self.node.create_subscription(String, NODE + "/status", self._on_status, latched)
        self.node.create_subscription(Float64MultiArray, NODE + "/real_time_factor", self._on_rtf, latched)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self._running:
            self.executor.spin_once(timeout_sec=0.05)

    def _on_raw(self, data: bytes) -> None:
        self.count += 1

    def _on_status(self, msg) -> None:
        self.status = msg.data

    def _on_rtf(self, msg) -> None:
        values = list(msg.data)
        self.rtf.append((time.monotonic(), float(values[0]), float(values[1])))

    def wait_for(self, predicate, timeout: float, what: str) -> None:
        """Poll `predicate()` until true; raise with `what` after `timeout` s."""
        end = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > end:
                raise TimeoutError(f"timed out waiting for {what} (status {self.status})")
            time.sleep(0.01)

    def trigger(self, service: str, timeout: float = 30.0) -> tuple[bool, str, float]:
        """Call a Trigger service (its client made once and kept): (success, message, round trip in s)."""
        from std_srvs.srv import Trigger

        client = trigger_client(self.node, self.clients, service, timeout)
        t0 = time.perf_counter()
        future = client.call_async(Trigger.Request())
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            raise TimeoutError(f"no reply from {service}")
        elapsed = time.perf_counter() - t0
        reply = future.result()
        return reply.success, reply.message, elapsed

    def set_walk(self, nsteps: int, step_length: float, step_time: float = 1.0) -> None:
        """Set the walking parameters on the controller (SetParameters)."""
        from rcl_interfaces.srv import SetParameters

        from testkit.sim_process import walk_parameters

        client = self.node.create_client(SetParameters, NODE + "/set_parameters")
        try:
            client.wait_for_service(timeout_sec=30.0)
            req = SetParameters.Request(parameters=walk_parameters(nsteps, step_length, step_time))
            future = client.call_async(req)
            self.wait_for(future.done, 30.0, "set_parameters")
        finally:
            self.node.destroy_client(client)

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


@dataclass(frozen=True)
class Timed:
    """One Trigger call: the reply, the round trip and the sim's answer time (request sent -> reply written), s."""

    success: bool
    message: str
    round_trip: float
    answer: float


class TimedCaller:
    """Trigger calls that read the reply's DDS header: a node of its own, not spun, polling for the reply."""

    POLL = 0.0005

    def __init__(self, listener: RawListener, name: str = "sim_bench_timed") -> None:
        import rclpy

        self.node = rclpy.create_node(name, context=listener.context)
        self.clients: dict[str, object] = {}

    def call(self, service: str, timeout: float = 30.0) -> Timed:
        """Call `service` once and wait up to `timeout` s for its reply."""
        from std_srvs.srv import Trigger

        client = trigger_client(self.node, self.clients, service, timeout)
        sent_ns, t0 = time.time_ns(), time.perf_counter()
        with client.handle:
            sequence = client.handle.send_request(Trigger.Request())
        while time.perf_counter() - t0 < timeout:
            with client.handle:
                header, reply = client.handle.take_response(Trigger.Response)
            if header is not None and header.request_id.sequence_number == sequence:
                round_trip = time.perf_counter() - t0
                return Timed(reply.success, reply.message, round_trip, (header.source_timestamp - sent_ns) / 1e9)
            time.sleep(self.POLL)
        raise TimeoutError(f"no reply from {service}")

    def close(self) -> None:
        """Destroy the node (before the listener's context is shut down)."""
        self.node.destroy_node()


def command_rounds(domain: int, rounds: int) -> dict[str, dict[str, list[float]]]:
    """Round trips and answer times (ms) of start / stop / reset, `rounds` each: start (plans), stop (cancels),
    reset (idle)."""
    from sim.node import MOVING

    client = RawListener(domain, sensors=False, name="sim_bench_commands")
    caller = TimedCaller(client)
    out: dict[str, dict[str, list[float]]] = {n: {"round_trip": [], "answer": []} for n in ("start", "stop", "reset")}
    try:
        client.wait_for(lambda: client.status is not None, 30.0, "the sim's status")
        client.set_walk(10, 0.2)
        for _ in range(rounds):
            for name in ("start", "stop", "reset"):
                if name == "reset":  # a late reply to start may find the walk begun: the stop then takes a while
                    client.wait_for(lambda: client.status not in MOVING, 120.0, "the robot at rest")
                timed = caller.call(f"{NODE}/{name}")
                if not timed.success:
                    raise RuntimeError(f"{name} refused: {timed.message}")
                out[name]["round_trip"].append(1000 * timed.round_trip)
                out[name]["answer"].append(1000 * timed.answer)
    finally:
        caller.close()
        client.close()
    return out


def main(argv: list[str]) -> int:
    """`python -m benchmarks.sim_client ROUNDS` on $ROS_DOMAIN_ID: print the latencies as JSON."""
    import os

    print(json.dumps(command_rounds(int(os.environ.get("ROS_DOMAIN_ID", "0")), int(argv[0]))), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
