"""The rclpy node `walking_controller`: the simulated robot's ROS 2 interface (DESIGN section 4).

Commands (parameters nsteps/step_length/step_time + Trigger start, a nav_msgs/Path of footsteps, Trigger
stop and reset) are answered at once: a walk is planned in a worker process (`sim.planner`, status
`planning`) and streamed from the next sample once ready (status `walking`); a stop is re-planned the
same way while the streamer holds at the point it takes effect from. The streamer (`sim.streamer`) publishes joint states, ankle
wrenches, base IMU and optional ground truth from its own thread; between trials the robot stands still.
"""

from __future__ import annotations

import math
import os
import socket
import threading
import time

from nav_msgs.msg import Path
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger

from sim.fall import FallDecision, decide_fall, trial_rng
from sim.footsteps import LEFT, RIGHT, FootPose, Footstep, FootstepError, Stance, plan_walk_steps, standing_stance
from sim.ik import IKError
from sim.intake import LAG_TOPIC
from sim.model import SimModel
from sim.params import SimParams
from sim.planner import Planner
from sim.sensors import SensorPublishers
from sim.stopping import StopKind, stop_point
from sim.stream import SimClock
from sim.streamer import Barrier, Segment, Streamer
from sim.trajectory import Trial, generate_walk, held, standing, stop_walk

STOP_MARGIN = 0.1
STATUS_PERIOD = 1.0
MOVING = ("planning", "walking")
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
RTF_SUFFIX = "/real_time_factor"


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def steps_from_path(path: Path) -> tuple[Footstep, ...]:
    """Footsteps from a nav_msgs/Path: one pose per step on the ground, header.frame_id `left` or `right`."""
    steps = []
    for i, pose in enumerate(path.poses):
        frame = pose.header.frame_id.strip().lower()
        if frame not in ("left", "right"):
            raise FootstepError(f"footstep {i + 1}: header.frame_id must be 'left' or 'right', got {frame!r}")
        p = pose.pose.position
        steps.append(Footstep(LEFT if frame == "left" else RIGHT, FootPose(p.x, p.y, _yaw(pose.pose.orientation))))
    return tuple(steps)


def max_gap(stance: Stance, steps: tuple[Footstep, ...]) -> float:
    """The largest fore-aft distance between both soles in double support along a plan: its step length."""
    gap = 0.0
    for s in steps:
        stance = stance.moved(s)
        gap = max(gap, abs(stance.left.x - stance.right.x))
    return gap


def _plan_walk(sm: SimModel, params: SimParams, stance: Stance, steps: tuple[Footstep, ...], step_time: float,
               fall: FallDecision, start_q) -> Trial:
    """The walk's trial; a plan the IK cannot follow becomes a fall on its first step (as a real robot would)."""
    try:
        return generate_walk(sm, params, stance, steps, step_time, fall, start_q)
    except IKError:
        return generate_walk(sm, params, stance, steps, step_time, FallDecision(True, 0, 1.0), start_q)


