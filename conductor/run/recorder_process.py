"""How a session records its trials: in a recorder process of its own (`RecorderProcess`), or, for a link
without DDS (tests' stand-in links), in this process from the link's sinks (`LinkRecording`).

Both hand the runner one recorder per trial with the surface of `TrialRecorder` that it uses: `open()`,
`annotate()`, `counts`, `loss()`, `failure`, `elapsed_s()`, `close(final=...)`. The process is started when
the session opens and subscribes for the whole session (`conductor.run.recorder_service`); its trial bags
are opened and closed by request over a socket, and a write failure comes back as `on_error` as in-process.
"""

from __future__ import annotations

import itertools
import json
import os
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout
from multiprocessing.connection import Connection
from pathlib import Path

from analysis.message_loss import LossReport
from analysis.outcomes import custom_data_of
from conductor.run.recorder import RecordedTopic, RecordingSummary, TrialRecorder, WriteFailure
from conductor.run.recorder_messages import Annotate, CloseBag, Failed, OpenBag, Progress, Quit, Ready, Reply, Subscribe
from conductor.run.recorder_service import CATCH_UP_S

RECORDER_DEPTH = 20_000
"""Messages each subscription of the recorder keeps: 20 s of a 1 kHz sensor, the longest stall it tolerates."""
START_TIMEOUT_S = 60.0
REQUEST_TIMEOUT_S = 10.0


DDS_PROFILE = Path(__file__).with_name("recorder_dds.xml")
"""Fast DDS profile of the recorder process: readers that may keep `RECORDER_DEPTH` messages (Fast DDS's own
default keeps 5000, whatever the ROS depth: 2.5 s of a 2 kHz sensor)."""
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def recorder_env() -> dict[str, str]:
    """The recorder process's environment: this one, with `DDS_PROFILE` unless the user names a profile file."""
    env = dict(os.environ)
    if not any(env.get(name) for name in PROFILE_VARIABLES):
        for name in PROFILE_VARIABLES:
            env[name] = str(DDS_PROFILE)
    return env


class RecorderGone(RuntimeError):
    """The recorder process did not answer (it died, or the machine is too busy to answer in time)."""


class RecorderProcess:
    """The session's recorder process (see the module docstring)."""

    def __init__(self, topics: Iterable[tuple[str, str]], domain_id: int | None, *, depth: int = RECORDER_DEPTH,
                 log_path: Path | None = None) -> None:
        self.topics = tuple(topics)
        self.domain_id = domain_id
        self.depth = depth
        self.log_path = log_path
        self._proc: subprocess.Popen | None = None
        self._conn: Connection | None = None
        self._send_lock = threading.Lock()
        self._ids = itertools.count(1)
        self._pending: dict[int, Future] = {}
        self._ready: Future = Future()
        self._on_error: Callable[[WriteFailure], None] | None = None
        self._reader: threading.Thread | None = None

    def launch(self) -> None:
        """Start the process (returns at once; `wait_ready` waits for its subscriptions)."""
        ours, theirs = socket.socketpair()
        log = open(self.log_path, "ab") if self.log_path else subprocess.DEVNULL  # noqa: SIM115 - the child's
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "conductor.run.recorder_service", str(theirs.fileno())],
                pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL, stdout=log, stderr=log, env=recorder_env())
        finally:
            theirs.close()
            if log is not subprocess.DEVNULL:
                log.close()
        self._conn = Connection(ours.detach())
        self._send(Subscribe(self.topics, self.domain_id, self.depth))
        self._reader = threading.Thread(target=self._read, name="recorder-replies", daemon=True)
        self._reader.start()

    def wait_ready(self, timeout: float = START_TIMEOUT_S) -> int:
        """Wait until the recorder's subscriptions exist; its pid. Raises RecorderGone."""
        try:
            return self._ready.result(timeout)
        except FutureTimeout:
            raise RecorderGone(f"the recorder process did not start within {timeout:g} s") from None

    def start(self, timeout: float = START_TIMEOUT_S) -> None:
        self.launch()
        self.wait_ready(timeout)

    def _send(self, message) -> None:
        with self._send_lock:
            try:
                self._conn.send(message)
            except (OSError, AttributeError) as exc:
                raise RecorderGone(f"the recorder process is gone ({exc})") from exc

    def _read(self) -> None:
        while True:
            try:
                message = self._conn.recv()
            except (EOFError, OSError):
                break
            if isinstance(message, Reply):
                future = self._pending.pop(message.id, None)
                if future is not None:
                    future.set_result(message)
            elif isinstance(message, Failed) and self._on_error is not None:
                self._on_error(message.failure)
            elif isinstance(message, Ready):
                self._ready.set_result(message.pid)
        code = self._proc.poll() if self._proc else None
        gone = RecorderGone("the recorder process ended" + (f" (status {code})" if code is not None else ""))
        if not self._ready.done():
            self._ready.set_exception(gone)
        for future in list(self._pending.values()):
            future.set_exception(gone)
        self._pending.clear()

    def request(self, make: Callable[[int], object], timeout: float = REQUEST_TIMEOUT_S):
        """Send the request `make(id)` and wait for its reply's value; raises RecorderGone or RuntimeError."""
        request_id = next(self._ids)
        future: Future = Future()
        self._pending[request_id] = future
        self._send(make(request_id))
        try:
            reply = future.result(timeout)
        except FutureTimeout:
            self._pending.pop(request_id, None)
            raise RecorderGone(f"the recorder process did not answer within {timeout:g} s") from None
        if reply.error:
            raise RuntimeError(reply.error)
        return reply.value

    def post(self, message) -> None:
        """Send a message that gets no reply (an annotation)."""
        self._send(message)

    def new_trial(self, path: Path, topics: Iterable[RecordedTopic], custom_data: Mapping[str, object], *,
                  on_error: Callable[[WriteFailure], None] | None = None,
                  compression: str | None = None) -> RemoteRecorder:
        """A recorder for one trial's bag in the process (not opened yet); `on_error` hears its write failure."""
        recorder = RemoteRecorder(self, Path(path), tuple(topics), {k: str(v) for k, v in custom_data.items()},
                                  compression)

        def failed(failure: WriteFailure) -> None:
            recorder.failed(failure)
            if on_error is not None:
                on_error(failure)

        self._on_error = failed
        return recorder

    def detach(self, recorder) -> None:
        """Nothing to undo: the process feeds its own bags."""

    def close(self, timeout: float = 10.0) -> None:
        """Close an open bag as it stands and end the process (killed if it does not end in `timeout`)."""
        if self._proc is None:
            return
        try:
            if self._proc.poll() is None:
                self.request(Quit, timeout)
        except (RecorderGone, RuntimeError):
            pass
        try:
            self._proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait(5)
        if self._conn is not None:
            self._conn.close()
        self._proc = None

    @property
    def pid(self) -> int | None:
        return self._proc.pid if self._proc else None


