"""The robot link: rclpy in a background thread with its own context, raw subscriptions, services, health.

This is the only conductor module that imports rclpy. Everything it hands out is plain Python data: raw CDR
bytes with the middleware's receive time (ns, system clock; the bag timestamp) to registered sinks, the controller status string, topic
health snapshots, and the results of service calls. Every call that waits on the robot takes a timeout and can
be made from any thread; no rclpy object escapes this module.

Subscriptions start reliable with a deep queue; if a publisher turns out to offer best-effort only, the
subscription is re-created best-effort so that it receives anything at all (checked once a second).

Commands (service calls, footsteps) go through a second node on their own executor thread, so that their
answers never wait behind the sensor streams: a conductor behind on a busy machine still hears the robot's
reply to stop within milliseconds of its arrival. How late the streams are taken is published on
`INTAKE_LAG_TOPIC` (seconds, ten times a second): a simulator started with `--pace-to-listener` slows down
while the conductor falls behind. A heartbeat thread notes when this process itself was held up, so that a
receive gap during such a stall is named the conductor's (`liveness.StallLog`). The trial's bags are written by
the recorder process (`conductor.run.recorder_process`), which subscribes on its own; this link feeds the monitor.
"""

from __future__ import annotations

import importlib
import os
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import rclpy
from rclpy.context import Context
from rclpy.exceptions import InvalidHandle
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from conductor.run.liveness import GAP_S, HEARTBEAT_S, Gap, SilenceClock, StallLog, classify_gap, header_stamp_ns
from conductor.run.topic_health import TopicHealth
from conductor.run.walking import CallResult
from robot_config.schema import RobotConfig, TopicSpec

if TYPE_CHECKING:
    from rcl_interfaces.msg import SetParametersResult

Sink = Callable[[str, int, bytes], None]
"""Receives (topic, receive time ns, raw CDR bytes) on the executor thread; must only enqueue."""

SUBSCRIPTION_DEPTH = 5000
DRAIN_LIMIT = 1000
HEALTH_WINDOW_S = 1.0
WATCH_PERIOD_S = 0.05
EVENTS_TOPIC = "/i3sa/events"
RTF_SUFFIX = "/real_time_factor"
CONDUCTOR_NODE = "i3sa_conductor"
COMMANDS_SUFFIX = "_commands"  # the node that calls the robot's services, on its own executor thread
INTAKE_LAG_TOPIC = "/i3sa/intake_lag"  # how late (s) the conductor takes the streams; sim/intake.py reads it
INTAKE_PERIOD_S = 0.1


@dataclass(frozen=True)
class PublisherQos:
    """The QoS a publisher offers, as plain values (names of the rclpy enums, durations in ns)."""

    history: str
    depth: int
    reliability: str
    durability: str
    deadline_ns: int
    lifespan_ns: int
    liveliness: str
    liveliness_lease_ns: int
    avoid_ros_namespace_conventions: bool


@dataclass(frozen=True)
class RealTimeFactor:
    """A simulator's clock report: sim seconds per wall second achieved, and the speed it was asked for."""

    achieved: float
    requested: float
    age_s: float

    @property
    def slipping(self) -> bool:
        """Below 90 % of the requested speed: the simulator cannot keep up with this machine."""
        return self.achieved < 0.9 * self.requested


def message_class(msgtype: str) -> type:
    """The rclpy message class of a full type name such as `sensor_msgs/msg/Imu`."""
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


class _TopicState:
    """Counters of one subscription, written by its callback on the executor thread."""

    __slots__ = ("spec", "count", "last_ns", "last_raw", "last_source_ns", "subscription", "reliable", "history",
                 "publishers", "cycle_count")

    def __init__(self, spec: TopicSpec) -> None:
        self.spec = spec
        self.count = 0
        self.last_ns = 0
        self.last_raw: bytes | None = None
        self.last_source_ns: int | None = None
        self.subscription = None
        self.reliable = True
        self.history: deque[tuple[float, int]] = deque()
        self.publishers: list = []
        self.cycle_count = 0


