"""Recorder throughput beside CPU hogs: highest rate over 4 topics recorded with zero loss, against bare rclpy.

For a ladder of per-topic rates, a publisher process sends exactly N messages on each of 4 sensor topics
(JointState, 2 x WrenchStamped, Imu; reliable). The same run measures three receivers in turn: a bare rclpy raw
subscriber that only counts (the stock executor path, the ceiling asked for), the same counter draining its
queue in the callback as `RosLink` does (the ceiling of that path), and the conductor's `RosLink` +
`TrialRecorder` writing an MCAP bag in this process (counted from what the recorder wrote), with plain and with
zstd chunks, and the recorder process the conductor uses (`conductor.run.recorder_process`, zstd, the
default). A rate passes when every message arrived. Everything runs beside `BENCH_HOGS` (default 2) CPU hogs
(stress-ng where installed, else Python busy loops), as on a lab's busy laptop. Reports the highest passing rate
of each and the ratios. Run: `make bench BENCH=recorder` (`BENCH_HOGS=0` for a quiet machine).
"""

from __future__ import annotations

import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from contextlib import contextmanager
from pathlib import Path

RATES_HZ = (1000, 2000, 3000, 4000, 6000, 8000, 12000)
DURATION_S = 2.0
TOPICS = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/left_ankle_ft": "geometry_msgs/msg/WrenchStamped",
    "/right_ankle_ft": "geometry_msgs/msg/WrenchStamped",
    "/base_imu": "sensor_msgs/msg/Imu",
}


def _isolate() -> None:
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 100)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_STATIC_PEERS", "127.0.0.1")
    os.environ.pop("ROS_LOCALHOST_ONLY", None)


def publish(rate: float, count: int) -> None:
    """The publisher process: `count` messages per topic at `rate` Hz each, then a JSON line of what it sent."""
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message

    from conductor.run.ros_link import message_class

    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs, payloads = [], []
    for name, msgtype in TOPICS.items():
        cls = message_class(msgtype)
        msg = cls()
        if msgtype.endswith("JointState"):
            msg.name = [f"joint_{i}" for i in range(12)]
            msg.position = msg.velocity = msg.effort = [0.1] * 12
        pubs.append(node.create_publisher(cls, name, qos))
        payloads.append(serialize_message(msg))
    deadline = time.monotonic() + 20
    while any(p.get_subscription_count() == 0 for p in pubs) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)
    start = time.monotonic()
    sent = 0
    while sent < count:
        due = min(count, int((time.monotonic() - start) * rate) + 1)
        while sent < due:
            for pub, payload in zip(pubs, payloads, strict=True):
                pub.publish(payload)
            sent += 1
        time.sleep(0.0005)
    elapsed = time.monotonic() - start
    print(json.dumps({"per_topic": sent, "seconds": elapsed}), flush=True)
    time.sleep(1.5)
    node.destroy_node()
    rclpy.try_shutdown()


class BareCounter:
    """The ceiling: rclpy raw subscriptions whose callbacks only count (with `drain`, as the link takes them)."""

    def __init__(self, drain: bool = False) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        from conductor.run.ros_link import SUBSCRIPTION_DEPTH, _drain, message_class, reliable_qos

        self.drain = _drain if drain else None

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("bench_bare", context=self.context)
        self.counts = {name: 0 for name in TOPICS}
        self.subscriptions = {}
        for name, msgtype in TOPICS.items():
            self.subscriptions[name] = self.node.create_subscription(
                message_class(msgtype), name, self._counter(name), reliable_qos(SUBSCRIPTION_DEPTH), raw=True)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _counter(self, name: str):
        def one(_raw: bytes, _info: dict) -> None:
            self.counts[name] += 1

        def count(_raw: bytes, _info: dict) -> None:
            self.counts[name] += 1
            if self.drain:
                self.drain(self.subscriptions[name], one)
        return count

    def _spin(self) -> None:
        while self.running:
            self.executor.spin_once(timeout_sec=0.05)

    def finish(self) -> dict[str, int]:
        """Stop and return the counts per topic."""
        self.running = False
        self.thread.join()
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()
        return dict(self.counts)


class RecorderReceiver:
    """What the conductor runs: the robot link feeding a trial recorder (counts = messages written)."""

    def __init__(self, bag: Path, compression: str = "none") -> None:
        from conductor.run.recorder import RecordedTopic, TrialRecorder
        from conductor.run.ros_link import RosLink
        from robot_config import load_robot_config

        self.link = RosLink(load_robot_config("sim-reemc").config, node_name="bench_recorder")
        self.link.start()
        self.recorder = TrialRecorder(bag, [RecordedTopic(n, t) for n, t in TOPICS.items()], {"bench": "1"},
                                      compression=compression)
        self.recorder.open()
        self.link.add_sink(self.recorder.put)

    def finish(self) -> dict[str, int]:
        """Close the bag and the link; return the messages written per topic."""
        self.link.remove_sink(self.recorder.put)
        summary = self.recorder.close()
        self.link.close()
        return {name: summary.counts.get(name, 0) for name in TOPICS}