class WalkingController:
    """The simulated robot as a ROS 2 node; `node` is the rclpy Node to spin, `start()` starts streaming."""

    def __init__(self, context: Context, sm: SimModel, params: SimParams, speed: float, seed: int, *,
                 pace_to_listener: bool = False) -> None:
        self.sm, self.params, self.seed = sm, params, seed
        # the workers are forked first, before this process has a node or streams anything (sim.planner)
        self.walks = Planner((sm, params), "sim-walk-planner")
        self.stops = Planner((sm, params), "sim-stop-planner")
        self.node = Node("walking_controller", context=context)
        dyn = ParameterDescriptor(dynamic_typing=True)
        self.node.declare_parameter("nsteps", 10, dyn)
        self.node.declare_parameter("step_length", 0.2, dyn)
        self.node.declare_parameter("step_time", params.default_step_time, dyn)
        self.node.declare_parameter("pid", os.getpid(), ParameterDescriptor(read_only=True))
        self.node.declare_parameter("host", socket.gethostname(), ParameterDescriptor(read_only=True))
        t = params.topics
        n = self.node
        sensors = SensorPublishers(n, params, list(sm.joint_names))
        self.pub_status = n.create_publisher(String, t.status, LATCHED_QOS)
        self.pub_rtf = n.create_publisher(Float64MultiArray, n.get_fully_qualified_name() + RTF_SUFFIX, LATCHED_QOS)
        self.lock = threading.Lock()
        self.trials = 0
        self.start_stance = standing_stance(0.0, params.step_width)
        self.rest = standing(sm, params, self.start_stance)
        self.stance = self.start_stance
        self.status = "idle"
        self.announced: str | None = None
        self.announced_at = 0.0
        self.closing = False
        self.halting: Segment | None = None  # the walk re-planned by a stop, once it streams
        clock = SimClock(params.base_rate, speed)
        self.streamer = Streamer(sensors, params, clock, self.lock, Segment(self.rest, clock.now_index() + 1),
                                 self._finished, self._announce, self._report_rtf,
                                 self.node.get_logger().warning, seed)
        with self.lock:
            self._announce()
        commands = MutuallyExclusiveCallbackGroup()
        n.create_service(Trigger, t.start, self._on_start, callback_group=commands)
        n.create_service(Trigger, t.stop, self._on_stop, callback_group=commands)
        n.create_service(Trigger, t.reset, self._on_reset, callback_group=commands)
        n.create_subscription(Path, t.footsteps, self._on_footsteps, 10, callback_group=commands)
        if pace_to_listener:  # opt-in: a real robot never slows down for a late listener
            n.create_subscription(Float64, LAG_TOPIC, lambda m: self.streamer.listener_lag(float(m.data)), 1)

    def start(self) -> None:
        """Start streaming (from the current wall-clock time)."""
        self.streamer.start()

    # --- commands -------------------------------------------------------------------------------------

    def _refusal(self) -> str | None:
        if self.status == "planning":
            return "refused: the robot is planning a walk (call stop to cancel it)"
        if self.status == "walking":
            return "refused: the robot is walking (call stop first)"
        if self.status == "fallen":
            return "refused: the robot has fallen (call reset, the lift, first)"
        return None

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self.lock:
            refusal = self._refusal()
            stance = self.stance
        if refusal:
            response.success, response.message = False, refusal
            self._log(response)
            return response
        try:
            nsteps = int(self.node.get_parameter("nsteps").value)
            step_length = float(self.node.get_parameter("step_length").value)
            step_time = float(self.node.get_parameter("step_time").value)
            steps = plan_walk_steps(stance, nsteps, step_length)
        except (TypeError, ValueError) as exc:
            response.success, response.message = False, f"refused: bad walking parameters ({exc})"
            self._log(response)
            return response
        response.success, response.message = self._begin(steps, step_time, step_length)
        self._log(response)
        return response

    def _on_footsteps(self, path: Path) -> None:
        with self.lock:
            refusal = self._refusal()
            stance = self.stance
        if refusal:
            self.node.get_logger().error(f"footstep plan {refusal}")
            return
        try:
            steps = steps_from_path(path)
            if not steps:
                raise FootstepError("the footstep plan is empty")
        except FootstepError as exc:
            self.node.get_logger().error(f"footstep plan refused: {exc}")
            return
        step_time = float(self.node.get_parameter("step_time").value)
        ok, message = self._begin(steps, step_time, max_gap(stance, steps))
        if ok:
            self.node.get_logger().info(message)
        else:
            self.node.get_logger().error(message)

    def _begin(self, steps: tuple[Footstep, ...], step_time: float, step_length: float) -> tuple[bool, str]:
        """Validate a walk, set status planning and plan it in a worker; the reply says what is planned."""
        if not 0.1 <= step_time <= 10.0:
            return False, f"refused: step_time must be in [0.1, 10] s, got {step_time}"
        with self.lock:
            refusal = self._refusal()
            if refusal:
                return False, refusal
            self.trials += 1
            trial_no = self.trials
            ratio = step_length / self.params.leg_length
            rng = trial_rng(self.seed, trial_no)
            fall = decide_fall(ratio, self.params.capability, self.params.fall_steepness, len(steps), rng)
            stance, start_q = self.stance, self.streamer.segment.trial.q[-1]
            self.status = "planning"
            self._announce()
            what = (f"{len(steps)} steps of {step_length:.3f} m at {step_time:.2f} s (ratio {ratio:.3f},"
                    f" trial {trial_no})")
            self.walks.submit(_plan_walk, (stance, steps, step_time, fall, start_q),
                              lambda token, trial, error: self._planned(token, trial, error, what))
        return True, f"planning {what}"

    def _planned(self, token: int, trial: Trial | None, error: str | None, what: str) -> None:
        """A walk plan is ready (waiting thread): stream it from the next sample, unless cancelled."""
        with self.lock:
            if not self.walks.current(token) or self.status != "planning" or self.closing:
                return
            if trial is None:
                self.status = "idle"
                self._announce()
                self.node.get_logger().error(f"cannot walk this plan ({what}): {error}")
                return
            seg = Segment(trial, self.streamer.next_index())
            self.streamer.segment = seg
            self.status = "walking"
            self._announce()
            stamp = int(self.streamer.clock.stamp_ns(seg.g0))
        self.node.get_logger().info(f"walking from stamp {stamp}: {what}")

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self.lock:
            response.success = True
            if self.status == "planning":
                self.walks.cancel()
                self.status = "idle"
                self._announce()
                response.message = "stopped: the walk being planned was cancelled, standing (idle)"
            elif self.status == "walking":
                response.message = self._stop_walking()
            else:
                response.message = f"not walking ({self.status})"
                return response
        self._log(response)
        return response

    def _stop_walking(self) -> str:
        """Hold the stream where the stop takes effect and re-plan the walk from there (lock held); the reply
        says what the robot will do (`sim.stopping`)."""
        st = self.streamer
        if st.barrier is not None:
            return "already stopping"
        seg = st.segment
        g_next = st.next_index()
        point = stop_point(seg, g_next, self.params.base_rate, STOP_MARGIN * st.clock.speed, seg is self.halting)
        stamp = int(st.clock.stamp_ns(g_next))
        if point.kind is StopKind.FALLING:
            return (f"stopping at stamp {stamp}: too late, the robot is falling (from stamp"
                    f" {int(st.clock.stamp_ns(point.g_fall))}); it cannot stop walking and comes to rest on the"
                    " ground (then reset, the lift)")
        if point.kind is StopKind.HALTING:
            return f"already stopping: at rest from stamp {int(st.clock.stamp_ns(seg.end))}"
        if point.kind is StopKind.LAST_STEP:
            return f"stopping at stamp {stamp}: already on the last step"
        t_stop, g_stop = point.t_stop, point.g_stop
        st.barrier = Barrier(seg, g_stop)
        trial = seg.trial
        self.stops.submit(stop_walk, (trial, t_stop), lambda token, new, error: self._stop_planned(seg, new, error))
        return (f"stopping at stamp {stamp}: the step under way is finished, then at rest (re-planned from"
                f" stamp {int(st.clock.stamp_ns(g_stop))})")

    def _stop_planned(self, seg: Segment, new: Trial | None, error: str | None) -> None:
        """A stop is re-planned (waiting thread): the stream goes on with it from where it was held."""
        with self.lock:
            st = self.streamer
            if st.barrier is not None and st.barrier.segment is seg:
                st.barrier = None
            if new is not None and st.segment is seg and not self.closing:
                st.segment = self.halting = Segment(new, seg.g0)
        if error is not None:
            self.node.get_logger().error(f"cannot re-plan the stop, walking the plan to its end: {error}")
        elif new is not None:
            n = len(new.plan.steps) if new.plan else 0
            self.node.get_logger().info(f"stop planned: {n} steps in all, then at rest")

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self.lock:
            if self.status in MOVING:
                response.success = False
                response.message = f"refused: the robot is {self.status} (call stop first)"
            else:
                self.stance = self.start_stance
                self.streamer.segment = Segment(self.rest, self.streamer.next_index())
                self.status = "idle"
                self._announce()
                response.success, response.message = True, "lifted back to the start, standing"
        self._log(response)
        return response

    def _log(self, response: Trigger.Response) -> None:
        """Log a command's outcome (the operator sees it in the sim's output)."""
        if response.success:
            self.node.get_logger().info(response.message)
        else:
            self.node.get_logger().warning(response.message)

    # --- streaming hooks (called by the streamer with the lock held) --------------------------------------

    def _finished(self, seg: Segment) -> Segment:
        """What follows a streamed trial: the robot held in its last pose; a walk's end sets done/fallen."""
        trial = seg.trial
        if self.status == "walking" and self.streamer.segment is seg:
            self.stance = trial.final_stance
            self.status = trial.final_status
        return Segment(held(self.sm, self.params, trial), seg.g0 + len(trial))

    def _announce(self) -> None:
        """Publish the status when it changed (and once a second, for late joiners)."""
        now = time.monotonic()
        if self.closing or (self.status == self.announced and now - self.announced_at < STATUS_PERIOD):
            return
        self.pub_status.publish(String(data=self.status))
        if self.status != self.announced:
            self.node.get_logger().info(f"status {self.status}")
        self.announced, self.announced_at = self.status, now

    def _report_rtf(self, achieved: float, requested: float) -> None:
        if not self.closing:
            self.pub_rtf.publish(Float64MultiArray(data=[float(achieved), float(requested)]))

    def quiesce(self) -> None:
        """Stop streaming and announcing: nothing more is published after this returns."""
        with self.lock:
            self.closing = True
        self.walks.cancel()
        self.stops.cancel()
        self.streamer.stop()

    def destroy(self) -> None:
        """Release the node's ROS resources (after `quiesce` and the executor's shutdown)."""
        self.closing = True
        self.node.destroy_node()
