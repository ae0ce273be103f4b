"""The walking-controller adapters: how a level's walk, stop and lift reset reach the robot, per `controller.kind`.

`walk_steps` sets `nsteps`, `step_length`, `step_time` on the controller node, then calls its start Trigger;
`footsteps` publishes the whole plan as a nav_msgs/Path (pose frame ids `left`/`right`); `manual` sends nothing
(the operator starts the walk on the robot). The adapters talk to a `CommandPort` (the ROS link), so they are
testable without ROS.

A slow robot is not a failed robot: a command that got no answer in time (`timed_out`) and is safe to
repeat (setting parameters, the reset) is tried again, up to `ATTEMPTS` times; every result says how long it
took, and one slower than `SLOW_S` says so (`the robot is slow to answer (8.2 s)`). The start is not repeated
here: the runner judges an unanswered start by the robot's status.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Protocol

from robot_config.schema import ControllerSpec

ATTEMPTS = 3
"""How often a repeatable command is tried before an unanswered one counts as failed."""
SLOW_S = 2.0
"""An answer later than this is reported as slow."""
TRIGGER = "std_srvs/srv/Trigger"
"""The type of every service the built-in controller kinds call: start, stop and lift reset."""


@dataclass(frozen=True)
class CallResult:
    """The result of a command to the robot: whether it succeeded, the robot's (or our) message, whether the
    robot answered at all (False: no server, or no reply in time), and how long it took (s) over how many tries."""

    success: bool
    message: str
    answered: bool = True
    elapsed_s: float = 0.0
    attempts: int = 1
    timed_out: bool = False  # the robot's server was there but no reply came in time: worth asking again
    started_walk: bool = False  # a stop whose reply or status says the robot began a walk: never to be repeated

    @property
    def slow(self) -> bool:
        return self.elapsed_s > SLOW_S

    def described(self) -> str:
        """The message, prefixed with how slow the robot was when it was (`the robot is slow to answer (8.2 s)`)."""
        if not self.slow:
            return self.message
        tries = f", {self.attempts} tries" if self.attempts > 1 else ""
        return f"the robot is slow to answer ({self.elapsed_s:.1f} s{tries}): {self.message}"


def patiently(call: Callable[[], CallResult], attempts: int = ATTEMPTS) -> CallResult:
    """`call()` until it succeeds, or fails otherwise than by a timed-out reply (a refusal is an answer, a missing
    server is not slow), or `attempts` tries pass; timed."""
    start = time.monotonic()
    result = CallResult(False, "not called", answered=False)
    for attempt in range(1, attempts + 1):
        result = call()
        if result.success or not result.timed_out:
            return replace(result, elapsed_s=time.monotonic() - start, attempts=attempt)
    return replace(result, elapsed_s=time.monotonic() - start, attempts=attempts)


def timed(call: Callable[[], CallResult]) -> CallResult:
    """`call()` once, timed."""
    return patiently(call, attempts=1)


@dataclass(frozen=True)
class ServiceNeed:
    """A service of the controller that pre-flight checks on the graph: its role, name and type, and whether a
    trial needs it offered (`required`) or only checks it when it is (the lift reset)."""

    role: str
    name: str
    type: str
    required: bool = True


def services_needed(controller: ControllerSpec) -> list[ServiceNeed]:
    """What pre-flight must find of `controller`'s kind: the start service (walk_steps), the stop service (every
    kind: the robot must be stoppable from here), and the lift reset when one is configured."""
    needs = [ServiceNeed("start", controller.start_service, TRIGGER)] if controller.kind == "walk_steps" else []
    needs.append(ServiceNeed("stop", controller.stop_service, TRIGGER))
    if controller.reset_service:
        needs.append(ServiceNeed("reset", controller.reset_service, TRIGGER, required=False))
    return needs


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
    result = patiently(lambda: port.set_parameters(controller.node, params, timeout))
    if not result.success:
        return replace(result, message=f"setting the walk parameters failed: {result.described()}")
    start = timed(lambda: port.call_trigger(controller.start_service, timeout))
    return replace(start, elapsed_s=result.elapsed_s + start.elapsed_s, attempts=result.attempts)


def send_stop(port: CommandPort, controller: ControllerSpec, timeout: float) -> CallResult:
    """Call the controller's stop service (for every kind: a manual robot may still offer one)."""
    return port.call_trigger(controller.stop_service, timeout)


def send_reset(port: CommandPort, controller: ControllerSpec, timeout: float) -> CallResult:
    """Call the lift-reset service when the config names one."""
    if not controller.reset_service:
        return CallResult(True, "no reset service configured")
    return patiently(lambda: port.call_trigger(controller.reset_service, timeout))