class RosLink:
    """A conductor's connection to one robot over ROS 2 (see the module docstring)."""

    def __init__(self, config: RobotConfig, *, node_name: str = "i3sa_conductor",
                 domain_id: int | None = None) -> None:
        self.config = config
        self.node_name = node_name
        self.domain_id = domain_id if domain_id is not None else _env_domain_id()
        self._topics = {spec.name: _TopicState(spec) for spec in config.topics.all()}
        self._sinks: tuple[Sink, ...] = ()
        self._status_listeners: tuple[Callable[[str], None], ...] = ()
        self._status: str | None = None
        self._status_ns = 0
        self._lock = threading.Lock()
        self._context: Context | None = None
        self._node: Node | None = None
        self._executor: SingleThreadedExecutor | None = None
        self._thread: threading.Thread | None = None
        self._commands: Node | None = None
        self._commands_executor: SingleThreadedExecutor | None = None
        self._commands_thread: threading.Thread | None = None
        self._running = threading.Event()
        self._clients: dict[tuple[str, str], object] = {}
        self._publishers: dict[str, object] = {}
        self._events_pub = None
        self._silence = SilenceClock(self._topics)
        self._gaps: deque[Gap] = deque(maxlen=1000)
        self._stalls = StallLog()  # when this process itself was held up (a heartbeat thread of its own)
        self._heartbeat: threading.Thread | None = None
        self._rtf: tuple[float, float, float] | None = None
        self._intake_pub = None
        self._intake_lag_ns = -1
        self._intake_next = 0.0

    # lifecycle

    def start(self) -> None:
        """Initialise the context, node, subscriptions and the executor thread."""
        if self._node is not None:
            return
        self._context = Context()
        rclpy.init(context=self._context, domain_id=self.domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self._node = Node(self.node_name, context=self._context)
        from std_msgs.msg import String

        for state in self._topics.values():
            self._subscribe(state)
        ctrl = self.config.controller
        if ctrl.status_topic:
            self._node.create_subscription(String, ctrl.status_topic, self._on_status, reliable_qos(10))
        from std_msgs.msg import Float64MultiArray

        rtf_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._node.create_subscription(Float64MultiArray, ctrl.node.rstrip("/") + RTF_SUFFIX, self._on_rtf, rtf_qos)
        self._events_pub = self._node.create_publisher(String, EVENTS_TOPIC, reliable_qos(100))
        from std_msgs.msg import Float64

        self._intake_pub = self._node.create_publisher(Float64, INTAKE_LAG_TOPIC, 1)
        self._node.create_timer(1.0, self._refresh_graph)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._commands = Node(self.node_name + COMMANDS_SUFFIX, context=self._context)
        self._commands_executor = SingleThreadedExecutor(context=self._context)
        self._commands_executor.add_node(self._commands)
        self._running.set()
        self._thread = threading.Thread(target=self._spin, name="ros-link", daemon=True)
        self._thread.start()
        self._commands_thread = threading.Thread(target=self._spin_commands, name="ros-commands", daemon=True)
        self._commands_thread.start()
        self._heartbeat = threading.Thread(target=self._beat, name="ros-heartbeat", daemon=True)
        self._heartbeat.start()

    def close(self) -> None:
        """Stop the executor thread and shut the context down (idempotent)."""
        if self._node is None:
            return
        self._running.clear()
        for thread in (self._thread, self._commands_thread, self._heartbeat):
            if thread:
                thread.join(timeout=2.0)
        try:
            self._commands_executor.shutdown(timeout_sec=1.0)
            self._commands.destroy_node()
            self._executor.shutdown(timeout_sec=1.0)
            self._node.destroy_node()
        finally:
            self._context.try_shutdown()
            self._node = self._commands = None

    def __enter__(self) -> RosLink:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _spin(self) -> None:
        next_watch = time.monotonic()
        while self._running.is_set() and self._context.ok():
            try:
                self._executor.spin_once(timeout_sec=WATCH_PERIOD_S)
                now = time.monotonic()
                if now >= next_watch:
                    self._watch_cycle(now)
                    next_watch = now + WATCH_PERIOD_S
            except Exception:  # noqa: BLE001 - a failing callback must not kill the link thread
                if not self._running.is_set():
                    break

    def _beat(self) -> None:
        """Tick `HEARTBEAT_S` apart: a gap between ticks is a time this process itself was held up."""
        while self._running.is_set():
            self._stalls.tick(time.time_ns())
            time.sleep(HEARTBEAT_S)

    def _spin_commands(self) -> None:
        while self._running.is_set() and self._context.ok():
            try:
                self._commands_executor.spin_once(timeout_sec=WATCH_PERIOD_S)
            except Exception:  # noqa: BLE001 - a failing callback must not kill the command thread
                if not self._running.is_set():
                    break

    def _watch_cycle(self, now: float) -> None:
        """Drain every subscription, then count silence (on the executor thread, so callbacks never overlap)."""
        for state in self._topics.values():
            _drain(state.subscription, lambda raw, info, _s=state: self._deliver(_s, raw, info))
        arrived = []
        for name, state in self._topics.items():
            if state.count != state.cycle_count:
                state.cycle_count = state.count
                arrived.append(name)
        with self._lock:
            self._silence.cycle(now, arrived)
        if now >= self._intake_next:
            self._publish_intake()
            self._intake_next = now + INTAKE_PERIOD_S

    def _publish_intake(self) -> None:
        """Publish the latest lag (receive time minus the robot's send time) seen since the last report."""
        from std_msgs.msg import Float64

        lag, self._intake_lag_ns = self._intake_lag_ns, -1
        if lag >= 0 and self._intake_pub is not None:
            self._intake_pub.publish(Float64(data=lag / 1e9))

    # data

    def add_sink(self, sink: Sink) -> None:
        """Receive every raw message of every configured topic (on the executor thread)."""
        with self._lock:
            self._sinks = self._sinks + (sink,)

    def remove_sink(self, sink: Sink) -> None:
        """Stop feeding `sink` (compared by equality, so a bound method passed again matches)."""
        with self._lock:
            self._sinks = tuple(s for s in self._sinks if s != sink)

    def add_status_listener(self, listener: Callable[[str], None]) -> None:
        """Be told every controller status string (on the executor thread)."""
        with self._lock:
            self._status_listeners = self._status_listeners + (listener,)

    @property
    def controller_status(self) -> str | None:
        """The last status the controller published, None before the first."""
        return self._status

    @property
    def controller_status_ns(self) -> int:
        """When (ns, system clock) the last status arrived, 0 before the first."""
        return self._status_ns

    def _subscribe(self, state: _TopicState) -> None:
        def on_message(raw: bytes, info: dict, _state: _TopicState = state) -> None:
            self._deliver(_state, raw, info)
            _drain(_state.subscription, lambda r, i: self._deliver(_state, r, i))

        qos = reliable_qos(SUBSCRIPTION_DEPTH) if state.reliable else best_effort_qos(SUBSCRIPTION_DEPTH)
        state.subscription = self._node.create_subscription(
            message_class(state.spec.type), state.spec.name, on_message, qos, raw=True)

    def _deliver(self, state: _TopicState, raw: bytes, info: dict) -> None:
        """Count one message, note a long receive gap with the robot's stamps, hand it to the sinks."""
        now = time.time_ns()
        source = info.get("source_timestamp") or None
        if state.last_ns and now - state.last_ns > GAP_S * 1e9:
            self._note_gap(state, now, raw, source)
        if source and now - source > self._intake_lag_ns:
            self._intake_lag_ns = now - source
        state.count += 1
        state.last_ns = now
        state.last_raw = raw
        state.last_source_ns = source
        t = info.get("received_timestamp") or now
        for sink in self._sinks:
            sink(state.spec.name, t, raw)

    def _note_gap(self, state: _TopicState, now: int, raw: bytes, source: int | None) -> None:
        source_gap = (source - state.last_source_ns) / 1e9 if source and state.last_source_ns else None
        stamp, before = header_stamp_ns(raw), header_stamp_ns(state.last_raw) if state.last_raw else None
        stamp_gap = (stamp - before) / 1e9 if stamp is not None and before is not None else None
        held = self._stalls.held_up_s(state.last_ns, now)
        self._gaps.append(classify_gap(state.spec.name, (now - state.last_ns) / 1e9, source_gap, stamp_gap, held))

    def _on_rtf(self, msg) -> None:
        values = list(msg.data)
        if len(values) >= 2:
            self._rtf = (float(values[0]), float(values[1]), time.monotonic())

    def _on_status(self, msg) -> None:
        self._status = msg.data
        self._status_ns = time.time_ns()
        for listener in self._status_listeners:
            listener(msg.data)

    def _refresh_graph(self) -> None:
        """Once a second on the executor thread: publisher infos, and best-effort fallback."""
        for state in self._topics.values():
            infos = self._node.get_publishers_info_by_topic(state.spec.name)
            state.publishers = infos
            offers_best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos)
            if state.reliable and offers_best_effort:
                self._node.destroy_subscription(state.subscription)
                state.reliable = False
                self._subscribe(state)

    # health

    def health(self) -> list[TopicHealth]:
        """A snapshot per configured topic; the rate is over the last second of calls to this method."""
        now = time.monotonic()
        now_ns = time.time_ns()
        with self._lock:
            silence = self._silence.silence()
            heard = {name: self._silence.heard(name) for name in self._topics}
        out = []
        for state in self._topics.values():
            count = state.count
            state.history.append((now, count))
            while len(state.history) > 2 and now - state.history[1][0] >= HEALTH_WINDOW_S:
                state.history.popleft()
            t0, c0 = state.history[0]
            rate = (count - c0) / (now - t0) if now - t0 > 0.05 else 0.0
            age = (now_ns - state.last_ns) / 1e9 if state.last_ns else None
            infos = list(state.publishers)
            out.append(TopicHealth(
                name=state.spec.name, type=state.spec.type, required=state.spec.required,
                max_silence=state.spec.max_silence, count=count, rate_hz=rate, age_s=age,
                publishers=len(infos), published_types=tuple(sorted({i.topic_type for i in infos})),
                silence_s=silence.get(state.spec.name, 0.0), heard=heard.get(state.spec.name, False),
                publisher_nodes=tuple(sorted(_node_name(i) for i in infos)),
                message_bytes=len(state.last_raw) if state.last_raw else 0,
            ))
        return out

    def silence(self) -> dict[str, float]:
        """Seconds each topic has been silent while the link watched it, after draining (`conductor.run.liveness`)."""
        with self._lock:
            return self._silence.silence()

    def take_gaps(self) -> list[Gap]:
        """Receive gaps noted since the last call, each classified as the conductor's lag or the robot's."""
        out = []
        while self._gaps:
            out.append(self._gaps.popleft())
        return out

    @property
    def real_time_factor(self) -> RealTimeFactor | None:
        """The simulator's last clock report on `<controller node>/real_time_factor`, None from a real robot."""
        rtf = self._rtf
        if rtf is None:
            return None
        return RealTimeFactor(rtf[0], rtf[1], time.monotonic() - rtf[2])

    def publisher_qos(self, topic: str) -> list[PublisherQos]:
        """The QoS offered by the topic's current publishers (for the bag's offered_qos_profiles)."""
        infos = self._node.get_publishers_info_by_topic(topic) if self._node else []
        return [_plain_qos(i.qos_profile) for i in infos]

    def wait_for_publishers(self, timeout: float) -> bool:
        """Wait until every required topic has a publisher; True when they all do."""
        deadline = time.monotonic() + timeout
        required = [s.spec.name for s in self._topics.values() if s.spec.required]
        while True:
            if all(self._node.get_publishers_info_by_topic(t) for t in required):
                return True
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.05)

    # commands

    def has_service(self, name: str) -> bool:
        """Whether a server for `name` is on the graph now."""
        if self._node is None:
            return False
        return any(n == name for n, _types in self._node.get_service_names_and_types())

    def service_types(self, name: str) -> list[str]:
        """The types service `name` is offered with on the graph now (empty when nobody offers it)."""
        if self._node is None:
            return []
        return sorted({t for n, types in self._node.get_service_names_and_types() if n == name for t in types})

    def service_servers(self, name: str) -> list[str]:
        """The nodes that offer service `name` (more than one: two robots answer)."""
        if self._node is None:
            return []
        nodes = []
        for node, namespace in self._node.get_node_names_and_namespaces():
            try:
                services = self._node.get_service_names_and_types_by_node(node, namespace)
            except Exception:  # noqa: BLE001 - a node that left the graph meanwhile
                continue
            if any(n == name for n, _types in services):
                nodes.append(_join(namespace, node))
        return sorted(nodes) if nodes else ["(unknown node)"] * self._node.count_services(name)

    def other_conductors(self) -> list[str]:
        """Other i3sa conductors on this ROS domain (each would command the same robot)."""
        if self._node is None:
            return []
        names = [_join(ns, n) for n, ns in self._node.get_node_names_and_namespaces() if n == self.node_name]
        return names[1:]

    def publish_event(self, text: str) -> None:
        """Publish one annotation (JSON text) on /i3sa/events."""
        from std_msgs.msg import String

        if self._events_pub is not None:
            self._events_pub.publish(String(data=text))

    def call_trigger(self, service: str, timeout: float) -> CallResult:
        """Call a std_srvs/Trigger service; never blocks longer than `timeout` seconds."""
        from std_srvs.srv import Trigger

        return self._call(Trigger, service, Trigger.Request(), timeout,
                          lambda r: CallResult(bool(r.success), r.message))

    def set_parameters(self, node: str, values: dict[str, int | float], timeout: float) -> CallResult:
        """Set parameters on a node through its `<node>/set_parameters` service."""
        from rcl_interfaces.srv import SetParameters

        request = SetParameters.Request(
            parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in values.items()])

        return self._call(SetParameters, f"{node.rstrip('/')}/set_parameters", request, timeout,
                          lambda r: parameters_result(list(values), r.results))

    def publish_path(self, topic: str, frame_id: str, poses: Sequence[tuple[float, float, float, str]],
                     timeout: float) -> CallResult:
        """Publish a nav_msgs/Path of (x, y, yaw, frame_id) footsteps; success once every subscriber acked it.

        A plan nobody received must not read as a walk started, and a stop sent next must not overtake it.
        """
        import math

        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Path
        from rclpy.duration import Duration

        if self._node is None:
            return CallResult(False, "link not started")
        deadline = time.monotonic() + timeout
        with self._lock:
            pub = self._publishers.get(topic)
            if pub is None:
                qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
                pub = self._publishers[topic] = self._commands.create_publisher(Path, topic, qos)
        if not _wait_for(lambda: pub.get_subscription_count() > 0, deadline):
            return CallResult(False, f"nothing subscribes to {topic} after {timeout:g} s: the plan was not sent",
                              answered=False)
        path = Path()
        path.header.frame_id = frame_id
        path.header.stamp = self._node.get_clock().now().to_msg()
        for x, y, yaw, side in poses:
            pose = PoseStamped()
            pose.header.frame_id = side
            pose.header.stamp = path.header.stamp
            pose.pose.position.x, pose.pose.position.y = float(x), float(y)
            pose.pose.orientation.z, pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            path.poses.append(pose)
        pub.publish(path)
        left = max(0.0, deadline - time.monotonic())
        if not pub.wait_for_all_acked(Duration(seconds=left)):
            return CallResult(False, f"the plan of {len(poses)} footsteps on {topic} was not acknowledged "
                                     f"within {timeout:g} s: it may or may not have reached the robot")
        return CallResult(True, f"the robot received a plan of {len(poses)} footsteps on {topic}")

    def _call(self, srv_type, name: str, request, timeout: float, convert) -> CallResult:
        if self._node is None:
            return CallResult(False, "link not started")
        deadline = time.monotonic() + timeout
        with self._lock:
            client = self._clients.get((name, srv_type.__name__))
            if client is None:
                client = self._clients[(name, srv_type.__name__)] = self._commands.create_client(srv_type, name)
        if not _wait_for(client.service_is_ready, deadline):
            return CallResult(False, f"service {name} not available", answered=False)
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _f: done.set())
        if not done.wait(max(0.0, deadline - time.monotonic())):
            future.cancel()
            client.remove_pending_request(future)
            return CallResult(False, f"service {name} did not answer within {timeout:g} s", answered=False,
                              timed_out=True)
        if future.exception() is not None:
            return CallResult(False, f"service {name} failed: {future.exception()}")
        return convert(future.result())


