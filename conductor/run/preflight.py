"""Pre-flight: whether a trial can start now, and if not why, decided in this one place for every front end.

The session runner calls `check` before each trial and whenever a screen or script asks; the report carries
what the pre-flight screen shows (topics, controller, disk, the sim's clock), so no front end decides
readiness on its own. Problems are phrased for the operator (an override logs them as they are) and each has
a `ProblemKind` that says whether waiting may fix it (`conductor.run.preflight_problem`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from analysis.ratios import ratio_text
from conductor.run.disk_space import expected_bag_bytes, free_bytes, required_free, space_problem
from conductor.run.preflight_problem import Problem, ProblemKind
from conductor.run.protocol import Level
from conductor.run.session_events import PreflightReport
from conductor.run.topic_health import TopicHealth
from conductor.run.walking import services_needed
from robot_config.schema import ControllerSpec

if TYPE_CHECKING:  # the link module imports rclpy; the pre-flight itself is plain logic
    from conductor.run.ros_link import RealTimeFactor


class LinkFacts(Protocol):
    """What the pre-flight reads from the robot link."""

    real_time_factor: RealTimeFactor | None

    def health(self) -> Sequence[TopicHealth]:
        """Every configured topic's health."""

    def has_service(self, name: str) -> bool:
        """Whether a service server is offered."""

    def service_servers(self, name: str) -> list[str]:
        """The nodes offering a service."""

    def service_types(self, name: str) -> list[str]:
        """The types a service is offered with on the graph (empty when it is not offered)."""

    def other_conductors(self) -> list[str]:
        """Other i3sa conductors on the ROS domain."""


RATE_WINDOW_S = 1.0
"""The window the link measures rates over (`ros_link.HEALTH_WINDOW_S`): a message younger than this while the
rate reads 0 means the link has no window yet (its first health snapshot), not a topic that slowed down."""


def check(link: LinkFacts, controller: ControllerSpec, data_dir: Path, level: Level | None,
          not_ready: str | None = None, trial_number: int | None = None,
          stop_distrusted: str | None = None) -> PreflightReport:
    """The pre-flight of the next trial (number `trial_number` at `level`, None before one is set up);
    `not_ready` is why the runner itself cannot start one now (its phase); `stop_distrusted` why the stop service
    is not called any more (it started a walk this session)."""
    issues = [Problem(ProblemKind.BUSY, not_ready)] if not_ready else []
    if stop_distrusted:
        issues.append(Problem(ProblemKind.NO_STOP, f"the robot cannot be stopped from here: {stop_distrusted}"))
    health = tuple(link.health())
    issues += topic_problems(health)
    free = free_bytes(data_dir)
    unmeasured = unmeasured_rates(health)
    space, needed = None, None
    if unmeasured and level is not None:
        issues.append(Problem(ProblemKind.RATES_UNMEASURED, f"the rates of {', '.join(unmeasured)} are not measured"
                              " yet: the next trial's bag cannot be sized"))
    elif level is not None:
        expected = needed_bytes(health, level)
        needed = required_free(expected)
        space = space_problem(free, expected, data_dir, trial_label(level, trial_number))
    if space:
        issues.append(Problem(ProblemKind.DISK_SPACE, space))
    services = service_problems(link, controller)
    issues += services
    duplicates = duplicate_problems(link, controller, health)
    issues += duplicates
    problems = tuple(p.text for p in issues)
    rtf = link.real_time_factor
    return PreflightReport(not problems, problems, tuple(p.text for p in duplicates), health, not services,
                           controller_detail(controller, [p.text for p in services]), free, str(data_dir), space,
                           None if rtf is None else (rtf.achieved, rtf.requested), tuple(issues), needed)


def trial_label(level: Level, trial_number: int | None) -> str:
    """`trial 3 at 0.20` (the level's ratio, `0.205` when it needs three decimals; the trial's number at it)."""
    at = ratio_text(level.ratio)
    return f"trial {trial_number} at {at}" if trial_number else f"the next trial at {at}"


