"""The trial recorder: one MCAP rosbag2 per trial attempt, written from raw CDR bytes by one writer thread.

Producers (the rclpy callbacks) only `put()` `(topic, receive time ns, bytes)` on a bounded queue; the writer
thread owns the rosbags writer from open to close, writes in arrival order, and closes the pending MCAP chunk
every `flush_period` seconds so that a crash of the process loses at most about that much. A write failure
(disk full, I/O error) or a writer so far behind that the queue fills stops the recording at once: what was
flushed stays readable, later messages are dropped (memory stays flat), and `on_error` is told once, with a
`WriteFailure` naming the cause in words and how many seconds were recorded. The conductor's
annotations (`annotate()`) go into the bag on `/i3sa/events` (std_msgs/String, one JSON object each); the
first one, `recording_started`, repeats the bag's custom data so that a crashed bag can be rebuilt with it.
Chunks are zstd-compressed unless `compression="none"` (default: `bag_writer.default_compression()`).
`close(final=...)` adds the trial's outcome to the custom data as the bag closes (`analysis.outcomes.outcome_record`:
outcome, detected outcome, invalid reason, notes, tipping time), the same fields as the final `outcome` event,
so a bag analysed on its own tells the truth; `stamp_closed_bag` does it for a bag closed before its outcome
was entered (a trial resumed after a crash, a conductor closed while the trial awaited its outcome).
A bag whose directory vanishes (deleted, moved, replaced, its file deleted) or becomes unwritable while it records
is noticed at the next flush (`conductor.run.bag_place`): the recording stops as on a write error, and what it
recorded is kept if it can be — closed into its directory made again (or beside it, `<bag>.rescued`, when another
directory took the path), or, in an unwritable directory, closed in place without its metadata.yaml for the
crash recovery — and the summary says where (`RecordingSummary.kept`).
Every message of a topic whose type starts with a std_msgs/Header is counted by its header stamp
(`analysis.message_loss`): at close the bag states per topic the messages expected and recorded and where the
holes are, as the custom data `message_loss` and a `recording_summary` event, and the summary returns it. A
stream the recorder had to cut at close (`close(cut=...)`: still behind what the robot had sent) counts what it
owed as missing too (`cut_at_end`, `cut_at_end_s`), so "all messages recorded" is said only when they were.
"""

from __future__ import annotations

import errno
import json
import queue
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from analysis.message_loss import LossReport, StreamTally, report_of
from analysis.outcomes import EVENTS_TOPIC, custom_data_of
from analysis.ratios import ratio_text
from conductor.run.bag_place import (
    UNWRITABLE,
    BagPlace,
    PlaceProblem,
    copy_open_file,
    open_for_reading,
    place_of,
    place_problem,
    rescue_target,
)
from conductor.run.bag_writer import FlushingWriter, default_compression, rosbags_qos, typestore
from conductor.run.liveness import header_stamp_ns

METADATA = "metadata.yaml"
LOSS_KEY = "message_loss"
EVENTS_TYPE = "std_msgs/msg/String"
FLUSH_PERIOD_S = 0.25
MAX_QUEUED = 1_000_000  # messages waiting for the writer: ~40 s of a sim at 8x (25,000 msgs/s), a few hundred MB at most
_STOP = object()
_FLUSH = object()
_CAUSES = {errno.ENOSPC: "disk full", errno.EDQUOT: "disk quota exceeded", errno.EIO: "disk I/O error",
           errno.EROFS: "the data directory is read-only"}


@dataclass(frozen=True)
class WriteFailure:
    """Why a recording stopped: the cause in words, the error as raised, and seconds recorded before it."""

    cause: str
    error: str
    recorded_s: float


def write_cause(exc: BaseException) -> str:
    """A write error in the operator's words: `disk full`, `disk I/O error`, ... or the exception itself."""
    code = getattr(exc, "errno", None)
    if code in _CAUSES:
        return _CAUSES[code]
    return f"{type(exc).__name__}: {exc}"


@dataclass(frozen=True)
class RecordedTopic:
    """A topic to record: name, full message type, and the QoS its publishers offered (rosbags `Qos` list)."""

    name: str
    type: str
    qos: tuple = ()


@dataclass(frozen=True)
class RecordingSummary:
    """What a closed recording holds: messages per topic, the loss per stamped topic, the writer's error if any."""

    path: Path
    counts: Mapping[str, int] = field(default_factory=dict)
    error: str | None = None
    loss: LossReport | None = None
    kept: str | None = None  # a bag whose place was lost while it recorded: where what it recorded is, or why not


