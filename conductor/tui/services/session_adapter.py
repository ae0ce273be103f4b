"""The bridge between `conductor.run.session.SessionRunner` and the app: runner events (emitted on the runner's
and the ROS link's threads) become Textual messages posted with the thread-safe `post_message`; live samples
(about 10 Hz) are buffered in a deque that the app drains on its own timer, so the UI loop is never flooded.
Every runner event also goes to the session's log (`conductor.run.session_log`).

The app calls the blocking methods here only from thread workers. They wait for the runner as long as its own
bounds allow (closing a bag on a busy machine takes tens of seconds) and raise `RunnerNotAnswering`, with what
was asked, only past them.
"""

from __future__ import annotations

import dataclasses
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout
from typing import Any

from analysis.outcomes import Outcome
from conductor.run import session_events as ev
from conductor.run import session_log
from conductor.run.session import Phase, RunnerError, SessionRunner
from conductor.tui.services import messages
from conductor.tui.services.display_lag import status_late
from conductor.tui.services.records import Progress, session_progress
from conductor.tui.services.session_request import SessionRequest
from conductor.tui.services.views import LiveReading, PreflightView
from db.store import Store
from i3sa_errors import I3saError
from robot_config import load_robot_config

CALL_TIMEOUT_S = 120.0
"""How long a call waits for the runner: well past the runner's own bounds (a bag's close 30 s and its
catch-up, a walk command's retries), so that only a runner that is stuck runs into it."""
LIVE_BUFFER = 600
DISCOVERY_S = 2.0
"""Time the robot's topics and services get to be discovered before a pre-flight may call them missing."""


class RunnerNotAnswering(I3saError, TimeoutError):
    """The runner did not finish a call within `CALL_TIMEOUT_S`."""


def live_reading(event: ev.Live) -> LiveReading:
    """The panel's reading of one runner Live event: times on the robot's clock from the trial's first stamp."""
    intake = event.intake or ev.IntakeTimes()
    trial_s = None
    if intake.first_stamp_ns is not None and intake.stamp_ns is not None:
        trial_s = max(0.0, (intake.stamp_ns - intake.first_stamp_ns) / 1e9)
    late = None
    said, now = intake.status_received_ns, intake.taken_ns
    if status_late(event.controller_status, said, intake.touchdown_received_ns):
        late = max(0.0, (now - said) / 1e9) if said is not None and now is not None else 0.0
    return LiveReading(event.elapsed_s, event.touchdowns, event.tilt_deg, event.cop_margin_m, event.controller_status,
                       event.real_time_factor, trial_s, intake.lag_s, intake.taken_ns, late)


def unfinished(phase: Phase, trial: ev.TrialInfo | None) -> str:
    """What a resumed session's trial waits for before the next can start (`trial 3 awaits its lift reset`)."""
    name = f"trial {trial.trial_number}" if trial is not None else "the last trial"
    if phase is Phase.ENDED:
        return f"{name} ended before the restart: its outcome first"
    if phase is Phase.AWAITING_RESET:
        return f"{name} awaits its lift reset"
    return ""


def wait_for(future: Future, what: str, timeout: float = CALL_TIMEOUT_S):
    """The runner's answer to a call (`what` it was asked); `RunnerNotAnswering` past `timeout`."""
    try:
        return future.result(timeout=timeout)
    except FutureTimeout:
        raise RunnerNotAnswering(f"the runner did not {what} within {timeout:g} s") from None


