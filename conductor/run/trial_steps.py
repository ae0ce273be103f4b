"""The steps of a trial, run on the runner's actor thread in the order they were asked for: set the trial up,
start it (bag, walk command, monitor), end it, take its outcome, reset the robot, and the failures that cut it.

`TrialSteps` holds what the trial lifecycle is (the phase machine, the current trial, the protocol's state, the
recording trial's bookkeeping); every record goes through the session's `Journal`. `SessionRunner` owns the
threads, the link and the stop line, and asks for these steps through `conductor.run.runner_commands`.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path

from analysis.outcomes import outcome_record
from conductor.run import preflight, protocol
from conductor.run.journal import Journal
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
from conductor.run.session_events import (
    Fault,
    NoteAdded,
    OutcomeRecorded,
    PreflightReport,
    ProtocolConcluded,
    ResetConfirmed,
    SessionEvent,
    TrialEnded,
    TrialInfo,
    TrialReady,
    TrialStarted,
)
from conductor.run.session_opening import create_session, resume_session
from conductor.run.trial_machine import Phase, RunnerError, Step, TrialMachine
from conductor.run.walking import CallResult, WalkCommand, send_reset, send_walk
from db.errors import DatabaseUnavailable
from db.models import utcnow
from i3sa_records.event_kinds import EventKind
from i3sa_records.states import SessionState, TrialState

MOVING = ("planning", "walking", "stopping")
"""Controller statuses of a robot that has not come to rest."""


@dataclass
class RunningTrial:
    """The bookkeeping of the trial being recorded."""

    info: TrialInfo
    recorder: TrialRecorder
    monitor: TrialMonitor
    started: float
    since_ns: int | None = None
    ended: bool = False
    fall_at: float | None = None  # receive time (s) of the monitor's fall finding


def bag_custom_data(session_id: str | None, config, operator: str, info: TrialInfo) -> dict[str, object]:
    """What a trial's bag says about itself in its custom data (its session, robot, level and step); the ratio
    as the number itself, written as its exact text (`str(float)`), so that levels 0.200 and 0.205 stay apart."""
    level = info.level
    return {"session": session_id, "robot": config.name, "operator": operator,
            "level": level.index, "ratio": float(level.ratio), "attempt": info.attempt,
            "trial_number": info.trial_number, "trial_id": info.trial_id,
            "step_length": f"{level.step_length:.6f}", "step_count": level.step_count,
            "step_time": f"{level.step_time:.3f}", "controller": config.controller.kind}


class TrialBook:
    """Where a session's trials stand (the phase, the current trial, the protocol's state, the recording trial)
    and how the next one is set up; the runner's link, recording and journal are set when it opens."""

    def __init__(self, config, operator: str, data_dir: Path, timeouts, levels: list[Level], rules, *, tap,
                 emit: Callable[[SessionEvent], SessionEvent], end_aborted: Callable[[str], Future],
                 send_stop: Callable[[str], Future], stop_unconfirmed: Callable[[], bool],
                 stop_distrusted: Callable[[], str | None], walk_commanded: Callable[[], None],
                 record_later: Callable[[EventKind, int | None, dict], Future]) -> None:
        self.config, self.operator, self.data_dir, self.timeouts = config, operator, data_dir, timeouts
        self.levels = levels
        self.tap = tap
        self.emit, self.send_stop, self.stop_unconfirmed = emit, send_stop, stop_unconfirmed
        self.stop_distrusted = stop_distrusted  # why the stop service is called no more (it started a walk)
        self.walk_commanded = walk_commanded  # a walk from now on is the walk command's, not a stop's
        self.end_aborted = end_aborted  # asks the actor thread to end the recording trial aborted, recorded
        self.record_later = record_later  # asks the actor thread to record an event (from another thread)
        self.link = None
        self.recording = None  # the session's RecorderProcess or LinkRecording
        self.journal: Journal | None = None
        self.machine = TrialMachine(Phase.READY)
        self.state = protocol.start(rules, len(levels))
        self.current: TrialInfo | None = None
        self.detected: Outcome | None = None
        self.running: RunningTrial | None = None
        self.halted: str | None = None  # why the runner takes no more commands (a failed database write)
        self.overridden = False  # the operator overrode a failed pre-flight: trials start despite it
        self.estopped_ns = 0  # when the operator said the robot was stopped by its own emergency stop

    def preflight(self) -> PreflightReport:
        """Whether a trial can start (`conductor.run.preflight`), emitted."""
        phase = self.machine.phase
        not_ready = None if phase is Phase.READY else f"the runner is {phase.value}, not ready for a trial"
        level = self.current.level if self.current is not None else None
        number = self.current.trial_number if self.current is not None else None
        return self.emit(preflight.check(self.link, self.config.controller, self.data_dir, level, not_ready, number,
                                         self.stop_distrusted()))

    @property
    def robot_moving(self) -> str | None:
        """The controller's status while the robot has not come to rest (None at rest or without a status); a
        status older than the operator's acknowledgement of an emergency stop no longer counts."""
        if not self.config.controller.status_topic or self.link is None:
            return None
        status = self.link.controller_status
        if status not in MOVING or self.link.controller_status_ns < self.estopped_ns:
            return None
        return status

    # setting trials up

    def begin(self, journal: Journal, store, loaded, session_id: str | None, rules, *,
              accept_config_change: bool) -> str:
        """Create the session's rows, or resume its stored ones where they left off; the session's id."""
        self.journal = journal
        if session_id is None:
            session_id = create_session(store, journal, loaded, self.operator, rules)
            self.prepare_trial()
        else:
            self.state, last = resume_session(store, journal, loaded, session_id, self.operator, rules,
                                              len(self.levels), accept_config_change=accept_config_change)
            self.resume_at(last)
        return session_id

    def info(self, trial) -> TrialInfo:
        return TrialInfo(trial.id, self.levels[trial.level_index], trial.attempt, trial.trial_number,
                         Path(trial.bag_path))

    def prepare_trial(self) -> None:
        """Create the next trial row (state `ready`) from the protocol state."""
        level = self.levels[self.state.level_index]
        bag = trial_bag_path(self.data_dir, self.journal.session_id, level.ratio, self.state.trial_number)
        suffix = 1
        while bag.exists() or bag.with_name(bag.name + ".broken").exists():
            suffix += 1
            bag = bag.with_name(f"{self.state.trial_number}-{suffix}")
        trial = self.journal.new_trial(
            level_index=level.index, ratio=level.ratio, step_length=level.step_length,
            step_count=level.step_count, step_time=level.step_time, attempt=self.state.attempt,
            trial_number=self.state.trial_number, bag_path=str(bag))
        self.current = self.info(trial)
        self.machine.move(Phase.READY)

    def resume_at(self, last) -> None:
        """A resumed session goes on where its last stored trial (or none) left it."""
        if self.state.concluded:
            self.machine.place(Phase.CONCLUDED)
            self.current = self.info(last) if last else None
        elif last is None or last.state == TrialState.RESET:
            self.prepare_trial()
        else:
            self.current = self.info(last)
            if last.state == TrialState.READY:
                self.machine.place(Phase.READY)
            elif last.state == TrialState.ENDED:
                self.machine.place(Phase.ENDED)
                self.detected = Outcome(last.detected_outcome) if last.detected_outcome else None
            else:
                self.machine.place(Phase.AWAITING_RESET)

    def annotate(self, kind: EventKind, **payload) -> None:
        """One event of the current trial (or of the session between trials), through the journal."""
        self.journal.record(kind, self.current.trial_id if self.current else None, payload)

    def on_message(self, topic: str, t_ns: int, raw: bytes) -> None:
        """A sample of the link while a trial records: to the live tap (for the monitor)."""
        if self.running is not None:
            self.tap.put(topic, t_ns, raw)