def trial_bag_path(data_dir: Path, session_id: str, ratio: float, trial_number: int) -> Path:
    """`<data dir>/sessions/<session>/<ratio>/<trial number>`: the rosbag2 directory of one trial, the ratio with
    three decimals (the schema's finest increment) or more when it needs them (`analysis.ratios.ratio_text`), so that
    two levels never share one. (Earlier versions wrote two decimals, `0.20`; those bags keep their stored paths.)"""
    return Path(data_dir) / "sessions" / session_id / ratio_text(ratio, 3) / str(trial_number)


def qos_from_plain(profiles: Iterable) -> tuple:
    """rosbags `Qos` tuples from `ros_link.PublisherQos`-like objects (attributes of the same names)."""
    return tuple(rosbags_qos(p.history, p.depth, p.reliability, p.durability, p.deadline_ns, p.lifespan_ns,
                             p.liveliness, p.liveliness_lease_ns, p.avoid_ros_namespace_conventions)
                 for p in profiles)


def has_header(msgtype: str) -> bool:
    """Whether messages of `msgtype` start with a std_msgs/Header (so their stamp can be read from the bytes)."""
    try:
        _consts, fields = typestore().fielddefs[msgtype]
    except KeyError:
        return False
    if not fields:
        return False
    _name, (kind, spec) = fields[0]
    return kind == 2 and spec == "std_msgs/msg/Header"


def with_cut(report: LossReport, cut: Mapping[str, tuple[int, float]]) -> LossReport:
    """`report` with what streams cut at the close owed (messages, seconds) counted as missing and expected."""
    if not cut:
        return report
    topics = dict(report.topics)
    for name, (missing, seconds) in cut.items():
        account = topics.get(name, {"recorded": 0})
        recorded = account["recorded"]
        topics[name] = {**account, "missing": account.get("missing", 0) + missing,
                        "expected": account.get("expected", recorded) + missing, "cut_at_end": missing,
                        "cut_at_end_s": seconds}
    return LossReport(topics)


def encode_string(text: str) -> bytes:
    """CDR bytes of a std_msgs/String holding `text`."""
    store = typestore()
    return bytes(store.serialize_cdr(store.types[EVENTS_TYPE](data=text), EVENTS_TYPE))


