"""An in-process stand-in for `conductor.run.ros_link.RosLink`: scripted walks, no ROS, for session-runner tests.

Each start call pops the next scripted result: `success` (status walking, then done), `fall` (walking, then
fallen), `silent` (every sensor stops: link loss), `refuse` (the start service says no), `long` (walking until
stop is called, then idle) or `unplannable` (planning, then idle: the plan failed). Sensors are published at
`rate` Hz to the sinks.
"""

from __future__ import annotations

import threading
import time

from conductor.run.bag_writer import typestore
from conductor.run.topic_health import TopicHealth
from conductor.run.walking import CallResult

WALK_S = 0.15


def sample_bytes(msgtype: str) -> bytes:
    """CDR bytes of a default message of `msgtype`, with F_z = 200 N for wrenches and an upright IMU."""
    store = typestore()
    msg = _default(store, msgtype)
    if msgtype == "geometry_msgs/msg/WrenchStamped":
        msg.wrench.force.z = 200.0
    if msgtype == "sensor_msgs/msg/Imu":
        msg.orientation.w = 1.0
    return bytes(store.serialize_cdr(msg, msgtype))


def _default(store, msgtype: str):
    """A message with every field at its zero value (rosbags classes need every field)."""
    import numpy as np

    cls = store.types[msgtype]
    _consts, fields = store.fielddefs[msgtype]
    values = {}
    for name, desc in fields:
        kind, spec = desc
        if kind == 1:  # base type
            base = spec[0] if isinstance(spec, tuple) else spec
            values[name] = "" if base == "string" else (False if base == "bool" else 0)
        elif kind == 2:  # nested message
            values[name] = _default(store, spec)
        elif kind == 3:  # fixed array
            sub, length = spec
            values[name] = np.zeros(length) if sub[0] == 1 else [_default(store, sub[1]) for _ in range(length)]
        else:  # sequence
            sub, _bound = spec
            values[name] = np.zeros(0) if sub[0] == 1 and sub[1] not in ("string",) else []
    return cls(**values)


_RUNNING: set[FakeLink] = set()


def close_all() -> None:
    """Close every fake link still publishing (a runner does not close a link it was given)."""
    links = list(_RUNNING)
    for link in links:
        link.close()
    for link in links:
        if link.thread is not None:
            link.thread.join(timeout=5)


class FakeLink:
    """Duck-typed RosLink (see the module docstring)."""

    def __init__(self, config, plan: list[str], rate: float = 200.0) -> None:
        self.config = config
        self.plan = list(plan)
        self.rate = rate
        self.topics = {t.name: t for t in config.topics.all()}
        self.payload = {t.name: sample_bytes(t.type) for t in config.topics.all() if t.required}
        self.last = {name: 0 for name in self.topics}
        self.sinks: list = []
        self.status_listeners: list = []
        self.calls: list[str] = []
        self.published: list[str] = []
        self.gaps: list = []  # receive gaps (conductor.run.liveness.Gap) the next take_gaps() hands over
        self.silent = False
        self.controller_status: str | None = None
        self.controller_status_ns = 0
        self.closed = threading.Event()
        self.stopped = threading.Event()
        self.thread: threading.Thread | None = None

    def start(self) -> None:
        self.thread = threading.Thread(target=self._publish, daemon=True)
        _RUNNING.add(self)
        self.thread.start()

    def close(self) -> None:
        self.closed.set()
        _RUNNING.discard(self)

    def _publish(self) -> None:
        while not self.closed.is_set():
            if not self.silent:
                for name, data in self.payload.items():
                    t = time.time_ns()
                    self.last[name] = t
                    for sink in list(self.sinks):
                        sink(name, t, data)
            time.sleep(1.0 / self.rate)

    def add_sink(self, sink) -> None:
        self.sinks.append(sink)

    def remove_sink(self, sink) -> None:
        self.sinks = [s for s in self.sinks if s != sink]

    def add_status_listener(self, listener) -> None:
        self.status_listeners.append(listener)

    def _status(self, text: str) -> None:
        self.controller_status = text
        self.controller_status_ns = time.time_ns()
        for listener in self.status_listeners:
            listener(text)

    def health(self) -> list[TopicHealth]:
        now = time.time_ns()
        out = []
        for name, spec in self.topics.items():
            age = (now - self.last[name]) / 1e9 if self.last[name] else None
            out.append(TopicHealth(name, spec.type, spec.required, spec.max_silence, count=0, rate_hz=self.rate,
                                   age_s=age, publishers=1, published_types=(), silence_s=age or 0.0,
                                   heard=age is not None, publisher_nodes=("/fake",),
                                   message_bytes=len(self.payload.get(name, b""))))
        return out

    def silence(self):
        """Wall-clock silence per topic (this stand-in never lags)."""
        now = time.time_ns()
        return {name: (now - t) / 1e9 for name, t in self.last.items() if t}

    def take_gaps(self):
        gaps, self.gaps = self.gaps, []
        return gaps

    real_time_factor = None

    def service_servers(self, name: str):
        return ["/fake"]

    def other_conductors(self):
        return []

    def publisher_qos(self, topic):
        return []

    def has_service(self, name: str) -> bool:
        return not self.silent

    def service_types(self, name: str) -> list[str]:
        return [] if self.silent else ["std_srvs/srv/Trigger"]

    def publish_event(self, text: str) -> None:
        self.published.append(text)

    def set_parameters(self, node, values, timeout):
        self.calls.append("params")
        return CallResult(True, "set")

    def publish_path(self, topic, frame_id, poses, timeout):
        self.calls.append("path")
        return CallResult(True, "received")

    def call_trigger(self, service: str, timeout: float) -> CallResult:
        action = service.rsplit("/", 1)[-1]
        self.calls.append(action)
        if self.silent:
            time.sleep(min(timeout, 0.05))
            return CallResult(False, f"service {service} not available")
        if action == "start":
            result = self.plan.pop(0)
            if result == "refuse":
                return CallResult(False, "refused: bad walking parameters")
            self.stopped.clear()
            threading.Thread(target=self._walk, args=(result,), daemon=True).start()
        elif action == "stop":
            self.stopped.set()
        return CallResult(True, action)

    def _walk(self, result: str) -> None:
        if result == "unplannable":
            self._status("planning")
            time.sleep(WALK_S)
            self._status("idle")
            return
        self._status("walking")
        if result == "long":
            self.stopped.wait(60.0)
            self._status("idle")
            return
        time.sleep(WALK_S)
        if result == "silent":
            self.silent = True
        else:
            self._status("done" if result == "success" else "fallen")