class SessionAdapter:
    """One open session as the app drives it (see the module docstring)."""

    def __init__(self, runner: SessionRunner, store: Store, post: Callable[[Any], None]) -> None:
        self.runner = runner
        self.store = store
        self.post = post
        self.robot_name = runner.config.name
        self.levels = runner.levels
        self.successes_needed = runner.rules.successes_to_advance
        self._live: deque[LiveReading] = deque(maxlen=LIVE_BUFFER)
        self._recorded_by_runner: set[int] = set()  # trials whose end the runner records itself
        self._zero: tuple[int, int] | None = None  # (trial id, its first robot stamp)
        self._opened = time.monotonic()
        silences = [t.max_silence for t in runner.config.topics.all() if t.required]
        self._settle_s = DISCOVERY_S + max(silences, default=1.0)
        runner.subscribe(self._on_event)
        runner.subscribe(session_log.log_event)

    @property
    def session_id(self) -> str:
        """The stored session's id."""
        return self.runner.session_id

    @property
    def phase(self) -> Phase:
        """The runner's lifecycle phase."""
        return self.runner.phase

    @property
    def detected(self) -> str | None:
        """The monitor's outcome of the trial that ended last (None before any)."""
        return self.runner.detected.value if self.runner.detected else None

    @property
    def current_trial_id(self) -> int | None:
        """The database id of the trial the runner is on."""
        return self.runner.current.trial_id if self.runner.current else None

    @property
    def robot_moving(self) -> str | None:
        """The controller's status while the robot has not come to rest, None at rest (or without a status)."""
        return self.runner.robot_moving

    @property
    def stop_unconfirmed(self) -> bool:
        """Whether a stop is still waiting for the robot's confirmation (the reset waits for it)."""
        return self.runner.stop_unconfirmed

    @property
    def trial_running(self) -> bool:
        """Whether a trial is being recorded now."""
        return self.runner.phase is Phase.RECORDING

    @property
    def trial_zero_ns(self) -> int | None:
        """The current trial's first robot stamp (its zero for the robot's messages), None before its first
        sample or without stamps."""
        zero, current = self._zero, self.current_trial_id
        return zero[1] if zero is not None and zero[0] == current else None

    # runner events -> messages (runner threads)

    def _on_event(self, event: ev.SessionEvent) -> None:
        if isinstance(event, ev.Live):
            first = event.intake.first_stamp_ns if event.intake is not None else None
            if first is not None and (self._zero is None or self._zero[0] != event.trial_id):
                self._zero = (event.trial_id, first)
            self._live.append(live_reading(event))
            return
        if isinstance(event, ev.TrialEnded) and event.recorded_by_runner:
            self._recorded_by_runner.add(event.trial.trial_id)
        if isinstance(event, ev.OutcomeRecorded):
            # the operator's own entry is answered to its worker; only the runner's own record is news
            if event.trial.trial_id in self._recorded_by_runner:
                self.post(messages.OutcomeRecordedByRunner(event))
        elif type(event) in messages.FORWARDED:
            self.post(messages.FORWARDED[type(event)](event))

    # what the app calls (worker threads, except drain_live)

    def preflight(self) -> PreflightView:
        """The runner's pre-flight (it alone decides readiness), marked checked once it passed or discovery had
        its time."""
        report = self.runner.preflight()
        view = PreflightView(report, unfinished=unfinished(self.runner.phase, self.runner.current))
        settled = time.monotonic() - self._opened >= self._settle_s
        return dataclasses.replace(view, checked=not view.robot_problems or settled)

    def log_override(self, problems: Sequence[str]) -> None:
        """The operator overrode a failed pre-flight: the runner records it and starts trials despite it; the
        session's log says so."""
        wait_for(self.runner.override_preflight(problems), "record the pre-flight override")
        session_log.log_override(list(problems))

    def progress(self) -> Progress:
        """The protocol progress as the store now holds it."""
        return session_progress(self.store, self.session_id)

    def start_trial(self) -> None:
        """Open the bag and send the walk command; raises the runner's refusal (none after an override)."""
        wait_for(self.runner.start_trial(), "start the trial")

    def stop(self, reason: str) -> None:
        """Send the stop command now (returns at once; the runner ends a recording trial)."""
        self.runner.stop(reason)

    def acknowledge_stop(self) -> None:
        """The operator stopped the robot with its own emergency stop: the runner stops retrying."""
        self.runner.acknowledge_stop()

    def enter_outcome(self, outcome: Outcome, reason: str, note: str) -> None:
        """Store the operator's outcome of the ended trial (its bag is closed with it: this can take a while)."""
        wait_for(self.runner.enter_outcome(outcome, reason, note), "record the outcome")

    def confirm_reset(self) -> None:
        """Confirm the lift reset (the robot's reset service is called) and set up the next trial."""
        wait_for(self.runner.confirm_reset(), "confirm the lift reset")

    def note(self, text: str) -> None:
        """Store an operator note (in the bag too while recording)."""
        wait_for(self.runner.note(text), "store the note")

    def drain_live(self) -> list[LiveReading]:
        """The live readings received since the last call, oldest first."""
        out = []
        while self._live:
            out.append(self._live.popleft())
        return out

    def close(self) -> None:
        """Close the runner (a recording trial is stopped and recorded aborted)."""
        self.runner.unsubscribe(self._on_event)
        try:
            self.runner.close()
        finally:
            self.runner.unsubscribe(session_log.log_event)


def open_session(request: SessionRequest, store: Store, post: Callable[[Any], None]) -> SessionAdapter:
    """Create (or resume) the session of `request` and open its runner (starts the ROS link)."""
    if request.resume_id:
        session = store.get_session(request.resume_id)
        if session is None:
            raise RunnerError(f"no session {request.resume_id} in the database")
        path = session.robot.config_path or session.robot.name
        loaded = load_robot_config(path)
        runner = SessionRunner(loaded, request.operator or session.operator, session_id=request.resume_id,
                               store=store)
    else:
        loaded = load_robot_config(request.robot_path)
        runner = SessionRunner(loaded, request.operator, store=store)
    adapter = SessionAdapter(runner, store, post)
    try:
        runner.open()
    except BaseException:
        runner.close()  # whatever it had started (its link) ends with it; the cause is what the operator sees
        raise
    if not request.resume_id:
        changes = {k: v for k, v in (("controller_name", request.controller_name),
                                     ("controller_version", request.controller_version),
                                     ("notes", request.notes)) if v}
        if changes:
            store.update_session(runner.session_id, **changes)
    return adapter
