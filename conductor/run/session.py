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

Phases: READY -> RECORDING -> ENDED -> AWAITING_RESET -> READY ..., and CONCLUDED at the end.
"""

from __future__ import annotations

import dataclasses
import gc
import queue
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path

from analysis.outcomes import outcome_record
from conductor.run import preflight, protocol
from conductor.run.actor import Actor
from conductor.run.config_change import check_resume_config
from conductor.run.journal import Journal
from conductor.run.link_watch import LinkWatch
from conductor.run.live_tap import LiveTap
from conductor.run.monitor import MonitorEvent, TrialMonitor
from conductor.run.protocol import Level, Outcome
from conductor.run.recorder import (
    RecordedTopic,
    RecordingSummary,
    TrialRecorder,
    WriteFailure,
    qos_from_plain,
    stamp_closed_bag,
    trial_bag_path,
)
from conductor.run.recorder_process import LinkRecording, RecorderGone, RecorderProcess
from conductor.run.recovery import RecoveryError, recover_all
from conductor.run.runner_commands import (
    AddNote,
    Annotate,
    CloseRecorder,
    ConfirmReset,
    EndTrial,
    EnterOutcome,
    OverridePreflight,
    StartTrial,
)
from conductor.run.session_events import (
    ControllerStatus,
    Fault,
    NoteAdded,
    OutcomeRecorded,
    PreflightReport,
    ProtocolConcluded,
    ResetConfirmed,
    SessionEvent,
    SessionOpened,
    StopSent,
    TrialEnded,
    TrialInfo,
    TrialReady,
    TrialStarted,
)
from conductor.run.stop_line import StopAttempt, StopLine, unconfirmed_message
from conductor.run.trial_machine import Phase, RunnerError, Step, TrialMachine
from conductor.run.walking import CallResult, WalkCommand, send_reset, send_stop, send_walk
from db.errors import DatabaseUnavailable
from db.models import utcnow
from db.store import Store
from i3sa_records.event_kinds import EventKind
from i3sa_records.states import SessionState, TrialState
from robot_config.loader import LoadedConfig
from robot_config.paths import data_dir as default_data_dir

__all__ = ["MOVING", "Phase", "RunnerError", "SessionRunner", "Timeouts"]

MOVING = ("planning", "walking", "stopping")
"""Controller statuses of a robot that has not come to rest."""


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


@dataclass
class _Running:
    """The bookkeeping of the trial being recorded."""

    info: TrialInfo
    recorder: TrialRecorder
    monitor: TrialMonitor
    started: float
    since_ns: int | None = None
    ended: bool = False
    fall_at: float | None = None  # receive time (s) of the monitor's fall finding


class SessionRunner:
    """Runs one I3SA session (see the module docstring for the API)."""

    def __init__(self, loaded: LoadedConfig, operator: str, *, session_id: str | None = None,
                 store: Store | None = None, link=None, data_dir: Path | None = None,
                 timeouts: Timeouts = Timeouts(), accept_config_change: bool = False) -> None:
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
        self.state = protocol.start(self.rules, len(self.levels))
        self.machine = TrialMachine(Phase.READY)
        self.journal: Journal | None = None
        self.current: TrialInfo | None = None
        self.detected: Outcome | None = None
        self._running: _Running | None = None
        self._subscribers: list[Callable[[SessionEvent], None]] = []
        self._actor = Actor(self, self._refusal, self._database_failed)
        self._watch: LinkWatch | None = None
        self._tap = LiveTap(self.config)
        self._closing = threading.Event()
        self._threads: list[threading.Thread] = []
        self._stop_line = StopLine(lambda: send_stop(self.link, self.config.controller, self.timeouts.stop),
                                   self._on_stop_attempt, retry_period=self.timeouts.stop_retry)
        self._estopped_ns = 0
        self._halted: str | None = None  # why the runner takes no more commands (a failed database write)
        self._overridden = False  # the operator overrode a failed pre-flight: trials start despite it
        self._lock = threading.RLock()

    @property
    def phase(self) -> Phase:
        """Where the runner is in the trial lifecycle (`conductor.run.trial_machine`)."""
        return self.machine.phase

    @property
    def lag_events(self) -> int:
        """How many gaps of this machine's own intake the link watch has seen during trials."""
        return self._watch.lag_events if self._watch is not None else 0

    # events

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
        if resumed:
            self._resume()
        else:
            self._create()
        if self.link is None:
            from conductor.run.ros_link import RosLink

            self.link = RosLink(self.config)
        self.journal.link = self.link
        self._recording = self._recording_for(self.link)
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
        self._watch = LinkWatch(self.link, self._tap, self.timeouts, self._closing, running=self._current_run,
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

    def _recording_for(self, link) -> RecorderProcess | LinkRecording:
        """A recorder process of its own for a link over DDS; in this process for the tests' stand-in links."""
        from conductor.run.ros_link import RosLink

        if not isinstance(link, RosLink):
            return LinkRecording(link)
        logs = self.data_dir / "logs"
        logs.mkdir(parents=True, exist_ok=True)
        return RecorderProcess([(s.name, s.type) for s in self.config.topics.all()], link.domain_id,
                               log_path=logs / "recorder.log")

    def _create(self) -> None:
        robot = self.store.robot_for_config(self.config.name, self.loaded.text, str(self.loaded.path),
                                            self.config.leg_length, self.config.mass)
        session = self.journal.open_session(robot.id, self.operator, controller_name=self.config.controller.kind,
                                            protocol=self.rules.model_dump())
        self.session_id = session.id
        self.journal.keep(EventKind.SESSION_OPENED, {"operator": self.operator})
        self._prepare_trial()

    def _resume(self) -> None:
        session = self.store.get_session(self.session_id)
        if session is None:
            raise RunnerError(f"no session {self.session_id} in the database")
        if session.robot.name != self.config.name:
            raise RunnerError(f"session {self.session_id} ran robot {session.robot.name!r}, "
                              f"not {self.config.name!r}")
        check_resume_config(self.store, self.session_id, self.loaded, accept=self.accept_config_change)
        trials = self.store.trials(self.session_id)
        for trial in trials:
            if trial.state == TrialState.RECORDING and trial.outcome is None:
                self.journal.trial(trial.id, TrialState.OUTCOME, outcome=Outcome.INTERRUPTED.value,
                                   detected_outcome=Outcome.INTERRUPTED.value, ended_at=utcnow())
        trials = self.store.trials(self.session_id)
        self.state = protocol.replay(self.rules, len(self.levels),
                                     [Outcome(t.outcome) for t in trials if t.outcome])
        self.journal.keep(EventKind.SESSION_RESUMED, {"operator": self.operator, "trials": len(trials)})
        last = trials[-1] if trials else None
        if self.state.concluded:
            self.machine.place(Phase.CONCLUDED)
            self.current = self._info(last) if last else None
        elif last is None or last.state == TrialState.RESET:
            self._prepare_trial()
        else:
            self.current = self._info(last)
            if last.state == TrialState.READY:
                self.machine.place(Phase.READY)
            elif last.state == TrialState.ENDED:
                self.machine.place(Phase.ENDED)
                self.detected = Outcome(last.detected_outcome) if last.detected_outcome else None
            else:
                self.machine.place(Phase.AWAITING_RESET)

    def _info(self, trial) -> TrialInfo:
        return TrialInfo(trial.id, self.levels[trial.level_index], trial.attempt, trial.trial_number,
                         Path(trial.bag_path))

    def _prepare_trial(self) -> None:
        """Create the next trial row (state `ready`) from the protocol state."""
        level = self.levels[self.state.level_index]
        bag = trial_bag_path(self.data_dir, self.session_id, level.ratio, self.state.trial_number)
        suffix = 1
        while bag.exists() or bag.with_name(bag.name + ".broken").exists():
            suffix += 1
            bag = bag.with_name(f"{self.state.trial_number}-{suffix}")
        trial = self.journal.new_trial(
            level_index=level.index, ratio=level.ratio, step_length=level.step_length,
            step_count=level.step_count, step_time=level.step_time, attempt=self.state.attempt,
            trial_number=self.state.trial_number, bag_path=str(bag))
        self.current = self._info(trial)
        self.machine.move(Phase.READY)

    def close(self, timeout: float = 10.0) -> None:
        """Send stop (a running trial ends aborted), close the bag, stop the threads, the link and the store."""
        if self.phase is Phase.CLOSED:
            return
        if not self._threads:  # open() failed before the runner started: nothing was commanded or recorded
            self._close_resources()
            return
        if self.phase is Phase.RECORDING:
            self._send_stop("conductor closed")
            done = self._submit(EndTrial(Outcome.ABORTED, "conductor closed during the trial", record=True))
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
        self.machine.move(Phase.CLOSED)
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
        not_ready = None if self.phase is Phase.READY else f"the runner is {self.phase.value}, not ready for a trial"
        level = self.current.level if self.current is not None else None
        number = self.current.trial_number if self.current is not None else None
        return self._emit(preflight.check(self.link, self.config.controller, self.data_dir, level, not_ready,
                                          number))

    def wait_until_ready(self, timeout: float, poll: float = 0.2) -> PreflightReport:
        """Poll `preflight()` until it passes or `timeout` seconds pass (for scripts)."""
        deadline = time.monotonic() + timeout
        report = self.preflight()
        while not report.ok and time.monotonic() < deadline and not self._closing.is_set():
            time.sleep(poll)
            report = self.preflight()
        return report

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
        done = self._reported_done()  # judged before the stop goes out: the robot's answer may change its status
        future = self._send_stop(reason)
        if self.phase is Phase.RECORDING:
            self._submit(lambda: self._end_stopped(reason, done))
        return future

    def _reported_done(self) -> bool:
        """Whether the robot has reported the recording trial's walk done (its status since the walk command)."""
        running = self._running
        if running is None or self.link is None:
            return False
        if running.monitor.status == "done":
            return True
        return (self.link.controller_status == "done" and running.since_ns is not None
                and self.link.controller_status_ns >= running.since_ns)

    def _end_stopped(self, reason: str, done: bool) -> TrialEnded | None:
        """A trial the operator stopped ends aborted, unless the robot had reported its walk done: a success."""
        if done:
            return self._end_trial(Outcome.SUCCESS, f"stopped ({reason}) after the robot reported its walk done")
        return self._end_trial(Outcome.ABORTED, f"stopped ({reason})")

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
        self._estopped_ns = time.time_ns()
        self._submit(Annotate(EventKind.STOP_ACKNOWLEDGED))

    @property
    def stop_unconfirmed(self) -> bool:
        """Whether a stop command is still waiting for the robot's confirmation (being retried)."""
        return self._stop_line.unconfirmed

    @property
    def robot_moving(self) -> str | None:
        """The controller's status while the robot has not come to rest (None at rest or without a status).

        A status older than the operator's acknowledgement of an emergency stop no longer counts: the robot
        was stopped by hand after it last spoke.
        """
        if not self.config.controller.status_topic or self.link is None:
            return None
        status = self.link.controller_status
        if status not in MOVING or self.link.controller_status_ns < self._estopped_ns:
            return None
        return status

    def score(self) -> protocol.Score:
        """The I3SA score of the session so far."""
        return protocol.score(self.state)

    # actor

    def _submit(self, command) -> Future:
        """Queue a command for the actor thread (`conductor.run.runner_commands`); Future of its result."""
        return self._actor.submit(command)

    def _refusal(self) -> str | None:
        """Why the runner takes no more commands (closed, or halted by a failed database write), else None."""
        if self._closing.is_set():
            return "the runner is closed"
        return self._halted

    def _current_run(self) -> _Running | None:
        """The bookkeeping of the recording trial (for the link watch)."""
        return self._running

    def _database_failed(self, exc: DatabaseUnavailable) -> None:
        """A database write failed (actor thread): stop the robot, close the bag as aborted, take no more commands.

        What was committed before stays; the trial row says what it said last (a resume marks a trial left
        `recording` as interrupted).
        """
        if self._halted:
            return
        running = self._running
        walking = running is not None and not running.ended
        if walking:
            self._send_stop("database write failed")
        where = f"trial {running.info.trial_number} recorded up to {self._recorded_s(running):.1f} s, its bag kept; " \
            if running is not None else ""
        self._halted = (f"database write failed ({exc}); {where}records committed before are intact: quit, fix the "
                        f"database, then resume the session")
        self.machine.move(Phase.HALTED)
        self._emit(Fault("database", self._halted, running.info.trial_id if running else None, stop_sent=walking))
        if running is not None:
            running.ended = True
            self._close_recorder(outcome_record(Outcome.ABORTED.value, Outcome.ABORTED.value,
                                                f"database write failed: {exc}", "", None))

    @staticmethod
    def _recorded_s(running: _Running) -> float:
        failure = running.recorder.failure
        if failure is not None:
            return failure.recorded_s
        return max(0.0, time.monotonic() - running.started)

    def _on_recording_failed(self, failure: WriteFailure) -> None:
        """The recorder stopped on a write error (its thread): stop the robot, end the trial aborted, say why."""
        running = self._running
        if running is None or running.ended:
            return
        info = running.info
        self._emit(Fault("recorder", f"{failure.cause}: trial {info.trial_number} recorded up to "
                                     f"{failure.recorded_s:.1f} s; records are intact", info.trial_id,
                         stop_sent=True))
        self._send_stop(f"recording failed ({failure.cause})")
        self._submit(EndTrial(Outcome.ABORTED, f"recording failed: {failure.cause} ({failure.error})", record=True))

    def _annotate(self, kind: EventKind, **payload) -> None:
        """One event of the current trial (or of the session between trials), through the journal."""
        self.journal.record(kind, self.current.trial_id if self.current else None, payload)

    def _override_preflight(self, problems: list[str]) -> None:
        self._overridden = True
        self.journal.announce(EventKind.PREFLIGHT_OVERRIDE, {"problems": problems})

    def _start_trial(self, override: bool = False) -> TrialStarted:
        self.machine.require(Step.START_TRIAL)
        report = self.preflight()
        if not report.ok and not (override or self._overridden):
            raise RunnerError("preflight failed: " + "; ".join(report.problems))
        info = self.current
        level = info.level
        self.journal.trial(info.trial_id, TrialState.RECORDING, started_at=utcnow())
        topics = [RecordedTopic(s.name, s.type, qos_from_plain(self.link.publisher_qos(s.name)))
                  for s in self.config.topics.all()]
        custom = {"session": self.session_id, "robot": self.config.name, "operator": self.operator,
                  "level": level.index, "ratio": f"{level.ratio:.2f}", "attempt": info.attempt,
                  "trial_number": info.trial_number, "trial_id": info.trial_id,
                  "step_length": f"{level.step_length:.6f}", "step_count": level.step_count,
                  "step_time": f"{level.step_time:.3f}", "controller": self.config.controller.kind}
        recorder = self._recording.new_trial(info.bag_path, topics, custom, on_error=self._on_recording_failed)
        try:
            recorder.open()
        except RuntimeError as exc:
            self._recording.detach(recorder)
            self.journal.trial(info.trial_id, TrialState.READY, started_at=None)
            self._emit(Fault("recorder", str(exc), info.trial_id))
            raise RunnerError(f"cannot start the trial: {exc}") from exc
        required = {s.name: s.max_silence for s in self.config.topics.all() if s.required}
        monitor = TrialMonitor(level.step_count, self.config.fall_detection, required,
                               use_status=bool(self.config.controller.status_topic))
        self.detected = None
        self._running = _Running(info, recorder, monitor, time.monotonic())
        self.journal.attach(info.trial_id, recorder)
        self.link.add_sink(self._on_message)
        self.machine.move(Phase.RECORDING)
        self._annotate(EventKind.TRIAL_STARTED, level=level.index, ratio=level.ratio, attempt=info.attempt,
                       trial_number=info.trial_number, bag=str(info.bag_path),
                       preflight_overridden=list(report.problems) if not report.ok else [])
        command = WalkCommand(level.step_count, level.step_length, level.step_time)
        sent_ns = time.time_ns()
        result = self._began_anyway(send_walk(self.link, self.config.controller, command, self.timeouts.command),
                                    sent_ns)
        self._annotate(EventKind.COMMAND_SENT, controller=self.config.controller.kind, nsteps=command.nsteps,
                       step_length=command.step_length, step_time=command.step_time,
                       success=result.success, message=result.described(), elapsed_s=round(result.elapsed_s, 3),
                       attempts=result.attempts)
        self._running.since_ns = time.time_ns()
        event = self._emit(TrialStarted(info, result.described()))
        if not result.success:
            self._emit(Fault("command_failed", result.described(), info.trial_id, stop_sent=True))
            self._send_stop("command failed")
            self._end_trial(Outcome.ABORTED, f"walk command failed: {result.described()}", record=True)
        return event

    def _began_anyway(self, result: CallResult, sent_ns: int) -> CallResult:
        """An unanswered start whose walk the robot's status shows begun (its reply was lost or late) is a start."""
        if result.success or result.answered or not self.config.controller.status_topic:
            return result
        status = self.link.controller_status
        if status in ("planning", "walking") and self.link.controller_status_ns >= sent_ns:
            return dataclasses.replace(result, success=True, message=f"no reply, but the robot reports {status}"
                                                                       f" ({result.message})")
        return result

    def _never_moved(self, running: _Running | None) -> bool:
        """Whether the trial's robot never left its start: no touch-down, no walking status seen, not moving now."""
        if running is None:
            return False
        monitor = running.monitor
        moved = monitor.touchdowns > 0 or monitor.seen_walking or monitor.status in MOVING + ("done", "fallen")
        return not moved and self.robot_moving is None

    def _end_trial(self, detected: Outcome, reason: str, *, record: bool = False) -> TrialEnded | None:
        """RECORDING -> ENDED: committed, annotated; the bag stays open until the outcome is entered."""
        running = self._running
        if not self.machine.allows(Step.END_TRIAL) or running is None or running.ended:
            return None
        running.ended = True
        duration = time.monotonic() - running.started
        self.journal.trial(running.info.trial_id, TrialState.ENDED, detected_outcome=detected.value,
                           ended_at=utcnow())
        self.detected = detected
        self.machine.move(Phase.ENDED)
        self._annotate(EventKind.TRIAL_ENDED, detected=detected.value, reason=reason, duration_s=round(duration, 3),
                       touchdowns=running.monitor.touchdowns)
        event = self._emit(TrialEnded(running.info, detected, reason, duration, running.recorder.counts, record,
                                       running.recorder.loss()))
        if record:
            self._enter_outcome(detected, reason, "")
        return event

    def _close_recorder(self, final: dict | None = None) -> RecordingSummary | None:
        running, self._running = self._running, None
        if running is None:
            if final is not None and self.current is not None:
                stamp_closed_bag(self.current.bag_path, final)  # closed before its outcome (resume, quit)
            return None
        self.journal.detach()
        self.link.remove_sink(self._on_message)
        self._recording.detach(running.recorder)
        summary = running.recorder.close(final=final)
        if summary.error and running.recorder.failure is None:  # a failure was reported when it happened
            self._emit(Fault("recorder", summary.error, running.info.trial_id))
        if summary.loss is not None and not self._halted:
            self.journal.keep(EventKind.RECORDING_CLOSED, {"path": str(summary.path),
                                                           "topics": dict(summary.loss.topics)},
                              trial_id=running.info.trial_id)
        return summary

    def _enter_outcome(self, outcome: Outcome, reason: str, note: str) -> OutcomeRecorded:
        self.machine.require(Step.ENTER_OUTCOME)
        info = self.current
        reset_needed = not (outcome is Outcome.ABORTED and self._never_moved(self._running))
        self.journal.trial(info.trial_id, TrialState.OUTCOME, outcome=outcome.value,
                           invalid_reason=reason if outcome is Outcome.INVALID else "", notes=note)
        running = self._running
        tipping = running.recorder.elapsed_s(running.fall_at) if running and running.fall_at else None
        record = outcome_record(outcome.value, self.detected.value if self.detected else None, reason, note, tipping)
        self._annotate(EventKind.OUTCOME, **record)
        summary = self._close_recorder(record)
        self.state = protocol.record(self.state, outcome)
        event = self._emit(OutcomeRecorded(info, outcome, reason, note, self.state.level_index,
                                           self.state.attempt, self.state.concluded, reset_needed,
                                           summary.loss if summary is not None else None))
        if self.state.concluded:
            score = protocol.score(self.state)
            self.journal.session(SessionState.CONCLUDED, ended_at=utcnow(), highest_ratio=score.highest_ratio,
                                 ended_ratio=score.ended_ratio, ended_attempt=score.ended_attempt)
            self.journal.keep(EventKind.PROTOCOL_CONCLUDED, dataclasses.asdict(score))
            self.machine.move(Phase.CONCLUDED)
            self._emit(ProtocolConcluded(score, self.state.reason))
        elif reset_needed:
            self.machine.move(Phase.AWAITING_RESET)
        else:  # the robot never left its start: no lift, no reset service, the next trial is set up at once
            self.journal.trial(info.trial_id, TrialState.RESET, reset_at=utcnow())
            self._annotate(EventKind.RESET_NOT_NEEDED, reason="the robot never moved")
            self._prepare_trial()
            self._emit(TrialReady(self.current))
        return event

    def _confirm_reset(self) -> ResetConfirmed:
        self.machine.require(Step.CONFIRM_RESET)
        info = self.current
        moving = self.robot_moving
        if moving:
            raise RunnerError(f"the robot has not stopped yet (status {moving}): wait for it to stop, then confirm"
                              " the reset")
        if self.stop_unconfirmed:  # a retried stop would otherwise reach the robot during the next trial
            raise RunnerError("the robot has not confirmed the stop yet (it is being retried): wait for its answer,"
                              " or say that it was stopped by its emergency stop, then confirm the reset")
        result = send_reset(self.link, self.config.controller, self.timeouts.reset)
        if not result.success:
            self.journal.keep(EventKind.RESET_FAILED, {"message": result.message}, trial_id=info.trial_id)
            self._emit(Fault("reset_failed", result.message, info.trial_id))
            raise RunnerError(f"the robot's reset failed ({result.message}); confirm the reset again")
        self.journal.trial(info.trial_id, TrialState.RESET, reset_at=utcnow())
        self.journal.keep(EventKind.RESET_CONFIRMED, {"message": result.message}, trial_id=info.trial_id)
        event = self._emit(ResetConfirmed(info.trial_id, result.success, result.message))
        self._prepare_trial()
        self._emit(TrialReady(self.current))
        return event

    def _note(self, text: str) -> NoteAdded:
        self._annotate(EventKind.NOTE, text=text)
        return self._emit(NoteAdded(text, self.current.trial_id if self.current else None))

    # stop

    def _send_stop(self, reason: str) -> Future:
        """Send stop now and retry until confirmed (`conductor.run.stop_line`); Future of the first answer."""
        return self._stop_line.request(reason)

    def _on_stop_attempt(self, attempt: StopAttempt) -> None:
        """A stop call's answer (stop thread): an event each time, a fault on a request's first failure."""
        self._emit(StopSent(attempt.reason, attempt.success, attempt.message, attempt.attempt, attempt.final))
        trial_id = self.current.trial_id if self.current else None
        if not attempt.success and attempt.attempt == 1 and attempt.called:
            self._emit(Fault("stop_failed", unconfirmed_message(attempt.message, self.timeouts.stop_retry),
                             trial_id))
        if attempt.attempt > 1 or not attempt.success:
            payload = {"reason": attempt.reason, "attempt": attempt.attempt, "confirmed": attempt.success,
                       "message": attempt.message}
            self._submit(lambda: self._annotate("stop_confirmed" if attempt.success else "stop_unconfirmed",
                                                **payload))

    # link callbacks and the watch thread

    def _on_message(self, topic: str, t_ns: int, raw: bytes) -> None:
        if self._running is not None:
            self._tap.put(topic, t_ns, raw)

    def _on_status(self, status: str) -> None:
        self._tap.put_status(status)
        self._emit(ControllerStatus(status))

    def _finding_ends(self, running: _Running, detected: Outcome, finding: MonitorEvent,
                      record: bool = False) -> TrialEnded | None:
        if self._running is not running:
            return None
        if finding.kind == "fall":
            running.fall_at = finding.t
        self._annotate(EventKind.detected(finding.kind), **{k: v for k, v in finding.detail.items()})
        return self._end_trial(detected, f"{finding.kind} ({', '.join(f'{k}={v}' for k, v in finding.detail.items())})",
                               record=record)