class TrialRecorder:
    """Records one trial attempt into a new bag directory (see the module docstring)."""

    def __init__(self, path: Path, topics: Iterable[RecordedTopic], custom_data: Mapping[str, object],
                 *, flush_period: float = FLUSH_PERIOD_S, compression: str | None = None,
                 max_queued: int = MAX_QUEUED, on_error: Callable[[WriteFailure], None] | None = None) -> None:
        self.path = Path(path)
        self.compression = compression or default_compression()
        self.topics = [t for t in topics if t.name != EVENTS_TOPIC]
        self.custom_data = {k: str(v) for k, v in custom_data.items()}
        self.flush_period = flush_period
        self.on_error = on_error
        self._queue: queue.SimpleQueue = queue.SimpleQueue()  # a C queue: put costs a tenth of queue.Queue's
        self.max_queued = max_queued
        self._counts: dict[str, int] = {}
        self._error: str | None = None
        self._failure: WriteFailure | None = None
        self._fail_lock = threading.Lock()
        self._written_ns: int | None = None
        self.dropped = 0
        self._opened = threading.Event()
        self._thread: threading.Thread | None = None
        self._summary: RecordingSummary | None = None
        self._final: dict[str, str] = {}
        self._tallies: dict[str, StreamTally] = {t.name: StreamTally() for t in self.topics if has_header(t.type)}
        self._closing_loss: LossReport | None = None
        self._place: BagPlace | None = None
        self._cut: dict[str, tuple[int, float]] = {}
        self._kept: str | None = None
        self._kept_path: Path | None = None  # where a bag whose place was lost was closed
        self.started_ns: int | None = None

    def open(self, timeout: float = 5.0) -> None:
        """Create the bag and start the writer thread; raises RuntimeError if the bag cannot be created."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._thread = threading.Thread(target=self._run, name=f"recorder-{self.path.name}", daemon=True)
        self._thread.start()
        if not self._opened.wait(timeout) or self._error:
            raise RuntimeError(f"cannot record into {self.path}: {self._error or 'writer did not start'}")
        self.started_ns = time.time_ns()
        self.annotate({"kind": "recording_started", "custom_data": self.custom_data}, self.started_ns)

    def put(self, topic: str, t_ns: int, data: bytes) -> None:
        """Queue one raw message (thread-safe, never blocks; dropped once the recording has failed)."""
        self._enqueue((topic, t_ns, data))

    def annotate(self, payload: Mapping[str, object], t_ns: int | None = None) -> str:
        """Queue an annotation on /i3sa/events; returns its JSON text (for publishing it on the graph too)."""
        text = json.dumps(dict(payload), sort_keys=True, default=str)
        self.annotate_text(text, t_ns)
        return text

    def annotate_text(self, text: str, t_ns: int | None = None) -> None:
        """Queue an annotation already in JSON text."""
        self._enqueue((EVENTS_TOPIC, t_ns or time.time_ns(), encode_string(text)))

    def _enqueue(self, item: tuple) -> None:
        if self._failure is not None:
            self.dropped += 1
            return
        if self._queue.qsize() >= self.max_queued:
            self.dropped += 1
            self._fail("the recorder fell behind", f"{self.max_queued} messages waiting for the disk")
            return
        self._queue.put(item)

    def _fail(self, cause: str, error: str) -> None:
        """Stop recording (once): keep the cause, drop what is queued, tell `on_error`."""
        with self._fail_lock:
            if self._failure is not None:
                return
            first = self.started_ns or time.time_ns()
            recorded = 0.0 if self._written_ns is None else max(0.0, (self._written_ns - first) / 1e9)
            self._failure = WriteFailure(cause, error, round(recorded, 1))
            self._error = f"{cause}: {error}" if cause not in error else error
        while True:
            try:
                _release(self._queue.get_nowait())
            except queue.Empty:
                break
        if self.on_error is not None:
            self.on_error(self._failure)

    def flush(self, timeout: float = 10.0) -> bool:
        """Put everything queued so far on disk now; True once the writer has done it (False: failed or timed out)."""
        done = threading.Event()
        if self._failure is not None or self._thread is None:
            return False
        self._queue.put((_FLUSH, 0, done))
        return done.wait(timeout) and self._failure is None

    @property
    def failure(self) -> WriteFailure | None:
        """Why the recording stopped early, None while it is fine."""
        return self._failure

    def elapsed_s(self, wall_s: float) -> float | None:
        """Seconds from the start of the recording to `wall_s` (system clock, like the messages' receive times)."""
        return None if self.started_ns is None else round(wall_s - self.started_ns / 1e9, 3)

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far per topic (a copy)."""
        return dict(self._counts)

    def loss(self, *, final: bool = False) -> LossReport:
        """The account so far: per stamped topic the messages expected and recorded, and the holes.

        `final` only from the writer thread once it takes no more messages (it then judges short streams too)."""
        counts = self.counts
        unstamped = {name: n for name, n in counts.items() if name not in self._tallies and name != EVENTS_TOPIC}
        return with_cut(report_of(dict(self._tallies), unstamped, final=final), self._cut)

    @property
    def error(self) -> str | None:
        """Why the writer thread failed, None while it is fine."""
        return self._error

    def close(self, timeout: float = 30.0, final: Mapping[str, object] | None = None,
              cut: Mapping[str, tuple[int, float]] | None = None) -> RecordingSummary:
        """Write what is queued, close the bag (metadata.yaml, MCAP summary) and return its summary.

        `final` (an `outcome_record`) is added to the custom data as the bag closes; `cut` is what streams cut at
        the close still owed (messages, seconds, by topic), counted as missing.
        """
        if self._summary is not None:
            return self._summary
        self._final = custom_data_of(final or {})
        self._cut = dict(cut or {})
        if self._thread is not None:
            self._queue.put(_STOP)
            self._thread.join(timeout)
        if self._kept_path is not None and self._final:
            try:
                stamp_closed_bag(self._kept_path, self._final)
            except OSError:
                pass  # the kept bag has its failure in its custom data; the outcome is in the database
        self._summary = RecordingSummary(self._kept_path or self.path, dict(self._counts), self._error,
                                         self._closing_loss or self.loss(), self._kept)
        return self._summary

    def _run(self) -> None:
        try:
            writer = FlushingWriter(self.path, self.compression)
            for key, value in self.custom_data.items():
                writer.set_custom_data(key, value)
            writer.open()
            store = typestore()
            connections = {
                t.name: writer.add_connection(t.name, t.type, typestore=store, offered_qos_profiles=list(t.qos))
                for t in self.topics
            }
            connections[EVENTS_TOPIC] = writer.add_connection(EVENTS_TOPIC, EVENTS_TYPE, typestore=store)
        except Exception as exc:  # noqa: BLE001 - reported to the caller of open()
            self._error = f"{write_cause(exc)} ({type(exc).__name__}: {exc})" if getattr(exc, "errno", None) \
                in _CAUSES else f"{type(exc).__name__}: {exc}"
            self._opened.set()
            return
        self._counts = {name: 0 for name in connections}
        self._place = place_of(self.path)
        fd = writer.storage.bio.fileno()
        self._opened.set()
        last_flush = time.monotonic()
        try:
            while True:
                try:
                    item = self._queue.get(timeout=self.flush_period)
                except queue.Empty:
                    item = None
                if item is _STOP:
                    lost = place_problem(self._place, fd)
                    if lost is not None:
                        self._lose_place(writer, connections[EVENTS_TOPIC], lost, fd)
                        return
                    break
                if item is not None and item[0] is _FLUSH:
                    writer.flush_chunk()
                    last_flush = time.monotonic()
                    item[2].set()
                    continue
                if item is not None and self._failure is None:
                    topic, t_ns, data = item
                    connection = connections.get(topic)
                    if connection is not None:
                        writer.write(connection, t_ns, data)
                        self._counts[topic] += 1
                        self._written_ns = t_ns
                        tally = self._tallies.get(topic)
                        if tally is not None:
                            stamp = header_stamp_ns(data)
                            if stamp is not None:
                                tally.add(stamp)
                if time.monotonic() - last_flush >= self.flush_period and self._failure is None:
                    writer.flush_chunk()
                    last_flush = time.monotonic()
                    lost = place_problem(self._place, fd)
                    if lost is not None:
                        self._lose_place(writer, connections[EVENTS_TOPIC], lost, fd)
                        self._drain_until_stop()
                        return
            self._close_writer(writer, connections[EVENTS_TOPIC])
        except Exception as exc:  # noqa: BLE001 - the trial must learn its recording failed, at once
            self._fail(write_cause(exc), f"{type(exc).__name__}: {exc}")
            self._drain_until_stop()

    def _close_writer(self, writer: FlushingWriter, events) -> None:
        """The loss account and the final custom data into the bag, then close it (MCAP summary, metadata.yaml)."""
        self._write_summary(writer, events)
        for key, value in self._final.items():
            writer.set_custom_data(key, value)
        writer.close()

    def _lose_place(self, writer: FlushingWriter, events, problem: PlaceProblem, fd: int) -> None:
        """The bag's place was lost: stop the recording at once (`on_error`: the robot is stopped), then keep what
        it recorded where it can be kept (`RecordingSummary.kept` says where, or why not)."""
        self._fail(problem.cause, problem.cause)
        recorded = f"the {self._failure.recorded_s:.1f} s recorded"
        writer.set_custom_data("recording_failed", problem.cause)
        if problem.kind == UNWRITABLE:
            mcap = writer.storage.path
            try:
                self._close_writer(writer, events)
            except OSError as exc:
                self._kept = (f"{recorded} stay in {mcap}, closed, without its metadata.yaml ({exc.strerror}): the"
                              " bag is rebuilt from it at the next start once the directory is writable again")
                return
            self._kept_path, self._kept = self.path, f"{recorded} are kept in {self.path}"
            return
        try:
            with open_for_reading(fd) as reader:
                target = rescue_target(self._place)
                where = ("beside it (another directory took its path)" if target != self.path
                         else "(its file written again)" if target.is_dir() else "(made again)")
                target.mkdir(parents=True, exist_ok=True)
                name = writer.storage.path.name
                writer.metapath = target / METADATA
                self._close_writer(writer, events)
                copy_open_file(reader, target / name)
        except Exception as exc:  # noqa: BLE001 - said in the summary; the trial is stopped already
            self._kept = f"nothing of it could be kept ({type(exc).__name__}: {exc})"
            return
        self._kept_path = target
        self._kept = f"{recorded} are kept in {target} {where}"

    def _write_summary(self, writer: FlushingWriter, events) -> None:
        """The loss account into the closing bag: a `recording_summary` event and the custom data `message_loss`."""
        report = self._closing_loss = self.loss(final=True)
        t_ns = max(time.time_ns(), (self._written_ns or 0) + 1)
        text = json.dumps({"kind": "recording_summary", "topics": dict(report.topics)}, sort_keys=True)
        writer.write(events, t_ns, encode_string(text))
        self._counts[EVENTS_TOPIC] += 1
        writer.set_custom_data(LOSS_KEY, report.to_json())

    def _drain_until_stop(self) -> None:
        """After a failure: take (and drop) whatever still arrives until `close()` asks the thread to end."""
        while True:
            try:
                item = self._queue.get(timeout=self.flush_period)
            except queue.Empty:
                continue
            if item is _STOP:
                return
            _release(item)


def _release(item) -> None:
    """A dropped queue item: a waiting `flush()` is woken (it then reports the failure)."""
    if isinstance(item, tuple) and item[0] is _FLUSH:
        item[2].set()


def stamp_closed_bag(bag: Path, final: Mapping[str, object]) -> bool:
    """Add an `outcome_record` to the custom data of a closed bag's metadata.yaml; False when it has none."""
    path = Path(bag) / METADATA
    if not path.is_file():
        return False
    doc = yaml.safe_load(path.read_text()) or {}
    info = doc.setdefault("rosbag2_bagfile_information", {})
    info["custom_data"] = {**(info.get("custom_data") or {}), **custom_data_of(final)}
    tmp = path.with_name(METADATA + ".tmp")
    tmp.write_text(yaml.safe_dump(doc, sort_keys=False))
    tmp.replace(path)
    return True