class TrialSteps(TrialBook):
    """The steps that move a session's trials along (module docstring), and the failures that cut one."""

    def override_preflight(self, problems: list[str]) -> None:
        self.overridden = True
        self.journal.announce(EventKind.PREFLIGHT_OVERRIDE, {"problems": problems})

    def start_trial(self, override: bool = False) -> TrialStarted:
        self.machine.require(Step.START_TRIAL)
        report = self.preflight()
        distrusted = self.stop_distrusted()
        if distrusted:  # no override: a walk nothing here can stop must not begin
            raise RunnerError(f"cannot start a trial: the robot cannot be stopped from here ({distrusted})")
        if not report.ok and not (override or self.overridden):
            raise RunnerError("preflight failed: " + "; ".join(report.problems))
        info = self.current
        level = info.level
        self.journal.trial(info.trial_id, TrialState.RECORDING, started_at=utcnow())
        recorder = self._open_recorder(info)
        required = {s.name: s.max_silence for s in self.config.topics.all() if s.required}
        monitor = TrialMonitor(level.step_count, self.config.fall_detection, required,
                               use_status=bool(self.config.controller.status_topic))
        self.detected = None
        self.running = RunningTrial(info, recorder, monitor, time.monotonic())
        self.journal.attach(info.trial_id, recorder)
        self.link.add_sink(self.on_message)
        self.machine.move(Phase.RECORDING)
        self.annotate(EventKind.TRIAL_STARTED, level=level.index, ratio=level.ratio, attempt=info.attempt,
                      trial_number=info.trial_number, bag=str(info.bag_path),
                      preflight_overridden=list(report.problems) if not report.ok else [])
        command = WalkCommand(level.step_count, level.step_length, level.step_time)
        self.walk_commanded()
        sent_ns = time.time_ns()
        result = self._began_anyway(send_walk(self.link, self.config.controller, command, self.timeouts.command),
                                    sent_ns)
        self.annotate(EventKind.COMMAND_SENT, controller=self.config.controller.kind, nsteps=command.nsteps,
                      step_length=command.step_length, step_time=command.step_time,
                      success=result.success, message=result.described(), elapsed_s=round(result.elapsed_s, 3),
                      attempts=result.attempts)
        self.running.since_ns = time.time_ns()
        event = self.emit(TrialStarted(info, result.described()))
        if not result.success:
            self.emit(Fault("command_failed", result.described(), info.trial_id, stop_sent=True))
            self.send_stop("command failed")
            self.end_trial(Outcome.ABORTED, f"walk command failed: {result.described()}", record=True)
        return event

    def _open_recorder(self, info: TrialInfo) -> TrialRecorder:
        """The trial's bag, opened; a bag that cannot be opened leaves the trial `ready` and refuses the start."""
        topics = [RecordedTopic(s.name, s.type, qos_from_plain(self.link.publisher_qos(s.name)))
                  for s in self.config.topics.all()]
        custom = bag_custom_data(self.journal.session_id, self.config, self.operator, info)
        recorder = self.recording.new_trial(info.bag_path, topics, custom, on_error=self.on_recording_failed)
        try:
            recorder.open()
        except RuntimeError as exc:
            self.recording.detach(recorder)
            self.journal.trial(info.trial_id, TrialState.READY, started_at=None)
            self.emit(Fault("recorder", str(exc), info.trial_id))
            raise RunnerError(f"cannot start the trial: {exc}") from exc
        return recorder

    def _began_anyway(self, result: CallResult, sent_ns: int) -> CallResult:
        """An unanswered start whose walk the robot's status shows begun (its reply was lost or late) is a start."""
        if result.success or result.answered or not self.config.controller.status_topic:
            return result
        status = self.link.controller_status
        if status in ("planning", "walking") and self.link.controller_status_ns >= sent_ns:
            return dataclasses.replace(result, success=True, message=f"no reply, but the robot reports {status}"
                                                                       f" ({result.message})")
        return result

    def never_moved(self, running: RunningTrial | None) -> bool:
        """Whether the trial's robot never left its start: no touch-down, no walking status seen, not moving now."""
        if running is None:
            return False
        monitor = running.monitor
        moved = monitor.touchdowns > 0 or monitor.seen_walking or monitor.status in MOVING + ("done", "fallen")
        return not moved and self.robot_moving is None

    def reported_done(self) -> bool:
        """Whether the robot has reported the recording trial's walk done (its status since the walk command)."""
        running = self.running
        if running is None or self.link is None:
            return False
        if running.monitor.status == "done":
            return True
        return (self.link.controller_status == "done" and running.since_ns is not None
                and self.link.controller_status_ns >= running.since_ns)

    def end_stopped(self, reason: str, done: bool) -> TrialEnded | None:
        """A trial the operator stopped ends aborted, unless the robot had reported its walk done: a success."""
        if done:
            return self.end_trial(Outcome.SUCCESS, f"stopped ({reason}) after the robot reported its walk done")
        return self.end_trial(Outcome.ABORTED, f"stopped ({reason})")

    def end_trial(self, detected: Outcome, reason: str, *, record: bool = False) -> TrialEnded | None:
        """RECORDING -> ENDED: committed, annotated; the bag stays open until the outcome is entered."""
        running = self.running
        if not self.machine.allows(Step.END_TRIAL) or running is None or running.ended:
            return None
        running.ended = True
        duration = time.monotonic() - running.started
        self.journal.trial(running.info.trial_id, TrialState.ENDED, detected_outcome=detected.value,
                           ended_at=utcnow())
        self.detected = detected
        self.machine.move(Phase.ENDED)
        self.annotate(EventKind.TRIAL_ENDED, detected=detected.value, reason=reason, duration_s=round(duration, 3),
                      touchdowns=running.monitor.touchdowns)
        event = self.emit(TrialEnded(running.info, detected, reason, duration, running.recorder.counts, record,
                                     running.recorder.loss()))
        if record:
            self.enter_outcome(detected, reason, "")
        return event

    def finding_ends(self, running: RunningTrial, detected: Outcome, finding: MonitorEvent,
                     record: bool = False) -> TrialEnded | None:
        """A terminal finding of the monitor ends the trial it was made in, if that one still records."""
        if self.running is not running:
            return None
        if finding.kind == "fall":
            running.fall_at = finding.t
        self.annotate(EventKind.detected(finding.kind), **{k: v for k, v in finding.detail.items()})
        return self.end_trial(detected, f"{finding.kind} ({', '.join(f'{k}={v}' for k, v in finding.detail.items())})",
                              record=record)

    def close_recorder(self, final: dict | None = None) -> RecordingSummary | None:
        running, self.running = self.running, None
        if running is None:
            if final is not None and self.current is not None:
                stamp_closed_bag(self.current.bag_path, final)  # closed before its outcome (resume, quit)
            return None
        self.journal.detach()
        self.link.remove_sink(self.on_message)
        self.recording.detach(running.recorder)
        summary = running.recorder.close(final=final)
        if summary.error and running.recorder.failure is None:  # a failure was reported when it happened
            self.emit(Fault("recorder", summary.error, running.info.trial_id))
        if summary.loss is not None and not self.halted:
            self.journal.keep(EventKind.RECORDING_CLOSED, {"path": str(summary.path),
                                                           "topics": dict(summary.loss.topics),
                                                           **({"kept": summary.kept} if summary.kept else {})},
                              trial_id=running.info.trial_id)
        if summary.kept and not self.halted:
            self.note_kept(running.info, summary)
        return summary

    def note_kept(self, info: TrialInfo, summary: RecordingSummary) -> None:
        """A bag whose place was lost while it recorded: the trial's row says where what it recorded is (its notes,
        and its bag path when the bag was kept elsewhere), or that nothing of it could be kept."""
        trial = self.journal.trial_row(info.trial_id)
        note = f"bag: {summary.kept}"
        changes: dict[str, str] = {"notes": f"{trial.notes}; {note}" if trial and trial.notes else note}
        if Path(summary.path) != Path(info.bag_path) and Path(summary.path).is_dir():
            changes["bag_path"] = str(summary.path)
        self.journal.amend_trial(info.trial_id, **changes)

    def enter_outcome(self, outcome: Outcome, reason: str, note: str) -> OutcomeRecorded:
        self.machine.require(Step.ENTER_OUTCOME)
        info = self.current
        reset_needed = not (outcome is Outcome.ABORTED and self.never_moved(self.running))
        self.journal.trial(info.trial_id, TrialState.OUTCOME, outcome=outcome.value,
                           invalid_reason=reason if outcome is Outcome.INVALID else "", notes=note)
        running = self.running
        tipping = running.recorder.elapsed_s(running.fall_at) if running and running.fall_at else None
        record = outcome_record(outcome.value, self.detected.value if self.detected else None, reason, note, tipping)
        self.annotate(EventKind.OUTCOME, **record)
        summary = self.close_recorder(record)
        self.state = protocol.record(self.state, outcome)
        event = self.emit(OutcomeRecorded(info, outcome, reason, note, self.state.level_index,
                                          self.state.attempt, self.state.concluded, reset_needed,
                                          summary.loss if summary is not None else None,
                                          (summary.kept or "") if summary is not None else ""))
        if self.state.concluded:
            score = protocol.score(self.state)
            self.journal.session(SessionState.CONCLUDED, ended_at=utcnow(), highest_ratio=score.highest_ratio,
                                 ended_ratio=score.ended_ratio, ended_attempt=score.ended_attempt)
            self.journal.keep(EventKind.PROTOCOL_CONCLUDED, dataclasses.asdict(score))
            self.machine.move(Phase.CONCLUDED)
            self.emit(ProtocolConcluded(score, self.state.reason))
        elif reset_needed:
            self.machine.move(Phase.AWAITING_RESET)
        else:  # the robot never left its start: no lift, no reset service, the next trial is set up at once
            self.journal.trial(info.trial_id, TrialState.RESET, reset_at=utcnow())
            self.annotate(EventKind.RESET_NOT_NEEDED, reason="the robot never moved")
            self.prepare_trial()
            self.emit(TrialReady(self.current))
        return event

    def confirm_reset(self) -> ResetConfirmed:
        self.machine.require(Step.CONFIRM_RESET)
        info = self.current
        moving = self.robot_moving
        if moving:
            raise RunnerError(f"the robot has not stopped yet (status {moving}): wait for it to stop, then confirm"
                              " the reset")
        if self.stop_unconfirmed():  # a retried stop would otherwise reach the robot during the next trial
            raise RunnerError("the robot has not confirmed the stop yet (it is being retried): wait for its answer,"
                              " or say that it was stopped by its emergency stop, then confirm the reset")
        result = send_reset(self.link, self.config.controller, self.timeouts.reset)
        if not result.success:
            self.journal.keep(EventKind.RESET_FAILED, {"message": result.message}, trial_id=info.trial_id)
            self.emit(Fault("reset_failed", result.message, info.trial_id))
            raise RunnerError(f"the robot's reset failed ({result.message}); confirm the reset again")
        self.journal.trial(info.trial_id, TrialState.RESET, reset_at=utcnow())
        self.journal.keep(EventKind.RESET_CONFIRMED, {"message": result.message}, trial_id=info.trial_id)
        event = self.emit(ResetConfirmed(info.trial_id, result.success, result.message))
        self.prepare_trial()
        self.emit(TrialReady(self.current))
        return event

    def note(self, text: str) -> NoteAdded:
        self.annotate(EventKind.NOTE, text=text)
        return self.emit(NoteAdded(text, self.current.trial_id if self.current else None))

    # failures

    def database_failed(self, exc: DatabaseUnavailable) -> None:
        """A database write failed (actor thread): stop the robot, close the bag as aborted, take no more commands.

        What was committed before stays; the trial row says what it said last (a resume marks a trial left
        `recording` as interrupted).
        """
        if self.halted:
            return
        running = self.running
        walking = running is not None and not running.ended
        if walking:
            self.send_stop("database write failed")
        where = f"trial {running.info.trial_number} recorded up to {recorded_s(running):.1f} s, its bag kept; " \
            if running is not None else ""
        self.halted = (f"database write failed ({exc}); {where}records committed before are intact: quit, fix the "
                       f"database, then resume the session")
        self.machine.move(Phase.HALTED)
        self.emit(Fault("database", self.halted, running.info.trial_id if running else None, stop_sent=walking))
        if running is not None:
            running.ended = True
            self.close_recorder(outcome_record(Outcome.ABORTED.value, Outcome.ABORTED.value,
                                               f"database write failed: {exc}", "", None))

    def on_recording_failed(self, failure: WriteFailure) -> None:
        """The recorder stopped on a write error (its thread): stop the robot, end the trial aborted, say why."""
        running = self.running
        if running is None:
            return
        info = running.info
        payload = {"path": str(info.bag_path), "cause": failure.cause, "error": failure.error,
                   "recorded_s": failure.recorded_s}
        self.record_later(EventKind.RECORDING_FAILED, info.trial_id, payload)
        if running.ended:  # the bag records on until the outcome is entered: the trial itself was over
            self.emit(Fault("recorder", f"{failure.cause}: the bag of trial {info.trial_number} stopped at "
                                        f"{failure.recorded_s:.1f} s, after the trial ended; records are intact",
                            info.trial_id))
            return
        self.emit(Fault("recorder", f"{failure.cause}: trial {info.trial_number} recorded up to "
                                    f"{failure.recorded_s:.1f} s; records are intact", info.trial_id,
                        stop_sent=True))
        self.send_stop(f"recording failed ({failure.cause})")
        why = failure.error if failure.cause in failure.error else f"{failure.cause} ({failure.error})"
        self.end_aborted(f"recording failed: {why}")


def recorded_s(running: RunningTrial) -> float:
    """How much of a trial was recorded: up to its recorder's failure, else up to now."""
    failure = running.recorder.failure
    if failure is not None:
        return failure.recorded_s
    return max(0.0, time.monotonic() - running.started)