class ProcessReceiver:
    """What the conductor runs now: the recorder process, subscribed for the session, writing one bag."""

    def __init__(self, bag: Path) -> None:
        from conductor.run.recorder import RecordedTopic
        from conductor.run.recorder_process import RecorderProcess

        self.process = RecorderProcess(list(TOPICS.items()), None)
        self.process.start()
        self.recorder = self.process.new_trial(bag, [RecordedTopic(n, t) for n, t in TOPICS.items()], {"bench": "1"})
        self.recorder.open()

    def finish(self) -> dict[str, int]:
        """Close the bag and the process; return the messages written per topic."""
        summary = self.recorder.close()
        self.process.close()
        return {name: summary.counts.get(name, 0) for name in TOPICS}


@contextmanager
def hogs(count: int):
    """`count` processes each keeping a core busy until the block ends."""
    if shutil.which("stress-ng"):
        procs = [subprocess.Popen(["stress-ng", "--cpu", "1", "--timeout", "1800"], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL) for _ in range(count)]
    else:
        procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]
    try:
        yield
    finally:
        for proc in procs:
            proc.kill()
            proc.wait()


def trial(make_receiver, rate: int) -> tuple[bool, float, dict[str, int], int]:
    """One rate against one receiver: (no loss, achieved rate per topic, received counts, sent per topic)."""
    count = int(rate * DURATION_S)
    receiver = make_receiver()
    proc = subprocess.Popen([sys.executable, "-m", "benchmarks.bench_recorder", "--publish", str(rate), str(count)],
                            stdout=subprocess.PIPE, text=True, cwd=Path(__file__).resolve().parent.parent)
    out, _ = proc.communicate(timeout=120)
    time.sleep(0.5)
    received = receiver.finish()
    report = json.loads(out.strip().splitlines()[-1])
    sent = report["per_topic"]
    return all(v == sent for v in received.values()), sent / report["seconds"], received, sent


def ladder(receivers: dict) -> dict[str, int]:
    """Climb the rate ladder with every receiver side by side (interleaved, so load changes hit all alike).

    A receiver drops out at its first rate that loses messages; returns the highest lossless rate of each.
    """
    best = {name: 0 for name in receivers}
    alive = set(receivers)
    for rate in RATES_HZ:
        for name, make in receivers.items():
            if name not in alive:
                continue
            ok, achieved, received, sent = trial(make, rate)
            lost = sum(sent - v for v in received.values())
            print(f"  {name:10s} {rate:5d} Hz/topic (published at {achieved:7.0f} Hz): "
                  f"{'no loss' if ok else f'lost {lost} of {4 * sent}'}", flush=True)
            if ok:
                best[name] = rate
            else:
                alive.discard(name)
        if not alive:
            break
    return best


def main() -> int:
    """Run the benchmark; returns 0 (it measures, it does not judge), 1 if the recorder cannot do 1 kHz."""
    _isolate()
    n_hogs = int(os.environ.get("BENCH_HOGS", "2"))
    print(f"beside {n_hogs} CPU hogs", flush=True)
    with tempfile.TemporaryDirectory() as tmp, hogs(n_hogs):
        bags = iter(Path(tmp) / f"bag{i}" for i in range(100))
        best = ladder({"bare": BareCounter, "bare+drain": lambda: BareCounter(drain=True),
                       "recorder": lambda: RecorderReceiver(next(bags)),
                       "rec+zstd": lambda: RecorderReceiver(next(bags), compression="zstd"),
                       "process": lambda: ProcessReceiver(next(bags))})
    bare, drained, recorder, zstd = best["bare"], best["bare+drain"], best["recorder"], best["rec+zstd"]
    process = best["process"]
    print(f"highest lossless rate over 4 topics (Hz per topic): bare rclpy subscriber {bare}, bare subscriber "
          f"draining its queue as the link does {drained}, recorder {recorder} (plain chunks), {zstd} (zstd chunks)",
          flush=True)
    print(f"messages/s recorded without loss: in-process plain {4 * recorder}, zstd {4 * zstd}; recorder process "
          f"(what i3sa run uses) {4 * process}; bare rclpy {4 * bare}", flush=True)
    print(f"recorder process / bare = {process / bare if bare else float('nan'):.2f}", flush=True)
    print(f"recorder / bare = {recorder / bare if bare else float('nan'):.2f}; "
          f"recorder / bare+drain = {recorder / drained if drained else float('nan'):.2f}; "
          f"zstd / plain = {zstd / recorder if recorder else float('nan'):.2f}", flush=True)
    return 0 if process >= 1000 else 1


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--publish":
        publish(float(sys.argv[2]), int(sys.argv[3]))
    else:
        sys.exit(main())
