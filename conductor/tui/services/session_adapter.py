"""The bridge between `conductor.run.session.SessionRunner` and the app: runner events (emitted on the runner's
and the ROS link's threads) become Textual messages posted with the thread-safe `post_message`; live samples
(about 10 Hz) are buffered in a deque that the app drains on its own timer, so the UI loop is never flooded.

The app calls the blocking methods here only from thread workers.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

from analysis.outcomes import Outcome
from conductor.run import session_events as ev
from conductor.run.session import Phase, SessionRunner
from conductor.tui.services import messages
from conductor.tui.services.records import Progress, session_progress
from conductor.tui.services.session_request import SessionRequest
from conductor.tui.services.views import PreflightView
from conductor.tui.widgets.live_panel import LiveReading
from db.store import Store
from robot_config import load_robot_config

CALL_TIMEOUT_S = 15.0
LIVE_BUFFER = 600
DISCOVERY_S = 2.0
"""Time the robot's topics and services get to be discovered before a pre-flight may call them missing."""


def live_reading(event: ev.Live) -> LiveReading:
    """The panel's reading of one runner Live event."""
    return LiveReading(event.elapsed_s, event.touchdowns, event.tilt_deg, event.cop_margin_m, event.controller_status,
                       event.real_time_factor)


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
        self._lock = threading.Lock()
        self._operator_outcome = threading.Event()
        self._opened = time.monotonic()
        silences = [t.max_silence for t in runner.config.topics.all() if t.required]
        self._settle_s = DISCOVERY_S + max(silences, default=1.0)
        runner.subscribe(self._on_event)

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

    # runner events -> messages (runner threads)

    def _on_event(self, event: ev.SessionEvent) -> None:
        if isinstance(event, ev.Live):
            self._live.append(live_reading(event))
            return
        if isinstance(event, ev.OutcomeRecorded):
            if not self._operator_outcome.is_set():
                self.post(messages.OutcomeRecordedByRunner(event))
        elif type(event) in messages.FORWARDED:
            self.post(messages.FORWARDED[type(event)](event))

    # what the app calls (worker threads, except drain_live)

    def preflight(self) -> PreflightView:
        """The runner's pre-flight (it alone decides readiness), marked checked once it passed or discovery had
        its time."""
        report = self.runner.preflight()
        settled = time.monotonic() - self._opened >= self._settle_s
        return PreflightView(report, checked=report.ok or settled)

    def log_override(self, problems: Sequence[str]) -> None:
        """The operator overrode a failed pre-flight: the runner logs it and starts trials despite it."""
        self.runner.override_preflight(problems).result(timeout=CALL_TIMEOUT_S)

    def progress(self) -> Progress:
        """The protocol progress as the store now holds it."""
        return session_progress(self.store, self.session_id)

    def start_trial(self) -> None:
        """Open the bag and send the walk command; raises the runner's refusal (none after an override)."""
        self.runner.start_trial().result(timeout=CALL_TIMEOUT_S)

    def stop(self, reason: str) -> None:
        """Send the stop command now (returns at once; the runner ends a recording trial)."""
        self.runner.stop(reason)

    def acknowledge_stop(self) -> None:
        """The operator stopped the robot with its own emergency stop: the runner stops retrying."""
        self.runner.acknowledge_stop()

    def enter_outcome(self, outcome: Outcome, reason: str, note: str) -> None:
        """Store the operator's outcome of the ended trial."""
        self._operator_outcome.set()
        try:
            self.runner.enter_outcome(outcome, reason, note).result(timeout=CALL_TIMEOUT_S)
        finally:
            self._operator_outcome.clear()

    def confirm_reset(self) -> None:
        """Confirm the lift reset (the robot's reset service is called) and set up the next trial."""
        self.runner.confirm_reset().result(timeout=CALL_TIMEOUT_S)

    def note(self, text: str) -> None:
        """Store an operator note (in the bag too while recording)."""
        self.runner.note(text).result(timeout=CALL_TIMEOUT_S)

    def drain_live(self) -> list[LiveReading]:
        """The live readings received since the last call, oldest first."""
        out = []
        while self._live:
            out.append(self._live.popleft())
        return out

    def close(self) -> None:
        """Close the runner (a recording trial is stopped and recorded aborted)."""
        self.runner.unsubscribe(self._on_event)
        self.runner.close()


def open_session(request: SessionRequest, store: Store, post: Callable[[Any], None]) -> SessionAdapter:
    """Create (or resume) the session of `request` and open its runner (starts the ROS link)."""
    if request.resume_id:
        session = store.get_session(request.resume_id)
        if session is None:
            raise KeyError(f"no session {request.resume_id}")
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
