"""The pre-flight check on its own: what it refuses, in which words, and what it hands the screen."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from conductor.run.preflight import check
from conductor.run.protocol import Level
from conductor.run.topic_health import TopicHealth
from robot_config.schema import ControllerSpec

JS = "sensor_msgs/msg/JointState"


def topic(name: str = "/joint_states", *, heard: bool = True, silence_s: float = 0.0, publishers: int = 1,
          published: str = JS, required: bool = True) -> TopicHealth:
    return TopicHealth(name, JS, required, 0.5, 100, 500.0, 0.0, publishers, (published,), silence_s, heard,
                       tuple(f"/robot{i}" for i in range(publishers)), 400)


@dataclass
class Link:
    topics: list[TopicHealth]
    services: dict[str, list[str]] = field(default_factory=dict)
    conductors: list[str] = field(default_factory=list)
    real_time_factor: None = None

    def health(self) -> list[TopicHealth]:
        return self.topics

    def has_service(self, name: str) -> bool:
        return bool(self.services.get(name))

    def service_servers(self, name: str) -> list[str]:
        return self.services.get(name, [])

    def other_conductors(self) -> list[str]:
        return self.conductors


WALK = ControllerSpec(kind="walk_steps")
BOTH = {WALK.start_service: ["/walking_controller"], WALK.stop_service: ["/walking_controller"]}
LEVEL = Level(0, 0.2, 0.17, 24, 1.0)


def test_a_healthy_robot_passes_and_the_report_carries_what_the_screen_shows(tmp_path: Path) -> None:
    report = check(Link([topic()], BOTH), WALK, tmp_path, LEVEL)
    assert report.ok and report.problems == () and report.controller_ok
    assert report.controller_detail == "walk_steps at /walking_controller"
    assert report.topics[0].name == "/joint_states" and report.disk_path == str(tmp_path)
    assert report.disk_free_bytes > 0 and report.space_problem is None


def test_each_problem_is_named_in_the_operators_words(tmp_path: Path) -> None:
    topics = [topic(heard=False), topic("/base_imu", published="std_msgs/msg/String"),
              topic("/left_ankle_ft", silence_s=2.0), topic("/cam", heard=False, required=False)]
    report = check(Link(topics, {}), WALK, tmp_path, LEVEL, not_ready="the runner is recording, not ready")
    assert not report.ok and not report.controller_ok
    assert report.problems == (
        "the runner is recording, not ready",
        "/joint_states is silent",
        f"/base_imu is published as std_msgs/msg/String, expected {JS}",
        "/left_ankle_ft is silent for 2.0 s",
        "the start service /walking_controller/start is not available",
        "the stop service /walking_controller/stop is not available: the robot could not be stopped from here",
    )


def test_a_manual_controller_still_needs_its_stop_service(tmp_path: Path) -> None:
    manual = ControllerSpec(kind="manual")
    refused = check(Link([topic()], {}), manual, tmp_path, LEVEL)
    assert not refused.ok and refused.problems == (
        "the stop service /walking_controller/stop is not available: the robot could not be stopped from here",)
    passed = check(Link([topic()], {manual.stop_service: ["/robot"]}), manual, tmp_path, LEVEL)
    assert passed.ok and passed.controller_detail.startswith("manual: the operator starts the walk")


def test_two_robots_or_two_conductors_are_refused_and_listed_apart(tmp_path: Path) -> None:
    services = {**BOTH, WALK.stop_service: ["/walking_controller", "/other/walking_controller"]}
    report = check(Link([topic(publishers=2)], services, ["/i3sa_conductor_2"]), WALK, tmp_path, LEVEL)
    assert not report.ok and len(report.duplicates) == 3
    assert report.duplicates[0].startswith("/joint_states has 2 publishers (/robot0, /robot1)")
    assert "is offered by 2 nodes" in report.duplicates[1] and "another i3sa conductor" in report.duplicates[2]
    assert set(report.duplicates) <= set(report.problems)