class RemoteRecorder:
    """One trial's bag, written by the recorder process (the `TrialRecorder` surface the runner uses)."""

    def __init__(self, process: RecorderProcess, path: Path, topics: tuple[RecordedTopic, ...],
                 custom_data: dict[str, str], compression: str | None) -> None:
        self.process, self.path, self.topics = process, path, topics
        self.custom_data, self.compression = custom_data, compression
        self.started_ns: int | None = None
        self._failure: WriteFailure | None = None
        self._counts: dict[str, int] = {}
        self._loss: LossReport | None = None
        self._summary: RecordingSummary | None = None

    def open(self, timeout: float = REQUEST_TIMEOUT_S) -> None:
        """Open the bag in the recorder; raises RuntimeError if it cannot be created."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.started_ns = self.process.request(
                lambda i: OpenBag(i, str(self.path), self.topics, self.custom_data, self.compression), timeout)
        except RecorderGone as exc:
            raise RuntimeError(f"cannot record into {self.path}: {exc}") from exc

    def annotate(self, payload: Mapping[str, object], t_ns: int | None = None) -> str:
        """Queue an annotation on the bag's /i3sa/events; returns its JSON text."""
        text = json.dumps(dict(payload), sort_keys=True, default=str)
        try:
            self.process.post(Annotate(text, t_ns or time.time_ns()))
        except RecorderGone:
            pass
        return text

    def _progress(self) -> None:
        if self._summary is not None:
            return
        try:
            answer = self.process.request(Progress, 2.0)
        except (RecorderGone, RuntimeError):
            return
        if answer is not None:
            self._counts, self._loss = answer

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far per topic (asked of the recorder; the last answer if it is slow)."""
        self._progress()
        return dict(self._summary.counts if self._summary else self._counts)

    def loss(self) -> LossReport | None:
        """The account so far (see `TrialRecorder.loss`)."""
        self._progress()
        return self._summary.loss if self._summary else self._loss

    @property
    def failure(self) -> WriteFailure | None:
        return self._failure

    def failed(self, failure: WriteFailure) -> None:
        self._failure = failure

    @property
    def error(self) -> str | None:
        return self._summary.error if self._summary else None

    def elapsed_s(self, wall_s: float) -> float | None:
        """Seconds from the start of the recording to `wall_s` (system clock)."""
        return None if self.started_ns is None else round(wall_s - self.started_ns / 1e9, 3)

    def close(self, timeout: float = 30.0, final: Mapping[str, object] | None = None) -> RecordingSummary:
        """Close the bag once the robot's messages up to now are in (bounded), with the outcome in its custom data."""
        if self._summary is not None:
            return self._summary
        until = time.time_ns()
        try:
            summary = self.process.request(lambda i: CloseBag(i, custom_data_of(final or {}), until),
                                           timeout + CATCH_UP_S)
        except (RecorderGone, RuntimeError) as exc:
            summary = RecordingSummary(self.path, dict(self._counts), f"the bag may be left open: {exc}", self._loss)
        self._summary = summary or RecordingSummary(self.path, dict(self._counts), None, self._loss)
        return self._summary


class LinkRecording:
    """Records in this process what the link hands its sinks (a link without DDS: the tests' stand-ins)."""

    def __init__(self, link) -> None:
        self.link = link

    def launch(self) -> None:
        """Nothing to start."""

    def wait_ready(self, timeout: float = START_TIMEOUT_S) -> None:
        """Nothing to wait for."""

    def new_trial(self, path: Path, topics: Iterable[RecordedTopic], custom_data: Mapping[str, object], *,
                  on_error: Callable[[WriteFailure], None] | None = None,
                  compression: str | None = None) -> TrialRecorder:
        """A `TrialRecorder` fed by the link from now until `detach`."""
        recorder = TrialRecorder(path, topics, custom_data, on_error=on_error, compression=compression)
        self.link.add_sink(recorder.put)
        return recorder

    def detach(self, recorder: TrialRecorder) -> None:
        """Stop feeding `recorder` (before it closes)."""
        self.link.remove_sink(recorder.put)

    def close(self, timeout: float = 10.0) -> None:
        """Nothing to end."""
