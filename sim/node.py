"""The rclpy node `walking_controller`: the simulated robot's ROS 2 interface (DESIGN section 4).

Commands (parameters nsteps/step_length/step_time + Trigger start, a nav_msgs/Path of footsteps, Trigger
stop and reset) generate a whole trial at once; a wall-clock timer then streams it in batches: joint states,
ankle wrenches, base IMU, optional ground truth, and the status string. Between trials the robot stands still.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger

from sim.fall import FallDecision, decide_fall, trial_rng
from sim.footsteps import LEFT, RIGHT, FootPose, Footstep, FootstepError, Stance, plan_walk_steps, standing_stance
from sim.ik import IKError
from sim.model import SimModel
from sim.params import SimParams
from sim.stream import SimClock, due, take
from sim.trajectory import Trial, generate_walk, held, standing, stop_walk

TICK = 0.02
STOP_MARGIN = 0.1
STATUS_PERIOD = 1.0
SENSOR_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
# A backlog (after a long plan or a stall) is published in slices of this many grid samples, every sensor per
# slice, so that no topic's burst comes near the queue depth and no topic waits behind the others.
MAX_BATCH = 50
STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
WORLD = "world"


@dataclass
class _Segment:
    """The trial being streamed and the grid index of its first sample."""

    trial: Trial
    g0: int


def _stamp(msg_header, ns: int) -> None:
    msg_header.stamp.sec = int(ns // 1_000_000_000)
    msg_header.stamp.nanosec = int(ns % 1_000_000_000)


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


class WalkingController:
    """The simulated robot as a ROS 2 node; `node` is the rclpy Node to spin."""

    def __init__(self, context: Context, sm: SimModel, params: SimParams, speed: float, seed: int) -> None:
        self.sm, self.params, self.seed = sm, params, seed
        self.node = Node("walking_controller", context=context)
        dyn = ParameterDescriptor(dynamic_typing=True)
        self.node.declare_parameter("nsteps", 10, dyn)
        self.node.declare_parameter("step_length", 0.2, dyn)
        self.node.declare_parameter("step_time", params.default_step_time, dyn)
        t = params.topics
        n = self.node
        self.pub_js = n.create_publisher(JointState, t.joint_states, SENSOR_QOS)
        self.pub_w = (n.create_publisher(WrenchStamped, t.left_wrench, SENSOR_QOS),
                      n.create_publisher(WrenchStamped, t.right_wrench, SENSOR_QOS))
        self.pub_imu = n.create_publisher(Imu, t.imu, SENSOR_QOS)
        self.pub_status = n.create_publisher(String, t.status, STATUS_QOS)
        if params.ground_truth:
            self.pub_com = n.create_publisher(PointStamped, "/sim/ground_truth/com", SENSOR_QOS)
            self.pub_cop = n.create_publisher(PointStamped, "/sim/ground_truth/cop", SENSOR_QOS)
            self.pub_base = n.create_publisher(Odometry, "/sim/ground_truth/base", SENSOR_QOS)
        commands = MutuallyExclusiveCallbackGroup()
        n.create_service(Trigger, t.start, self._on_start, callback_group=commands)
        n.create_service(Trigger, t.stop, self._on_stop, callback_group=commands)
        n.create_service(Trigger, t.reset, self._on_reset, callback_group=commands)
        n.create_subscription(Path, t.footsteps, self._on_footsteps, 10, callback_group=commands)
        self.lock = threading.Lock()
        self.closing = False
        self.clock = SimClock(params.base_rate, speed)
        self.noise_rng = np.random.default_rng([seed, 0x5EED])
        self.trials = 0
        self.start_stance = standing_stance(0.0, params.step_width)
        self.stance = self.start_stance
        self.g_last = self.clock.now_index()
        self.segment = _Segment(standing(sm, params, self.stance), self.g_last + 1)
        self.status = "idle"
        self._msgs()
        self._publish_status()
        streaming = MutuallyExclusiveCallbackGroup()
        self.timer = n.create_timer(TICK, self._tick, callback_group=streaming)
        self.status_timer = n.create_timer(STATUS_PERIOD, self._publish_status, callback_group=streaming)

    def _msgs(self) -> None:
        t = self.params.topics
        self.m_js = JointState()
        self.m_js.name = list(self.sm.joint_names)
        self.m_w = (WrenchStamped(), WrenchStamped())
        self.m_w[0].header.frame_id = t.left_sensor_frame
        self.m_w[1].header.frame_id = t.right_sensor_frame
        self.m_imu = Imu()
        self.m_imu.header.frame_id = t.imu_frame
        self.m_com = PointStamped()
        self.m_com.header.frame_id = WORLD
        self.m_cop = PointStamped()
        self.m_cop.header.frame_id = WORLD
        self.m_base = Odometry()
        self.m_base.header.frame_id = WORLD
        self.m_base.child_frame_id = "base_link"

    # --- commands -------------------------------------------------------------------------------------

    def _refusal(self) -> str | None:
        if self.status == "walking":
            return "refused: the robot is walking (call stop first)"
        if self.status == "fallen":
            return "refused: the robot has fallen (call reset, the lift, first)"
        return None

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        refusal = self._refusal()
        if refusal:
            response.success, response.message = False, refusal
            self._log(response)
            return response
        try:
            nsteps = int(self.node.get_parameter("nsteps").value)
            step_length = float(self.node.get_parameter("step_length").value)
            step_time = float(self.node.get_parameter("step_time").value)
            steps = plan_walk_steps(self.stance, nsteps, step_length)
        except (TypeError, ValueError) as exc:
            response.success, response.message = False, f"refused: bad walking parameters ({exc})"
            return response
        response.success, response.message = self._begin(steps, step_time, step_length)
        self._log(response)
        return response

    def _on_footsteps(self, path: Path) -> None:
        refusal = self._refusal()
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
        ok, message = self._begin(steps, step_time, max_gap(self.stance, steps))
        if ok:
            self.node.get_logger().info(message)
        else:
            self.node.get_logger().error(message)

    def _begin(self, steps: tuple[Footstep, ...], step_time: float, step_length: float) -> tuple[bool, str]:
        if not 0.1 <= step_time <= 10.0:
            return False, f"refused: step_time must be in [0.1, 10] s, got {step_time}"
        self.trials += 1
        rng = trial_rng(self.seed, self.trials)
        ratio = step_length / self.params.leg_length
        fall = decide_fall(ratio, self.params.capability, self.params.fall_steepness, len(steps), rng)
        start_q = self.segment.trial.q[-1]
        try:
            try:
                trial = generate_walk(self.sm, self.params, self.stance, steps, step_time, fall, start_q)
            except IKError:
                fall = FallDecision(True, 0, 1.0)
                trial = generate_walk(self.sm, self.params, self.stance, steps, step_time, fall, start_q)
        except (IKError, FootstepError, ValueError) as exc:
            return False, f"refused: cannot walk this plan ({exc})"
        with self.lock:
            self.segment = _Segment(trial, self.g_last + 1)
            stamp = int(self.clock.stamp_ns(self.segment.g0))
            self._set_status("walking")
        return True, (f"walking from stamp {stamp}: {len(steps)} steps of {step_length:.3f} m at {step_time:.2f} s"
                      f" (ratio {ratio:.3f}, trial {self.trials})")

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        if self.status != "walking":
            response.success, response.message = True, f"not walking ({self.status})"
            return response
        seg = self.segment
        t_now = (self.g_last + 1 - seg.g0) / self.params.base_rate
        stamp = int(self.clock.stamp_ns(self.g_last + 1))
        new = stop_walk(self.sm, self.params, seg.trial, t_now + STOP_MARGIN * self.clock.speed)
        with self.lock:
            if new is not None and self.segment is seg and self.status == "walking":
                self.segment = _Segment(new, seg.g0)
            else:
                new = None
        if new is not None:
            n = len(new.plan.steps) if new.plan else 0
            response.message = f"stopping at stamp {stamp}: {n} steps in all, then at rest"
        else:
            response.message = f"stopping at stamp {stamp}: already on the last step"
        response.success = True
        self._log(response)
        return response

    def _log(self, response: Trigger.Response) -> None:
        """Log a command's outcome (the operator sees it in the sim's output)."""
        if response.success:
            self.node.get_logger().info(response.message)
        else:
            self.node.get_logger().warning(response.message)

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        if self.status == "walking":
            response.success, response.message = False, "refused: the robot is walking (call stop first)"
            return response
        rest = standing(self.sm, self.params, self.start_stance)
        with self.lock:
            self.stance = self.start_stance
            self.segment = _Segment(rest, self.g_last + 1)
            self._set_status("idle")
        response.success, response.message = True, "lifted back to the start, standing"
        self._log(response)
        return response

    # --- streaming ------------------------------------------------------------------------------------

    def _set_status(self, status: str) -> None:
        if status != self.status:
            self.status = status
            self._publish_status()
            if not self.closing:
                self.node.get_logger().info(f"status {status}")

    def _publish_status(self) -> None:
        if not self.closing:
            self.pub_status.publish(String(data=self.status))

    def _tick(self) -> None:
        with self.lock:
            if not self.closing:
                self._stream(self.clock.now_index())

    def _stream(self, g_now: int) -> None:
        while self.g_last < g_now:
            seg = self.segment
            end = seg.g0 + len(seg.trial) - 1
            upto = min(g_now, end) if len(seg.trial) > 1 else g_now
            upto = min(upto, self.g_last + MAX_BATCH)
            if upto > self.g_last:
                self._publish(seg, self.g_last + 1, upto)
                self.g_last = upto
            if len(seg.trial) > 1 and self.g_last >= end:
                self._finish(seg)

    def _finish(self, seg: _Segment) -> None:
        trial = seg.trial
        self.segment = _Segment(held(self.sm, self.params, trial), seg.g0 + len(trial))
        if self.status == "walking":
            self.stance = trial.final_stance
            self._set_status(trial.final_status)

    def _publish(self, seg: _Segment, first: int, last: int) -> None:
        p = self.params
        trial = seg.trial
        clamp = len(trial) - 1

        def rows(idx: np.ndarray) -> np.ndarray:
            """Trial rows of grid indices (past its end: its last sample)."""
            return np.minimum(idx - seg.g0, clamp)

        idx = due(first, last, p.decimation(p.rate_joint_states))
        if len(idx):
            s = take(trial, rows(idx), idx, p.noise, self.noise_rng)
            stamps = self.clock.stamp_ns(idx)
            m = self.m_js
            for k in range(len(idx)):
                _stamp(m.header, stamps[k])
                m.position = s.joint_pos[k].tolist()
                m.velocity = s.joint_vel[k].tolist()
                self.pub_js.publish(m)
                if p.ground_truth:
                    self._publish_truth_js(stamps[k], s, k)
        idx = due(first, last, p.decimation(p.rate_wrench))
        if len(idx):
            s = take(trial, rows(idx), idx, p.noise, self.noise_rng)
            stamps = self.clock.stamp_ns(idx)
            for k in range(len(idx)):
                for j in (0, 1):
                    m = self.m_w[j]
                    _stamp(m.header, stamps[k])
                    w = s.wrench[j, k]
                    f, t = m.wrench.force, m.wrench.torque
                    f.x, f.y, f.z, t.x, t.y, t.z = (float(w[0]), float(w[1]), float(w[2]),
                                                    float(w[3]), float(w[4]), float(w[5]))
                    self.pub_w[j].publish(m)
                if p.ground_truth:
                    m = self.m_cop
                    _stamp(m.header, stamps[k])
                    c = s.cop[k]
                    m.point.x, m.point.y, m.point.z = float(c[0]), float(c[1]), float(c[2])
                    self.pub_cop.publish(m)
        idx = due(first, last, p.decimation(p.rate_imu))
        if len(idx):
            s = take(trial, rows(idx), idx, p.noise, self.noise_rng)
            stamps = self.clock.stamp_ns(idx)
            m = self.m_imu
            for k in range(len(idx)):
                _stamp(m.header, stamps[k])
                qq, g, a = s.imu_quat[k], s.imu_gyro[k], s.imu_acc[k]
                o = m.orientation
                o.x, o.y, o.z, o.w = float(qq[0]), float(qq[1]), float(qq[2]), float(qq[3])
                av, la = m.angular_velocity, m.linear_acceleration
                av.x, av.y, av.z = float(g[0]), float(g[1]), float(g[2])
                la.x, la.y, la.z = float(a[0]), float(a[1]), float(a[2])
                self.pub_imu.publish(m)

    def _publish_truth_js(self, stamp: int, s, k: int) -> None:
        m = self.m_com
        _stamp(m.header, stamp)
        c = s.com[k]
        m.point.x, m.point.y, m.point.z = float(c[0]), float(c[1]), float(c[2])
        self.pub_com.publish(m)
        b = self.m_base
        _stamp(b.header, stamp)
        pos, qq = s.base_pos[k], s.imu_quat[k]
        pp, po = b.pose.pose.position, b.pose.pose.orientation
        pp.x, pp.y, pp.z = float(pos[0]), float(pos[1]), float(pos[2])
        po.x, po.y, po.z, po.w = float(qq[0]), float(qq[1]), float(qq[2]), float(qq[3])
        v, w = s.base_vel_body[k], s.base_omega_body[k]
        tl, ta = b.twist.twist.linear, b.twist.twist.angular
        tl.x, tl.y, tl.z = float(v[0]), float(v[1]), float(v[2])
        ta.x, ta.y, ta.z = float(w[0]), float(w[1]), float(w[2])
        self.pub_base.publish(b)

    def quiesce(self) -> None:
        """Stop streaming and let callbacks already handed to the executor's threads run out."""
        self.closing = True
        time.sleep(2 * TICK)
        with self.lock:
            pass

    def destroy(self) -> None:
        """Release the node's ROS resources (after `quiesce` and the executor's shutdown)."""
        self.closing = True
        self.node.destroy_node()