def parameters_result(names: Sequence[str], results: Sequence[SetParametersResult]) -> CallResult:
    """A `SetParameters` reply (one `SetParametersResult` per parameter, in request order) as a `CallResult`: the
    refused ones named; a reply without one result per parameter fails, so no unanswered parameter reads as set."""
    if len(results) != len(names):
        return CallResult(False, f"{len(results)} results for {len(names)} parameters")
    failed = [f"{k}: {r.reason}" for k, r in zip(names, results, strict=True) if not r.successful]
    return CallResult(not failed, "; ".join(failed) or "parameters set")


def _wait_for(condition: Callable[[], bool], deadline: float, poll: float = 0.02) -> bool:
    """Poll `condition()` until it holds (True) or monotonic time passes `deadline` (False)."""
    while not condition():
        if time.monotonic() >= deadline:
            return False
        time.sleep(poll)
    return True


def _drain(subscription, deliver: Callable[[bytes, dict], None]) -> None:
    """Take every message already queued on `subscription` and deliver it, without a trip through the executor.

    The rclpy executor spends ~100 us of Python per message (wait set, task, coroutine); taking the backlog
    here with the same call the executor uses (`handle.take_message`) costs a few us each. A subscription
    without that handle (another rclpy) is simply left to the executor.
    """
    handle = getattr(subscription, "handle", None)
    take = getattr(handle, "take_message", None)
    if take is None:
        return
    try:
        with handle:
            for _ in range(DRAIN_LIMIT):
                taken = take(subscription.msg_type, True)
                if taken is None:
                    return
                deliver(taken[0], taken[1])
    except InvalidHandle:
        return