def topic_problems(health: Sequence[TopicHealth]) -> list[Problem]:
    """A topic published with the wrong type, or a required one silent."""
    out = []
    for h in health:
        if h.type_mismatch:
            out.append(Problem(ProblemKind.WRONG_TYPE,
                               f"{h.name} is published as {', '.join(h.published_types)}, expected {h.type}"))
        elif h.required and h.silent:
            out.append(Problem(ProblemKind.SILENT_TOPIC,
                               f"{h.name} is silent" + (f" for {h.silence_s:.1f} s" if h.heard else "")))
    return out


def unmeasured_rates(health: Sequence[TopicHealth]) -> list[str]:
    """Topics heard a moment ago whose rate reads 0: the link has not measured them yet (its first snapshot), and
    a bag sized from a rate of 0 would let a trial start on a disk too small for it."""
    return [h.name for h in health
            if h.heard and h.rate_hz == 0 and h.age_s is not None and h.age_s < RATE_WINDOW_S]


def needed_bytes(health: Sequence[TopicHealth], level: Level) -> int:
    """The expected bag size of a trial at `level`, from the rates and message sizes heard (`disk_space`)."""
    return expected_bag_bytes(((h.rate_hz, h.message_bytes) for h in health if h.heard),
                              level.step_count * level.step_time)


def service_problems(link: LinkFacts, controller: ControllerSpec) -> list[Problem]:
    """The controller's services as the graph offers them (`walking.services_needed`): a stop service that is the
    start service, a required one not offered (stop for every kind: the robot must be stoppable from here), and
    one offered with another type than its kind calls (a call would fail, or do something else)."""
    out = []
    if same_service(controller.stop_service, controller.start_service):
        out.append(Problem(ProblemKind.NO_STOP, f"the stop service {controller.stop_service} is the start service:"
                           " a stop would start a walk (set controller.stop_service to the controller's stop)"))
    for need in services_needed(controller):
        types = link.service_types(need.name) if link.has_service(need.name) else []
        if not types:
            if need.required:
                out.append(Problem(ProblemKind.MISSING_SERVICE, missing_text(need.role, need.name)))
        elif need.type not in types:
            out.append(Problem(ProblemKind.WRONG_TYPE, f"the {need.role} service {need.name} is offered as"
                               f" {', '.join(types)}, expected {need.type}"
                               + (": the robot could not be stopped from here" if need.role == "stop" else "")))
    return out


def missing_text(role: str, name: str) -> str:
    """`the stop service /x is not available: the robot could not be stopped from here`."""
    tail = ": the robot could not be stopped from here" if role == "stop" else ""
    return f"the {role} service {name} is not available{tail}"


def same_service(a: str, b: str) -> bool:
    """Whether two service names are one service (`/a//b/` is `/a/b`)."""
    def normal(name: str) -> str:
        return "/" + "/".join(part for part in name.split("/") if part)
    return normal(a) == normal(b)


def controller_detail(controller: ControllerSpec, missing: Sequence[str]) -> str:
    """One line on the controller for the pre-flight screen."""
    if missing:
        return "; ".join(missing)
    if controller.kind == "manual":
        return f"manual: the operator starts the walk; stop at {controller.stop_service}"
    return f"{controller.kind} at {controller.node}"


def duplicate_problems(link: LinkFacts, controller: ControllerSpec,
                       health: Sequence[TopicHealth]) -> list[Problem]:
    """More than one robot (a topic's publishers, the controller's services) or conductor on the domain."""
    out = [Problem(ProblemKind.SECOND_ROBOT, f"{h.name} has {h.publishers} publishers ({', '.join(h.publisher_nodes)}):"
                   " more than one robot answers on this ROS domain") for h in health if h.duplicated]
    services = ([controller.start_service, controller.stop_service] if controller.kind == "walk_steps"
                else [controller.stop_service])
    for name in services:
        servers = link.service_servers(name)
        if len(servers) > 1:
            out.append(Problem(ProblemKind.SECOND_ROBOT, f"{name} is offered by {len(servers)} nodes"
                               f" ({', '.join(servers)}): more than one robot answers on this ROS domain"))
    others = link.other_conductors()
    if others:
        out.append(Problem(ProblemKind.SECOND_CONDUCTOR, f"another i3sa conductor is on this ROS domain"
                           f" ({', '.join(others)}): two conductors would command the same robot"))
    return out
