"""The recorder process: takes every sensor message from DDS with its own interpreter, writes the open bag.

A robot never slows down for a late conductor, so the recording runs where nothing else of the conductor can
starve it: a process of its own (its own GIL, away from the TUI, the monitor and the analysis), with raw
subscriptions deep enough for a long stall (`depth` messages per topic) and an intake thread that takes the
bytes straight from each subscription (`take_message`, no executor, no deserialising) into the open
`TrialRecorder`. Subscriptions last the whole session, so a bag opened for a trial starts at once.

A bag is closed only once every topic has delivered what the robot sent before the conductor asked
(`CloseBag.until_ns`, by the middleware's source timestamps), within `CATCH_UP_S`: data that arrives late is
still recorded, not cut off. A topic still arriving then, but behind, is cut, and counted: the messages it would
have had up to `until_ns` (at its rate by source timestamps) go into the bag's account as missing (`cut_at_end`). When the conductor dies (its socket closes, or the parent pid changes) the open
bag is closed as it stands and the process ends. Run by `conductor.run.recorder_process`, never by hand:
`python -m conductor.run.recorder_service FD`.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from multiprocessing.connection import Connection

from conductor.run.recorder import TrialRecorder, WriteFailure
from conductor.run.recorder_messages import (
    Annotate,
    CloseBag,
    Failed,
    OpenBag,
    Progress,
    Quit,
    Ready,
    Reply,
    Stall,
    Subscribe,
)

CATCH_UP_S = 2.0
MATCH_WAIT_S = 5.0
"""A bag opens once the recorder's own readers have matched every publisher the conductor already sees (its
own discovery can lag the conductor's on a busy machine), or after this long, saying which are not matched."""
"""Longest wait at close for messages the robot sent before the close was asked."""
IDLE_S = 0.002
"""The intake rests this long when no subscription had anything."""
GRAPH_PERIOD_S = 1.0
LAG_REPORT_NS = 250_000_000
"""An intake this far behind the robot's send times is said in the log."""
PARENT_CHECK_S = 0.5


