"""The session runner: drives the protocol rules, the robot link, the recorder and the store through each trial.

UI-agnostic; a Textual app, `i3sa run --headless` and tests all drive it the same way::

    runner = SessionRunner(load_robot_config("sim-reemc"), operator="ana")   # or session_id=... to resume
    runner.subscribe(callback)          # or q = runner.event_queue(); events of conductor.run.session_events
    runner.open()                       # recovers crashed bags, creates/resumes the session, starts the link
    runner.preflight()                  # -> PreflightReport(ok, problems, issues): can a trial start now?
    runner.start_trial()                # READY -> RECORDING: bag opened, walk command sent, monitor armed
                                        #   (override=True starts despite a failed pre-flight, annotated)
    runner.override_preflight(problems) # the operator's override for the rest of the session (logged)
    runner.stop()                       # stop now (any thread, never blocks); a recording trial ends
    runner.enter_outcome(Outcome.SUCCESS, reason="", note="")   # ENDED -> AWAITING_RESET (or CONCLUDED)
    runner.confirm_reset()              # AWAITING_RESET -> READY: reset service called, next trial set up
                                        #   (refused while the robot still moves; a failed reset service
                                        #   raises RunnerError: stays AWAITING_RESET)
    runner.acknowledge_stop()           # the robot was stopped by its own emergency stop: end the retries
    runner.note("tether touched the left arm")
    runner.close()                      # sends stop (a running trial: aborted), closes bag, link and store

Apart from `open`, `close` and `wait_until_ready`, every method returns at once. `start_trial`,
`override_preflight`, `enter_outcome`, `confirm_reset` and `note` run on the runner's actor thread, in order, and return a
`concurrent.futures.Future` (its result is the event emitted, or it raises `RunnerError` for a call that does
not fit the phase). `stop` sends the stop service call from its own thread at once and returns a Future of the
first `CallResult`; a stop the robot does not confirm is reported as such and retried (`conductor.run.stop_line`).
Link loss is judged by `conductor.run.liveness` (silence while the conductor watched, after draining); a late burst
the robot sent on time is a `LinkWarning`, not a fault. Each trial state change is committed to the store when it happens: `recording` before the walk
command goes out, `reset` once the robot's reset service has answered. The monitor ends a trial by itself:
`completed` (detected success), `fall` (stop sent, detected fall), `link_lost` (stop sent, outcome `aborted`
recorded at once; watched from the moment the walk command is acknowledged). A trial cut by a crash is
recovered and marked `interrupted` at the next `open()`, and the resumed session continues at the same level
and attempt.

Phases: READY -> RECORDING -> ENDED -> AWAITING_RESET -> READY ..., and CONCLUDED at the end
(`conductor.run.trial_machine`). The runner holds the threads, the link, the recording and the stop line; each
command above becomes a named command (`conductor.run.runner_commands`) that the actor thread (`actor.py`) runs
against the trial steps (`trial_steps.py`); every record goes through the session's `Journal` (`journal.py`);
the link is watched by `link_watch.py`.
"""

from __future__ import annotations

import gc
import queue
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path

from conductor.run import protocol
from conductor.run.actor import Actor
from conductor.run.journal import Journal
from conductor.run.link_watch import LinkWatch
from conductor.run.live_tap import LiveTap
from conductor.run.protocol import Level, Outcome
from conductor.run.recorder_process import LinkRecording, RecorderGone, RecorderProcess
from conductor.run.recovery import RecoveryError, recover_all
from conductor.run.runner_commands import (
    AddNote,
    Annotate,
    CloseRecorder,
    ConfirmReset,
    EndStopped,
    EndTrial,
    EnterOutcome,
    OverridePreflight,
    Record,
    StartTrial,
)
from conductor.run.session_events import (
    ControllerStatus,
    Fault,
    PreflightReport,
    SessionEvent,
    SessionOpened,
    StopSent,
    TrialReady,
)
from conductor.run.stop_check import StopCheck
from conductor.run.stop_line import StopAttempt, StopLine, unconfirmed_message
from conductor.run.trial_machine import Phase, RunnerError
from conductor.run.trial_steps import MOVING, TrialSteps
from db.errors import DatabaseUnavailable
from db.store import Store
from i3sa_records.event_kinds import EventKind
from robot_config.loader import LoadedConfig
from robot_config.paths import data_dir as default_data_dir

__all__ = ["MOVING", "Phase", "RunnerError", "SessionRunner", "Timeouts"]


@dataclass(frozen=True)
class Timeouts:
    """How long the runner waits for the robot, seconds."""

    command: float = 10.0
    stop: float = 1.0
    stop_retry: float = 1.0
    reset: float = 10.0  # standing the robot up again can take a while (the sim plans it in the call)
    watch_period: float = 0.05
    live_period: float = 0.1
    health_period: float = 1.0


