"""Two robots answering is an error: pre-flight names every duplicate publisher, service server and conductor.

Real processes: two stand-in robots (tests/fake_robot.py, each a `walking_controller`) on this run's domain,
and the real ROS link of the runner; a second conductor is a second link in this process.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from test_ros_link import FakeRobotProcess, load_config

from conductor.run.ros_link import RosLink
from conductor.run.session import SessionRunner
from robot_config.loader import parse_robot_config

pytestmark = pytest.mark.ros


def loaded_config(tmp_path: Path):
    load_config(tmp_path)
    path = tmp_path / "robot.yaml"
    return parse_robot_config(path.read_text(), path)


def wait_report(runner: SessionRunner, predicate, timeout: float = 30.0):
    deadline = time.monotonic() + timeout
    report = runner.preflight()
    while not predicate(report):
        if time.monotonic() > deadline:
            raise AssertionError(f"pre-flight never reached the expected state: {report.problems}")
        time.sleep(0.1)
        report = runner.preflight()
    return report


def test_two_robots_on_the_domain_are_refused_by_name(tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    loaded = loaded_config(tmp_path)
    first = FakeRobotProcess(ros_env, tmp_path, "--rate", "100")
    second = None
    runner = SessionRunner(loaded, "op")
    try:
        runner.open()
        alone = wait_report(runner, lambda r: not r.duplicates and not any("silent" in p for p in r.problems))
        assert alone.duplicates == ()
        second = FakeRobotProcess(ros_env, tmp_path, "--rate", "100")
        report = wait_report(runner, lambda r: len(r.duplicates) >= 5  # and every node's name discovered
                             and not any("not yet named" in d for d in r.duplicates))
        assert not report.ok
        text = "\n".join(report.duplicates)
        for topic in ("/joint_states", "/left_ankle_ft", "/right_ankle_ft", "/base_imu"):
            assert f"{topic} has 2 publishers (/walking_controller, /walking_controller)" in text
        assert "/walking_controller/stop is offered by 2 nodes" in text
        second.stop()
        second = None
        wait_report(runner, lambda r: not r.duplicates)
    finally:
        runner.close()
        if second is not None:
            second.kill()
        first.kill()


def test_a_second_conductor_on_the_domain_is_refused(tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    loaded = loaded_config(tmp_path)
    robot = FakeRobotProcess(ros_env, tmp_path, "--rate", "100")
    runner = SessionRunner(loaded, "op")
    other = RosLink(loaded.config)
    try:
        runner.open()
        other.start()
        report = wait_report(runner, lambda r: bool(r.duplicates))
        assert report.duplicates == ("another i3sa conductor is on this ROS domain (/i3sa_conductor):"
                                     " two conductors would command the same robot",)
    finally:
        other.close()
        runner.close()
        robot.kill()


def test_an_endpoint_whose_node_is_not_yet_discovered_is_said_so_not_by_rmws_placeholder() -> None:
    from types import SimpleNamespace

    from conductor.run.ros_link import UNKNOWN_NODE, _node_name

    assert _node_name(SimpleNamespace(node_namespace="/", node_name="walking_controller")) == "/walking_controller"
    assert _node_name(SimpleNamespace(node_namespace="_NODE_NAMESPACE_UNKNOWN_", node_name=UNKNOWN_NODE)) \
        == "a node not yet named"