class _Topic:
    """One subscription and what the intake has seen on it."""

    __slots__ = ("name", "type", "subscription", "reliable", "first_source_ns", "last_source_ns", "taken")

    def __init__(self, name: str, msgtype: str) -> None:
        self.name, self.type = name, msgtype
        self.subscription = None
        self.reliable = True
        self.first_source_ns = 0
        self.last_source_ns = 0
        self.taken = 0

    def behind(self, until_ns: int) -> tuple[int, float] | None:
        """What this topic still owes up to `until_ns` (source clock): (messages at its mean rate, seconds), None
        when it is there or has no rate yet."""
        if not self.taken or self.last_source_ns >= until_ns or self.taken < 2:
            return None
        period = (self.last_source_ns - self.first_source_ns) / (self.taken - 1)
        seconds = (until_ns - self.last_source_ns) / 1e9
        return (int(seconds * 1e9 // period) if period > 0 else 0), round(seconds, 3)


class RecorderService:
    """The intake thread and the open bag of the recorder process."""

    def __init__(self, setup: Subscribe, send) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        self._send = send
        self.depth = setup.depth
        self._context = Context()
        rclpy.init(context=self._context, domain_id=setup.domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self._node = Node("i3sa_recorder", context=self._context)
        self._topics = [_Topic(name, msgtype) for name, msgtype in setup.topics]
        for topic in self._topics:
            self._subscribe(topic)
        self._bag: TrialRecorder | None = None
        self._lag_ns, self._lag_topic = 0, ""
        self._stall_until = 0.0
        self._running = threading.Event()
        self._running.set()
        self._thread = threading.Thread(target=self._intake, name="recorder-intake", daemon=True)
        self._thread.start()

    def _subscribe(self, topic: _Topic) -> None:
        from conductor.run.ros_link import best_effort_qos, message_class, reliable_qos

        qos = reliable_qos(self.depth) if topic.reliable else best_effort_qos(self.depth)
        topic.subscription = self._node.create_subscription(message_class(topic.type), topic.name,
                                                            lambda _m: None, qos, raw=True)

    def _intake(self) -> None:
        next_graph = time.monotonic() + GRAPH_PERIOD_S
        while self._running.is_set():
            if self._stall_until > time.monotonic():
                time.sleep(0.01)
                continue
            taken = 0
            for topic in self._topics:
                taken += self._take(topic)
            now = time.monotonic()
            if now >= next_graph:
                self._refresh_graph()
                self._report_lag()
                next_graph = now + GRAPH_PERIOD_S
            if not taken:
                time.sleep(IDLE_S)

    def _take(self, topic: _Topic) -> int:
        """Take every message queued on `topic`'s subscription; how many."""
        from rclpy.exceptions import InvalidHandle

        subscription = topic.subscription
        handle = subscription.handle
        n = 0
        try:
            with handle:
                while True:
                    taken = handle.take_message(subscription.msg_type, True)
                    if taken is None:
                        break
                    raw, info = taken
                    n += 1
                    now = time.time_ns()
                    topic.last_source_ns = info.get("source_timestamp") or now
                    if not topic.first_source_ns:
                        topic.first_source_ns = topic.last_source_ns
                    if now - topic.last_source_ns > self._lag_ns:
                        self._lag_ns, self._lag_topic = now - topic.last_source_ns, topic.name
                    bag = self._bag
                    if bag is not None:
                        bag.put(topic.name, info.get("received_timestamp") or now, raw)
        except InvalidHandle:
            pass
        topic.taken += n
        return n

    def _report_lag(self) -> None:
        """Say in the log (stderr) when the intake took messages late: how late, the longest of the last second."""
        lag, self._lag_ns = self._lag_ns, 0
        if lag > LAG_REPORT_NS:
            print(f"i3sa recorder: intake up to {lag / 1e9:.2f} s behind the robot ({self._lag_topic})",
                  file=sys.stderr, flush=True)

    def _refresh_graph(self) -> None:
        """Re-subscribe best-effort to a topic whose publisher offers only that (else nothing would arrive)."""
        from rclpy.qos import ReliabilityPolicy

        for topic in self._topics:
            if not topic.reliable:
                continue
            infos = self._node.get_publishers_info_by_topic(topic.name)
            if any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos):
                old = topic.subscription
                topic.reliable = False
                self._subscribe(topic)
                self._node.destroy_subscription(old)

    # requests

    def open_bag(self, request: OpenBag) -> int:
        """Start a bag; the recording's start time (ns)."""
        if self._bag is not None:
            raise RuntimeError(f"a bag is open already: {self._bag.path}")
        self._await_publishers({t.name for t in request.topics if t.qos})
        bag = TrialRecorder(request.path, request.topics, request.custom_data, compression=request.compression,
                            on_error=self._failed)
        bag.open()
        self._bag = bag
        return bag.started_ns

    def _await_publishers(self, seen: set[str], timeout: float = MATCH_WAIT_S) -> None:
        """Wait (bounded) until the readers of the topics in `seen` have matched a publisher; say which did not."""
        deadline = time.monotonic() + timeout
        while True:
            unmatched = sorted(t.name for t in self._topics if t.name in seen and not _matched(t))
            if not unmatched or time.monotonic() >= deadline:
                break
            time.sleep(0.02)
        if unmatched:
            print(f"i3sa recorder: after {timeout:g} s not yet receiving {', '.join(unmatched)}, which the conductor"
                  " sees published: the bag starts without them", file=sys.stderr, flush=True)

    def _failed(self, failure: WriteFailure) -> None:
        self._send(Failed(failure))

    def annotate(self, request: Annotate) -> None:
        if self._bag is not None:
            self._bag.annotate_text(request.text, request.t_ns)

    def stall(self, request: Stall) -> None:
        self._stall_until = time.monotonic() + request.seconds

    def progress(self) -> tuple[dict, object] | None:
        bag = self._bag
        return None if bag is None else (bag.counts, bag.loss())

    def close_bag(self, request: CloseBag):
        """Wait (bounded) for what the robot sent before `until_ns`, then close the bag; its summary."""
        bag = self._bag
        if bag is None:
            return None
        cut = self._catch_up(request.until_ns) if request.until_ns else {}
        self._bag = None
        return bag.close(final=dict(request.final), cut=cut)

    def _catch_up(self, until_ns: int) -> dict[str, tuple[int, float]]:
        """Wait up to `CATCH_UP_S` for every topic to deliver what was sent before `until_ns`; what the topics still
        behind then owe (`_Topic.behind`), by name."""
        deadline = time.monotonic() + CATCH_UP_S
        began = {t.name: t.last_source_ns for t in self._topics}
        while True:
            behind = {t.name: owed for t in self._topics if (owed := t.behind(until_ns)) is not None}
            if not behind or time.monotonic() >= deadline:
                break
            time.sleep(0.01)
        # a topic that delivered nothing more while waited for fell silent (the link's watch judges silence); one
        # that kept arriving, too late for the close, is cut: what it still owed is counted
        arriving = {t.name for t in self._topics if t.last_source_ns != began[t.name]}
        return {name: owed for name, owed in behind.items() if owed[0] > 0 and name in arriving}

    def close(self) -> None:
        """Close an open bag as it stands, stop the intake, leave ROS."""
        bag, self._bag = self._bag, None
        if bag is not None:
            bag.close()
        self._running.clear()
        self._thread.join(timeout=2.0)
        try:
            self._node.destroy_node()
        finally:
            self._context.try_shutdown()


def _matched(topic: _Topic) -> bool:
    """Whether the topic's reader has matched a publisher (False while the intake swaps that reader)."""
    from rclpy.exceptions import InvalidHandle

    try:
        return topic.subscription.get_publisher_count() > 0
    except InvalidHandle:
        return False


def serve(conn: Connection) -> None:
    """Answer the conductor's requests until it quits or dies."""
    lock = threading.Lock()

    def send(message) -> None:
        with lock:
            try:
                conn.send(message)
            except OSError:
                pass

    setup = conn.recv()
    service = RecorderService(setup, send)
    send(Ready(os.getpid()))
    parent = os.getppid()
    try:
        while True:
            if not conn.poll(PARENT_CHECK_S):
                if os.getppid() != parent:
                    return
                continue
            try:
                request = conn.recv()
            except (EOFError, OSError):
                return
            if isinstance(request, Annotate):
                service.annotate(request)
                continue
            try:
                value = _answer(service, request)
            except Exception as exc:  # noqa: BLE001 - every failure goes back to the conductor as text
                send(Reply(request.id, error=f"{type(exc).__name__}: {exc}" if not str(exc) else str(exc)))
            else:
                send(Reply(request.id, value))
            if isinstance(request, Quit):
                return
    finally:
        service.close()


def _answer(service: RecorderService, request):
    if isinstance(request, OpenBag):
        return service.open_bag(request)
    if isinstance(request, Progress):
        return service.progress()
    if isinstance(request, CloseBag):
        return service.close_bag(request)
    if isinstance(request, Stall):
        return service.stall(request)
    if isinstance(request, Quit):
        return None
    raise ValueError(f"unknown request {type(request).__name__}")


def main(argv: list[str]) -> int:
    # Ctrl-C in the operator's terminal reaches the whole process group: the conductor closes the bag itself
    # (with the trial's outcome) and then tells this process to quit.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    serve(Connection(int(argv[0])))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