def recording_for(link, config, data_dir: Path) -> RecorderProcess | LinkRecording:
    """A recorder process of its own for a link over DDS; in this process for the tests' stand-in links."""
    from conductor.run.ros_link import RosLink

    if not isinstance(link, RosLink):
        return LinkRecording(link)
    logs = data_dir / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    return RecorderProcess([(s.name, s.type) for s in config.topics.all()], link.domain_id,
                           log_path=logs / "recorder.log")


class EventSource:
    """Who hears the runner's events (`conductor.run.session_events`): subscribers called from its threads."""

    def __init__(self) -> None:
        self._subscribers: list[Callable[[SessionEvent], None]] = []

    def subscribe(self, callback: Callable[[SessionEvent], None]) -> None:
        """Call `callback(event)` for every event from now on (from the runner's threads)."""
        self._subscribers.append(callback)

    def unsubscribe(self, callback: Callable[[SessionEvent], None]) -> None:
        """Stop calling `callback`."""
        self._subscribers = [c for c in self._subscribers if c != callback]

    def event_queue(self) -> queue.Queue:
        """A queue that receives every event from now on (for scripts and tests)."""
        q: queue.Queue = queue.Queue()
        self.subscribe(q.put)
        return q

    def _emit(self, event: SessionEvent) -> SessionEvent:
        for callback in list(self._subscribers):
            try:
                callback(event)
            except Exception:  # noqa: BLE001 - a broken subscriber must not stop the session
                pass
        return event