def _join(namespace: str, node: str) -> str:
    return f"{namespace.rstrip('/')}/{node}"


UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""The name rmw gives an endpoint whose node it has not yet learnt (discovery of the two arrives apart)."""


def _node_name(info) -> str:
    """The endpoint's node, `/ns/name`; `a node not yet named` while discovery has not told its name."""
    name = getattr(info, "node_name", "?") or "?"
    if name == UNKNOWN_NODE:
        return "a node not yet named"
    return _join(getattr(info, "node_namespace", "/") or "/", name)


def reliable_qos(depth: int) -> QoSProfile:
    """Reliable, volatile, keeping the last `depth` messages: a sensor subscription that waits for nothing."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def best_effort_qos(depth: int) -> QoSProfile:
    """`reliable_qos` for a publisher that offers best effort only."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def _plain_qos(qos: QoSProfile) -> PublisherQos:
    return PublisherQos(
        history=qos.history.name, depth=int(qos.depth), reliability=qos.reliability.name,
        durability=qos.durability.name, deadline_ns=int(qos.deadline.nanoseconds),
        lifespan_ns=int(qos.lifespan.nanoseconds), liveliness=qos.liveliness.name,
        liveliness_lease_ns=int(qos.liveliness_lease_duration.nanoseconds),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions),
    )


def _env_domain_id() -> int | None:
    value = os.environ.get("ROS_DOMAIN_ID", "").strip()
    return int(value) if value.isdigit() else None
