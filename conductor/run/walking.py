"""The walking-controller adapters: how a level's walk, stop and lift reset reach the robot, per `controller.kind`.

`walk_steps` sets `nsteps`, `step_length`, `step_time` on the controller node, then calls its start Trigger;
`footsteps` publishes the whole plan as a nav_msgs/Path (pose frame ids `left`/`right`); `manual` sends nothing
(the operator starts the walk on the robot). The adapters talk to a `CommandPort` (the ROS link), so they are
testable without ROS.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from robot_config.schema import ControllerSpec


@dataclass(frozen=True)
class CallResult:
    """The result of a command to the robot: whether it succeeded, and the robot's (or our) message."""

    success: bool
    message: str


@dataclass(frozen=True)
class WalkCommand:
    """One level's walk: number of steps, step length (m), step time (s)."""

    nsteps: int
    step_length: float
    step_time: float


@dataclass(frozen=True)
class Footstep:
    """One footstep of a plan, on the ground in the start frame (x forward, y left)."""

    x: float
    y: float
    yaw: float
    side: str


class CommandPort(Protocol):
    """What the adapters need from the robot link."""

    def call_trigger(self, service: str, timeout: float) -> CallResult:
        """Call a std_srvs/Trigger service."""

    def set_parameters(self, node: str, values: dict[str, int | float], timeout: float) -> CallResult:
        """Set parameters on a node."""

    def publish_path(self, topic: str, frame_id: str, poses: list[tuple[float, float, float, str]],
                     timeout: float) -> CallResult:
        """Publish footsteps (x, y, yaw, side) as a nav_msgs/Path; success once the robot has received it."""


def footstep_plan(command: WalkCommand, step_width: float, first: str = "right") -> list[Footstep]:
    """`nsteps` alternating footsteps from feet side by side at x = 0; footstep k lands at x = k * step_length."""
    if command.nsteps < 1:
        raise ValueError(f"a footstep plan needs at least one step, got nsteps={command.nsteps}")
    sides = (first, "left" if first == "right" else "right")
    plan = []
    for k in range(1, command.nsteps + 1):
        side = sides[(k - 1) % 2]
        y = step_width / 2 if side == "left" else -step_width / 2
        plan.append(Footstep(k * command.step_length, y, 0.0, side))
    return plan


def send_walk(port: CommandPort, controller: ControllerSpec, command: WalkCommand, timeout: float) -> CallResult:
    """Start the level's walk with the controller's kind of interface."""
    if controller.kind == "manual":
        return CallResult(True, "manual controller: start the walk on the robot")
    if controller.kind == "footsteps":
        plan = footstep_plan(command, controller.step_width)
        poses = [(f.x, f.y, f.yaw, f.side) for f in plan]
        return port.publish_path(controller.footsteps_topic, "start", poses, timeout)
    params = {"nsteps": int(command.nsteps), "step_length": float(command.step_length),
              "step_time": float(command.step_time)}
    result = port.set_parameters(controller.node, params, timeout)
    if not result.success:
        return CallResult(False, f"setting the walk parameters failed: {result.message}")
    return port.call_trigger(controller.start_service, timeout)


def send_stop(port: CommandPort, controller: ControllerSpec, timeout: float) -> CallResult:
    """Call the controller's stop service (for every kind: a manual robot may still offer one)."""
    return port.call_trigger(controller.stop_service, timeout)


def send_reset(port: CommandPort, controller: ControllerSpec, timeout: float) -> CallResult:
    """Call the lift-reset service when the config names one."""
    if not controller.reset_service:
        return CallResult(True, "no reset service configured")
    return port.call_trigger(controller.reset_service, timeout)