class SessionRunner(EventSource):
    """Runs one I3SA session (see the module docstring for the API): the threads, the link, the recording and
    the stop line; the trial steps are `conductor.run.trial_steps`, asked for as commands on the actor thread."""

    def __init__(self, loaded: LoadedConfig, operator: str, *, session_id: str | None = None,
                 store: Store | None = None, link=None, data_dir: Path | None = None,
                 timeouts: Timeouts = Timeouts(), accept_config_change: bool = False) -> None:
        super().__init__()
        self.loaded = loaded
        self.accept_config_change = accept_config_change
        self.config = loaded.config
        self.operator = operator
        self.session_id = session_id
        self.data_dir = (Path(data_dir) if data_dir else default_data_dir()).expanduser().resolve()
        self.timeouts = timeouts
        self.rules = protocol.rules_from_config(self.config)
        self.levels: list[Level] = protocol.schedule_for(self.config)
        self._own_store = store is None
        self.store = store
        self._own_link = link is None
        self.link = link
        self._recording: RecorderProcess | LinkRecording | None = None
        self.journal: Journal | None = None
        self._tap = LiveTap(self.config)
        self._stop_check = StopCheck(self.config, timeouts, link=lambda: self.link, at_rest=self._at_rest,
                                     distrust=lambda why: self._stop_line.distrust(why), failed=self._stop_failed)
        self.steps = TrialSteps(self.config, operator, self.data_dir, timeouts, self.levels, self.rules,
                                tap=self._tap, emit=self._emit, end_aborted=self._end_aborted,
                                send_stop=self._send_stop, stop_unconfirmed=lambda: self.stop_unconfirmed,
                                stop_distrusted=lambda: self._stop_line.distrusted,
                                walk_commanded=self._stop_check.forget,
                                record_later=lambda kind, trial, payload: self._submit(Record(kind, trial, payload)))
        self._actor = Actor(self.steps, self._refusal, self.steps.database_failed)
        self._watch: LinkWatch | None = None
        self._closing = threading.Event()
        self._threads: list[threading.Thread] = []
        self._stop_line = StopLine(self._stop_check.call, self._on_stop_attempt, retry_period=self.timeouts.stop_retry)
        self._lock = threading.RLock()

    # where the session stands (held by its trial steps)

    phase = property(lambda self: self.steps.machine.phase, doc="Where the runner is in the trial lifecycle.")
    current = property(lambda self: self.steps.current, doc="The trial set up, recording, or awaiting its outcome.")
    detected = property(lambda self: self.steps.detected, doc="The outcome the runner detected for the ended trial.")
    state = property(lambda self: self.steps.state, doc="The protocol's state (level, attempt, tallies).")
    _running = property(lambda self: self.steps.running, doc="The bookkeeping of the recording trial.")

    lag_events = property(lambda self: self._watch.lag_events if self._watch is not None else 0,
                          doc="How many gaps of this machine's own intake the link watch has seen in trials.")

    # lifecycle

    def open(self) -> SessionOpened:
        """Recover crashed bags, create or resume the session, start the link and the runner threads."""
        if self.store is None:
            self.store = Store.open()
        try:
            recovered = recover_all(self.data_dir, self.store)
        except RecoveryError as exc:
            raise RunnerError(str(exc)) from exc
        self.journal = Journal(self.store, self.session_id)
        resumed = self.session_id is not None
        self.session_id = self.steps.begin(self.journal, self.store, self.loaded, self.session_id, self.rules,
                                           accept_config_change=self.accept_config_change)
        if self.link is None:
            from conductor.run.ros_link import RosLink

            self.link = RosLink(self.config)
        self.journal.link = self.steps.link = self.link
        self._recording = self.steps.recording = recording_for(self.link, self.config, self.data_dir)
        self._recording.launch()
        self.link.start()
        try:
            self._recording.wait_ready()
        except RecorderGone as exc:
            self._recording.close()
            raise RunnerError(f"cannot record: {exc} (its log: {self.data_dir / 'logs' / 'recorder.log'})") from exc
        self.link.add_status_listener(self._on_status)
        # What exists now (the app, the model, the database engine, rclpy) lasts the session: out of the garbage
        # collector's sight, a full collection no longer walks it under the GIL while the robot's streams arrive.
        gc.freeze()
        self._watch = LinkWatch(self.link, self._tap, self.timeouts, self._closing, running=lambda: self.steps.running,
                                emit=self._emit, submit=self._submit, send_stop=self._send_stop)
        for target, name in ((self._actor.run, "runner-actor"), (self._watch.run, "runner-watch")):
            thread = threading.Thread(target=target, name=name, daemon=True)
            thread.start()
            self._threads.append(thread)
        event = self._emit(SessionOpened(self.session_id, self.config.name, self.operator, resumed,
                                         self.phase.value, tuple(str(r.path) for r in recovered)))
        if self.phase is Phase.READY and self.current is not None:
            self._emit(TrialReady(self.current))
        return event

    def close(self, timeout: float = 10.0) -> None:
        """Send stop (a running trial ends aborted), close the bag, stop the threads, the link and the store."""
        if self.phase is Phase.CLOSED:
            return
        if not self._threads:  # open() failed before the runner started: nothing was commanded or recorded
            self._close_resources()
            return
        if self.phase is Phase.RECORDING:
            self._send_stop("conductor closed")
            done = self._end_aborted("conductor closed during the trial")
            try:
                done.result(timeout=timeout)
            except Exception:  # noqa: BLE001 - closing goes on regardless
                pass
        else:
            self._send_stop("conductor closed")
        try:
            self._submit(CloseRecorder()).result(timeout=timeout)
        except (RunnerError, DatabaseUnavailable):
            pass  # halted: the bag was closed when the write failed; or its last write failed, said by a fault
        except TimeoutError:
            trial = self.current.trial_id if self.current else None
            self._emit(Fault("recorder", f"the trial's bag did not close within {timeout:g} s (a busy machine):"
                             " it is left as it is and rebuilt from its flushed chunks at the next start", trial))
        self._stop_line.close(timeout=self.timeouts.stop + 1.0)  # the last stop must reach the robot first
        self._closing.set()
        self._actor.finish()
        for thread in self._threads:
            thread.join(timeout=timeout)
        self._close_resources()

    def _close_resources(self) -> None:
        """The runner's threads are gone (or never ran): close the stop line, the link and the store."""
        self._stop_line.close(timeout=0.0)
        self.steps.machine.move(Phase.CLOSED)
        if self._recording is not None:
            self._recording.close()
        if self._own_link and self.link is not None:
            self.link.close()
        if self._own_store and self.store is not None:
            self.store.close()

    # public commands

    def preflight(self) -> PreflightReport:
        """Whether a trial can start, decided here alone (`conductor.run.preflight`): the phase, the topics, the
        controller's services, disk space, and no second robot or conductor on the domain."""
        return self.steps.preflight()

    def wait_until_ready(self, timeout: float, poll: float = 0.2) -> PreflightReport:
        """Poll `preflight()` until it passes or `timeout` seconds pass (for scripts)."""
        deadline = time.monotonic() + timeout
        report = self.preflight()
        while not report.ok and time.monotonic() < deadline and not self._closing.is_set():
            time.sleep(poll)
            report = self.preflight()
        return report

    # commands

    def start_trial(self, *, override: bool = False) -> Future:
        """Open the bag, send the walk command and arm the monitor; Future of `TrialStarted`.

        A failed pre-flight refuses the start unless `override` or `override_preflight` was called (the
        operator's decision; each trial started despite it is annotated with what was wrong).
        """
        return self._submit(StartTrial(override))

    def override_preflight(self, problems: Sequence[str]) -> Future:
        """The operator overrides a failed pre-flight for the rest of the session; logged once, here."""
        return self._submit(OverridePreflight(tuple(problems)))

    def stop(self, reason: str = "operator") -> Future:
        """Send stop now from another thread; a recording trial then ends (detected `aborted`)."""
        done = self.steps.reported_done()  # judged before the stop goes out: the robot's answer may change its status
        future = self._send_stop(reason)
        if self.phase is Phase.RECORDING:
            self._submit(EndStopped(reason, done))
        return future

    def enter_outcome(self, outcome: Outcome | str, reason: str = "", note: str = "") -> Future:
        """Store the operator's outcome of the ended trial; Future of `OutcomeRecorded`."""
        return self._submit(EnterOutcome(Outcome(outcome), reason, note))

    def confirm_reset(self) -> Future:
        """The robot is back at the start: call the reset service, then set up the next trial.

        Future of `ResetConfirmed`; it raises `RunnerError` (and the phase stays) when the reset service fails.
        """
        return self._submit(ConfirmReset())

    def note(self, text: str) -> Future:
        """Store an operator note (in the bag too while recording); Future of `NoteAdded`."""
        return self._submit(AddNote(text))

    def acknowledge_stop(self) -> None:
        """The operator stopped the robot by other means (its emergency stop): stop retrying the stop command."""
        self._stop_line.acknowledge()
        self.steps.estopped_ns = time.time_ns()
        self._submit(Annotate(EventKind.STOP_ACKNOWLEDGED))

    @property
    def stop_unconfirmed(self) -> bool:
        """Whether a stop command is still waiting for the robot's confirmation (being retried)."""
        return self._stop_line.unconfirmed

    @property
    def robot_moving(self) -> str | None:
        """The controller's status while the robot has not come to rest (None at rest or without a status); a
        status older than the operator's acknowledgement of an emergency stop no longer counts."""
        return self.steps.robot_moving

    def score(self) -> protocol.Score:
        """The I3SA score of the session so far."""
        return protocol.score(self.state)

    # actor

    def _submit(self, command) -> Future:
        """Queue a command for the actor thread (`conductor.run.runner_commands`); Future of its result."""
        return self._actor.submit(command)

    def _end_aborted(self, reason: str) -> Future:
        """Ask the actor thread to end the recording trial aborted, its outcome recorded at once."""
        return self._submit(EndTrial(Outcome.ABORTED, reason, record=True))

    def _refusal(self) -> str | None:
        """Why the runner takes no more commands (closed, or halted by a failed database write), else None."""
        if self._closing.is_set():
            return "the runner is closed"
        return self.steps.halted

    # stop

    def _send_stop(self, reason: str) -> Future:
        """Send stop now and retry until confirmed (`conductor.run.stop_line`); Future of the first answer."""
        return self._stop_line.request(reason)

    def _at_rest(self) -> bool:
        """Whether no walk of this conductor is in flight (no trial recording, or the recording one ended)."""
        running = self.steps.running
        return running is None or running.ended

    def _stop_failed(self, message: str, payload: dict) -> None:
        """A stop that started a walk (`conductor.run.stop_check`): a `stop_failed` fault, and on the record."""
        trial_id = self.current.trial_id if self.current else None
        self._emit(Fault("stop_failed", message, trial_id))
        self._submit(Annotate(EventKind.STOP_FAILED, {"message": message, **payload}))

    def _on_stop_attempt(self, attempt: StopAttempt) -> None:
        """A stop call's answer (stop thread): an event each time, a fault on a request's first failure and on
        every stop that started a walk (or was not sent since one did)."""
        self._emit(StopSent(attempt.reason, attempt.success, attempt.message, attempt.attempt, attempt.final))
        trial_id = self.current.trial_id if self.current else None
        if attempt.starts_walks:
            self._stop_failed(attempt.message, {"reason": attempt.reason, "attempt": attempt.attempt,
                                                "called": attempt.called})
            return
        if not attempt.success and attempt.attempt == 1 and attempt.called:
            self._emit(Fault("stop_failed", unconfirmed_message(attempt.message, self.timeouts.stop_retry),
                             trial_id))
        if attempt.attempt > 1 or not attempt.success:
            payload = {"reason": attempt.reason, "attempt": attempt.attempt, "confirmed": attempt.success,
                       "message": attempt.message}
            kind = EventKind.STOP_CONFIRMED if attempt.success else EventKind.STOP_UNCONFIRMED
            self._submit(Annotate(kind, payload))

    # link callbacks and the watch thread

    def _on_status(self, status: str) -> None:
        self._stop_check.watch(status)
        self._tap.put_status(status)
        self._emit(ControllerStatus(status))
