"""The pre-flight check on its own: what it refuses, in which words, whether waiting may fix it, and what it hands
the screen. Plain logic over a stand-in link: no ROS."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import pytest

from conductor.run import preflight
from conductor.run.preflight import check
from conductor.run.preflight_problem import ProblemKind as K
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
    types: dict[str, list[str]] = field(default_factory=dict)

    def health(self) -> list[TopicHealth]:
        return self.topics

    def has_service(self, name: str) -> bool:
        return bool(self.services.get(name))

    def service_servers(self, name: str) -> list[str]:
        return self.services.get(name, [])

    def service_types(self, name: str) -> list[str]:
        return self.types.get(name, ["std_srvs/srv/Trigger"]) if self.has_service(name) else []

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


def test_each_problem_has_a_kind_that_says_whether_waiting_may_fix_it(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(preflight, "free_bytes", lambda _path: 10_000_000)  # the one place free space is read
    topics = [topic(heard=False), topic("/base_imu", published="std_msgs/msg/String")]
    services = {WALK.stop_service: ["/walking_controller", "/other/walking_controller"]}
    report = check(Link(topics, services, ["/i3sa_conductor_2"]), WALK, tmp_path, LEVEL, trial_number=1)
    assert [p.kind for p in report.issues] == [K.SILENT_TOPIC, K.WRONG_TYPE, K.DISK_SPACE, K.MISSING_SERVICE,
                                               K.SECOND_ROBOT, K.SECOND_CONDUCTOR]
    assert report.problems == tuple(p.text for p in report.issues)
    assert [p.kind for p in report.waiting_on] == [K.SILENT_TOPIC, K.MISSING_SERVICE]
    assert [p.kind for p in report.unresolvable] == [K.WRONG_TYPE, K.DISK_SPACE, K.SECOND_ROBOT, K.SECOND_CONDUCTOR]
    # /base_imu alone is heard: 500 Hz x 400 B over 24 steps of 1.0 s and 10 s more is a bag of 6.8 MB
    assert report.space_problem == report.issues[2].text == (
        f"need 13.6 MB free for trial 1 at 0.20 (2 × the expected bag of 6.8 MB), 10.0 MB free on {tmp_path}")
    assert report.disk_needed_bytes == 13_600_000 and report.disk_free_bytes == 10_000_000


def test_a_rate_not_measured_yet_is_waited_for_instead_of_sizing_the_bag_from_zero(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The link's first snapshot reads every rate as 0: a bag sized from that would pass any disk."""
    monkeypatch.setattr(preflight, "free_bytes", lambda _path: 10_000_000)
    first = [replace(topic(), rate_hz=0.0, age_s=0.01), replace(topic("/base_imu"), rate_hz=0.0, age_s=0.02)]
    report = check(Link(first, BOTH), WALK, tmp_path, LEVEL, trial_number=1)
    assert [p.kind for p in report.issues] == [K.RATES_UNMEASURED] and report.issues[0].may_resolve
    assert report.problems == ("the rates of /joint_states, /base_imu are not measured yet: the next trial's bag"
                               " cannot be sized",)
    assert report.space_problem is None and report.disk_needed_bytes is None
    measured = check(Link([topic(), topic("/base_imu")], BOTH), WALK, tmp_path, LEVEL, trial_number=1)
    assert [p.kind for p in measured.issues] == [K.DISK_SPACE]


def test_a_topic_that_paused_is_not_a_rate_still_to_measure(tmp_path: Path) -> None:
    paused = replace(topic("/cam", required=False), rate_hz=0.0, age_s=2.0)
    report = check(Link([topic(), paused], BOTH), WALK, tmp_path, LEVEL)
    assert report.ok, report.problems


def test_the_runners_own_phase_is_something_to_wait_for(tmp_path: Path) -> None:
    report = check(Link([topic()], BOTH), WALK, tmp_path, LEVEL, not_ready="the runner is recording")
    assert [(p.kind, p.may_resolve) for p in report.issues] == [(K.BUSY, True)] and not report.unresolvable


def test_a_stop_service_that_is_the_start_service_is_refused_whatever_the_graph_offers(tmp_path: Path) -> None:
    """The config refuses it (tests/test_stop_checks.py); a controller built past the config's checks is caught
    here all the same, and no override of a waiting kind could let it through."""
    same = WALK.model_copy(update={"stop_service": "/walking_controller//start/"})
    report = check(Link([topic()], BOTH), same, tmp_path, LEVEL)
    assert not report.ok and not report.controller_ok
    [problem] = [p for p in report.issues if p.kind is K.NO_STOP]
    assert problem.text == ("the stop service /walking_controller//start/ is the start service: a stop would start"
                            " a walk (set controller.stop_service to the controller's stop)")
    assert not problem.may_resolve and problem.text in report.controller_detail


def test_a_service_offered_with_another_type_is_named_with_both_types(tmp_path: Path) -> None:
    types = {WALK.stop_service: ["std_srvs/srv/SetBool"], WALK.reset_service: ["std_srvs/srv/Empty"]}
    services = {**BOTH, WALK.reset_service: ["/walking_controller"]}
    report = check(Link([topic()], services, types=types), WALK, tmp_path, LEVEL)
    assert [p.kind for p in report.issues] == [K.WRONG_TYPE, K.WRONG_TYPE] and not report.controller_ok
    assert report.problems == (
        "the stop service /walking_controller/stop is offered as std_srvs/srv/SetBool, expected std_srvs/srv/Trigger:"
        " the robot could not be stopped from here",
        "the reset service /walking_controller/reset is offered as std_srvs/srv/Empty, expected std_srvs/srv/Trigger")
    assert check(Link([topic()], services), WALK, tmp_path, LEVEL).ok  # all Trigger: fine


def test_a_stop_service_that_started_a_walk_this_session_keeps_every_trial_from_starting(tmp_path: Path) -> None:
    report = check(Link([topic()], BOTH), WALK, tmp_path, LEVEL, stop_distrusted="STOP FAILED: it walked")
    assert [(p.kind, p.may_resolve) for p in report.issues] == [(K.NO_STOP, False)]
    assert report.problems == ("the robot cannot be stopped from here: STOP FAILED: it walked",)
