"""The ROS link and the recorder against the fake robot in its own process (DDS on this run's domain)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from conductor.run.bag_writer import typestore
from conductor.run.recorder import RecordedTopic, TrialRecorder, qos_from_plain
from conductor.run.ros_link import RosLink
from conductor.run.walking import WalkCommand, send_walk
from robot_config.loader import parse_robot_config
from robot_config.schema import ControllerSpec
from tests.waiting import wait_until

pytestmark = pytest.mark.ros
REPO = Path(__file__).resolve().parent.parent
SENSORS = ("/joint_states", "/left_ankle_ft", "/right_ankle_ft", "/base_imu")


class FakeRobotProcess:
    """tests/fake_robot.py as a child process; `stop()` returns what it published (stamps, service calls)."""

    def __init__(self, env: dict, tmp_path: Path, *args: str) -> None:
        self.stamps_file = tmp_path / f"stamps-{time.monotonic_ns()}.json"
        self.proc = subprocess.Popen([sys.executable, str(REPO / "tests" / "fake_robot.py"), *args,
                                      "--stamps", str(self.stamps_file)], env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        assert "fake robot ready" in self.proc.stdout.readline()

    def stop(self) -> dict:
        self.proc.send_signal(signal.SIGINT)
        self.proc.wait(timeout=20)
        return json.loads(self.stamps_file.read_text())

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture
def config(tmp_path: Path):
    return load_config(tmp_path)


def load_config(tmp_path: Path, swap: bool = False):
    text = (REPO / "configs" / "robots" / "sim-reemc.yaml").read_text()
    text = text.replace("file: models/sim_biped.urdf", f"file: {REPO / 'configs/robots/models/sim_biped.urdf'}")
    if swap:
        text = text.replace("joint_states: {name: /joint_states}", "joint_states: {name: /base_imu}")
        text = text.replace("imu: {name: /base_imu,", "imu: {name: /joint_states,")
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return parse_robot_config(text, path).config


def header_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_records_four_topics_at_1khz_without_loss(tmp_path: Path, ros_env: dict, config) -> None:
    robot = FakeRobotProcess(ros_env, tmp_path, "--rate", "1000")
    try:
        with RosLink(config) as link:
            assert link.wait_for_publishers(15)
            wait_until(lambda: all(h.count > 100 for h in link.health() if h.name in SENSORS), 15, "100 per sensor")
            topics = [RecordedTopic(s.name, s.type, qos_from_plain(link.publisher_qos(s.name)))
                      for s in config.topics.all()]
            recorder = TrialRecorder(tmp_path / "bag", topics, {"test": "1khz"})
            recorder.open()
            link.add_sink(recorder.put)
            # the recording under test: over 3000 messages per sensor (4 s at 1 kHz, longer on a loaded machine)
            wait_until(lambda: all(recorder.counts.get(name, 0) > 3000 for name in SENSORS), 60, "3000 per sensor")
            link.remove_sink(recorder.put)
            summary = recorder.close()
            health = {h.name: h for h in link.health()}
    finally:
        published = robot.stop()["stamps"]
    assert summary.error is None
    assert all(health[name].ok and not health[name].type_mismatch for name in SENSORS)
    with AnyReader([tmp_path / "bag"], default_typestore=typestore()) as reader:
        recorded: dict[str, list[int]] = {name: [] for name in SENSORS}
        for conn, _t, raw in reader.messages():
            if conn.topic in recorded:
                recorded[conn.topic].append(header_ns(reader.deserialize(raw, conn.msgtype)))
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    for name in SENSORS:
        got = recorded[name]
        assert len(got) > 3000, name
        expected = [s for s in published[name] if got[0] <= s <= got[-1]]
        assert got == expected, f"{name}: {len(expected) - len(got)} of {len(expected)} messages lost"
        assert qos[name] and qos[name][0].reliability.name == "RELIABLE"


def test_walk_steps_footsteps_stop_reset_and_status(tmp_path: Path, ros_env: dict, config) -> None:
    robot = FakeRobotProcess(ros_env, tmp_path, "--rate", "100", "--speed", "20")
    statuses: list[str] = []
    try:
        with RosLink(config) as link:
            link.add_status_listener(statuses.append)
            assert link.wait_for_publishers(15)
            wait_until(lambda: link.controller_status == "idle", 15, "status idle")
            result = send_walk(link, config.controller, WalkCommand(3, 0.2, 1.0), 5.0)
            assert result.success, result.message
            wait_until(lambda: link.controller_status == "done", 15, "status done")
            plan = WalkCommand(4, 0.2, 1.0)
            received = send_walk(link, ControllerSpec(kind="footsteps"), plan, 5.0)
            assert received.success and "received a plan of 4 footsteps" in received.message
            assert link.call_trigger("/walking_controller/stop", 5.0).success
            assert link.call_trigger("/walking_controller/reset", 5.0).success
            missing = link.call_trigger("/walking_controller/missing", 0.3)
            assert not missing.success and "not available" in missing.message
            assert link.has_service("/walking_controller/start")
    finally:
        calls = robot.stop()["calls"]
    assert "walking" in statuses and "done" in statuses
    assert calls == ["start", "footsteps:right,left,right,left", "stop", "reset"]


def test_a_footstep_plan_nobody_subscribes_to_is_a_failed_start(ros_env: dict, config) -> None:
    with RosLink(config) as link:
        result = send_walk(link, ControllerSpec(kind="footsteps", footsteps_topic="/nobody/footsteps"),
                           WalkCommand(2, 0.2, 1.0), 0.5)
    assert not result.success and "nothing subscribes to /nobody/footsteps" in result.message


def test_type_mismatch_is_reported(tmp_path: Path, ros_env: dict) -> None:
    config = load_config(tmp_path, swap=True)
    robot = FakeRobotProcess(ros_env, tmp_path, "--rate", "100")
    try:
        with RosLink(config) as link:
            wait_until(lambda: {h.name for h in link.health() if h.type_mismatch} == {"/base_imu", "/joint_states"}, 15,
                       "both swapped topics flagged")
            imu = next(h for h in link.health() if h.name == "/joint_states")
            assert imu.published_types == ("sensor_msgs/msg/JointState",) and not imu.ok
    finally:
        robot.stop()


def test_a_best_effort_publisher_is_still_received(tmp_path: Path, ros_env: dict, config) -> None:
    robot = FakeRobotProcess(ros_env, tmp_path, "--rate", "200", "--best-effort")
    try:
        with RosLink(config) as link:
            wait_until(lambda: all(h.count > 50 for h in link.health() if h.name in SENSORS), 15, "50 per sensor")
            assert link.publisher_qos("/base_imu")[0].reliability == "BEST_EFFORT"
    finally:
        robot.stop()
