"""Pre-flight: whether a trial can start now, and if not why, decided in this one place for every front end.

The session runner calls `check` before each trial and whenever a screen or script asks; the report carries
what the pre-flight screen shows (topics, controller, disk, the sim's clock), so no front end decides
readiness on its own. Problems are phrased for the operator: an override logs them as they are.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from conductor.run.disk_space import expected_bag_bytes, free_bytes, space_problem
from conductor.run.protocol import Level
from conductor.run.session_events import PreflightReport
from conductor.run.topic_health import TopicHealth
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

    def other_conductors(self) -> list[str]:
        """Other i3sa conductors on the ROS domain."""


def check(link: LinkFacts, controller: ControllerSpec, data_dir: Path, level: Level | None,
          not_ready: str | None = None) -> PreflightReport:
    """The pre-flight of the next trial (at `level`, None before one is set up); `not_ready` is why the runner
    itself cannot start one now (its phase)."""
    problems = [not_ready] if not_ready else []
    health = tuple(link.health())
    problems += topic_problems(health)
    free = free_bytes(data_dir)
    space = None if level is None else space_problem(free, needed_bytes(health, level), data_dir)
    if space:
        problems.append(space)
    missing = missing_services(link, controller)
    problems += missing
    duplicates = duplicate_problems(link, controller, health)
    problems += duplicates
    rtf = link.real_time_factor
    return PreflightReport(not problems, tuple(problems), tuple(duplicates), health, not missing,
                           controller_detail(controller, missing), free, str(data_dir), space,
                           None if rtf is None else (rtf.achieved, rtf.requested))


def topic_problems(health: Sequence[TopicHealth]) -> list[str]:
    """A topic published with the wrong type, or a required one silent."""
    out = []
    for h in health:
        if h.type_mismatch:
            out.append(f"{h.name} is published as {', '.join(h.published_types)}, expected {h.type}")
        elif h.required and h.silent:
            out.append(f"{h.name} is silent" + (f" for {h.silence_s:.1f} s" if h.heard else ""))
    return out


def needed_bytes(health: Sequence[TopicHealth], level: Level) -> int:
    """The expected bag size of a trial at `level`, from the rates and message sizes heard (`disk_space`)."""
    return expected_bag_bytes(((h.rate_hz, h.message_bytes) for h in health if h.heard),
                              level.step_count * level.step_time)


def missing_services(link: LinkFacts, controller: ControllerSpec) -> list[str]:
    """The controller's services not offered (stop for every kind: the robot must be stoppable from here)."""
    missing = []
    if controller.kind == "walk_steps" and not link.has_service(controller.start_service):
        missing.append(f"the start service {controller.start_service} is not available")
    if not link.has_service(controller.stop_service):
        missing.append(f"the stop service {controller.stop_service} is not available: the robot could not be"
                       " stopped from here")
    return missing


def controller_detail(controller: ControllerSpec, missing: Sequence[str]) -> str:
    """One line on the controller for the pre-flight screen."""
    if missing:
        return "; ".join(missing)
    if controller.kind == "manual":
        return f"manual: the operator starts the walk; stop at {controller.stop_service}"
    return f"{controller.kind} at {controller.node}"


def duplicate_problems(link: LinkFacts, controller: ControllerSpec, health: Sequence[TopicHealth]) -> list[str]:
    """More than one robot (a topic's publishers, the controller's services) or conductor on the domain."""
    out = [f"{h.name} has {h.publishers} publishers ({', '.join(h.publisher_nodes)}):"
           " more than one robot answers on this ROS domain" for h in health if h.duplicated]
    services = ([controller.start_service, controller.stop_service] if controller.kind == "walk_steps"
                else [controller.stop_service])
    for name in services:
        servers = link.service_servers(name)
        if len(servers) > 1:
            out.append(f"{name} is offered by {len(servers)} nodes ({', '.join(servers)}):"
                       " more than one robot answers on this ROS domain")
    others = link.other_conductors()
    if others:
        out.append(f"another i3sa conductor is on this ROS domain ({', '.join(others)}):"
                   " two conductors would command the same robot")
    return out
