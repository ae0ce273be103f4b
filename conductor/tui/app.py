"""The i3sa operator app (Textual): start -> pre-flight -> trials -> summary, plus the results browser.

Entry point for `i3sa run` without `--headless`: `run_app(args) -> int`, where `args` carries `robot`
(name or path, preselected on the start screen), `operator` (prefilled) and optionally `session` (an id to
resume at once). The app drives the session
through a `SessionAdapter` (conductor/tui/services/session_adapter.py) that a `session_factory` opens for a
`SessionRequest`; all calls into it run in thread workers, and its events arrive as Textual messages.

One key is always active and shown in the footer: ctrl+s sends the robot's stop command at any moment
(during a trial this ends the recording and asks for the outcome). ctrl+q during a trial stops it first.
"""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Callable
from typing import Any

from textual import work
from textual.app import App
from textual.binding import Binding
from textual.notifications import Notify
from textual.screen import ModalScreen, Screen
from textual.worker import get_current_worker

from conductor.text_safety import terminal_safe
from conductor.tui.screens import requests
from conductor.tui.screens.help import HelpScreen
from conductor.tui.screens.modals import FaultModal, NoteModal, OutcomeEntry, OutcomeModal, OutcomeQuestion, ResetModal
from conductor.tui.screens.preflight import PreflightScreen
from conductor.tui.screens.results import ResultsScreen
from conductor.tui.screens.start import StartScreen
from conductor.tui.screens.summary import SummaryScreen
from conductor.tui.screens.trial import TrialScreen
from conductor.tui.services import messages
from conductor.tui.services.analysis_job import run_analysis
from conductor.tui.services.display_lag import behind_s, lag_text
from conductor.tui.services.held_notes import HeldNote, HeldNotes
from conductor.tui.services.records import Progress
from conductor.tui.services.robot_text import readable
from conductor.tui.services.session_request import SessionRequest
from conductor.tui.services.trial_analysis import TrialFigures, trial_figures
from conductor.tui.services.ui_state import last_operator, remember_operator
from conductor.tui.services.views import PreflightView
from db.store import Store
from i3sa_errors import describe

SessionFactory = Callable[[SessionRequest, Store, Callable[[Any], None]], Any]
"""Opens a session for a request: (request, store, post) -> adapter; `post` is the app's thread-safe
`post_message`, through which the adapter delivers `conductor.tui.services.messages`."""

LIVE_PUMP_S = 0.1


class I3saApp(App):
    """The operator terminal UI (see the module docstring)."""

    CSS_PATH = "i3sa.tcss"
    TITLE = "i3sa"
    SUB_TITLE = "I3SA stability assessment"
    ENABLE_COMMAND_PALETTE = False
    BINDINGS = [
        Binding("ctrl+s", "stop", "STOP", priority=True),
        Binding("question_mark", "help", "Help"),
        Binding("f1", "help", "Help", show=False, priority=True),
        Binding("ctrl+q", "quit", "Quit", priority=True),
    ]

    def __init__(self, *, store: Store, session_factory: SessionFactory | None = None, robot: str | None = None,
                 operator: str = "", resume: str | None = None) -> None:
        super().__init__()
        self.store = store
        self.session_factory = session_factory or _default_factory
        self.robot = robot
        self.operator = operator or last_operator()
        self.resume = resume
        self.session = None
        self.trial_screen: TrialScreen | None = None
        self._summary_session: str | None = None  # the session whose summary is showing (shown once)
        self.progress: Progress | None = None
        self.stops_sent = 0
        self._quit_pending = False
        self._fault_open = False
        self._pending_outcome: OutcomeQuestion | None = None
        self._pending_reset: Progress | None = None
        self._held = HeldNotes()
        self.analysis_starter: Callable[[str], Any] | None = None
        """Starts a session's analysis process (None: `i3sa analyze` in the background); injectable for tests."""
        self.analysing = False
        self._analyse_again = False
        self._analysed_trial: int | None = None
        self.figures: TrialFigures | None = None

    async def on_mount(self) -> None:
        self.screen_change_signal.subscribe(self, self._screen_changed)
        self.install_screen(HelpScreen(), name="help")  # built once: `?` then only shows it
        self.set_interval(LIVE_PUMP_S, self._pump)
        # mounted before a resume replaces it: a header removed while it mounts fails its first title update
        await self.push_screen(StartScreen(store=self.store, robot=self.robot, operator=self.operator))
        if self.resume:
            self.begin_session(SessionRequest(robot_path=None, operator=self.operator, resume_id=self.resume))

    # notifications: plain text, never a toast over a dialog

    def notify(self, message: str, *, title: str = "", severity: str = "information", timeout: float | None = None,
               markup: bool = False) -> None:
        """Every notification as plain text (`markup` is ignored): its messages carry the robot's, the config's
        and the operator's words, which must show as written, their control characters escaped."""
        super().notify(terminal_safe(message, newlines=True), title=terminal_safe(title), severity=severity,
                       timeout=timeout, markup=False)

    def _dialog_up(self) -> bool:
        """Whether a modal screen (a dialog or the help) is on top."""
        return bool(self.screen_stack) and isinstance(self.screen_stack[-1], ModalScreen)

    def _on_notify(self, event: Notify) -> None:
        """Hold a notification while a dialog is up (the dialog lists it); else Textual toasts it."""
        if self._dialog_up():
            event.prevent_default()
            n = event.notification
            self._held.hold(HeldNote(n.message, n.title, n.severity, n.timeout, n.markup))
            self._show_held()

    def _show_held(self) -> None:
        screen = self.screen_stack[-1] if self.screen_stack else None
        if hasattr(screen, "show_held"):
            screen.show_held(len(self._held), self._held.latest())

    def _screen_changed(self, _screen: Screen) -> None:
        """A dialog opened: the toasts showing move behind it; the last dialog closed: the held ones show."""
        if self._dialog_up():
            showing = [HeldNote(n.message, n.title, n.severity, n.timeout, n.markup) for n in self._notifications]
            self._held.hold_before(showing)
            if len(self._notifications):
                self.clear_notifications()
            self.call_later(self._show_held)
            return
        for note in self._held.drain():
            self.notify(note.message, title=note.title, severity=note.severity, timeout=note.timeout,
                        markup=note.markup)

    def robot_text(self, text: str) -> str:
        """A robot's message with its nanosecond stamps as times from the current trial's first robot stamp."""
        return readable(text, getattr(self.session, "trial_zero_ns", None))

    # session lifecycle

    def begin_session(self, request: SessionRequest) -> None:
        """Open the session the start screen asked for, then show its pre-flight."""
        self.notify("connecting to the robot…", timeout=3)
        if request.operator and not request.resume_id:
            remember_operator(request.operator)
            self.operator = request.operator
        self._open_session(request)

    def on_begin_session(self, message: requests.BeginSession) -> None:
        self.begin_session(message.request)

    @work(thread=True, exclusive=True, group="session-open")
    def _open_session(self, request: SessionRequest) -> None:
        try:
            session = self.session_factory(request, self.store, self.post_message)
        except Exception as exc:  # noqa: BLE001 - shown to the operator, who can fix the input and retry
            self.call_from_thread(self.notify, f"cannot start the session: {describe(exc)}", severity="error",
                                  timeout=10)
            return
        self.call_from_thread(self._session_opened, session)

    def _session_opened(self, session) -> None:
        self.session = session
        self.switch_screen(PreflightScreen(robot_name=session.robot_name, levels=session.levels,
                                           run_preflight=self._preflight_check))

    def _preflight_check(self) -> PreflightView | None:
        """The open session's pre-flight (run in the screen's thread worker), None once it is closed."""
        session = self.session
        return session.preflight() if session is not None else None

    def abandon_setup(self) -> None:
        """Back from the pre-flight to the start screen (the session stays resumable)."""
        self._close_session()
        self.switch_screen(StartScreen(store=self.store, robot=self.robot, operator=self.operator))

    def on_abandon_setup(self, _message: requests.AbandonSetup) -> None:
        self.abandon_setup()

    async def preflight_passed(self, override: list[str] | None) -> None:
        """Go to the trial screen; an override is logged with what was wrong."""
        if override is not None:
            self._log_override(override)
        self.trial_screen = TrialScreen(robot_name=self.session.robot_name,
                                        successes_needed=self.session.successes_needed)
        await self.switch_screen(self.trial_screen)
        self._refresh_progress()

    async def on_preflight_passed(self, message: requests.PreflightPassed) -> None:
        await self.preflight_passed(message.override)

    @work(thread=True, group="session-call")
    def _log_override(self, problems: list[str]) -> None:
        try:
            self.session.log_override(problems)
        except Exception as exc:  # noqa: BLE001 - the operator must know the override was not logged
            self.call_from_thread(self.notify, f"override not logged: {describe(exc)}", severity="error", timeout=10)

    @work(thread=True, exclusive=True, group="progress")
    def _refresh_progress(self) -> None:
        progress = self.session.progress()
        self.call_from_thread(self._show_progress, progress)

    def _show_progress(self, progress: Progress) -> None:
        self.progress = progress
        if progress.concluded:
            self._show_summary(progress)
            return
        if self.trial_screen is None or self.session is None:
            return
        self.trial_screen.show_progress(progress.rows, progress.current, progress.heading, progress.expected_steps)
        phase = getattr(self.session, "phase", None)
        phase = getattr(phase, "value", phase)
        if phase == "ended":
            self.trial_screen.set_phase("ended")
            self._ask_outcome(OutcomeQuestion(self.session.detected, "resumed: the trial ended before the restart"))
        elif phase == "awaiting_reset":
            self.trial_screen.set_phase("ended")
            self._ask_reset(progress)
        else:
            self.trial_screen.set_phase("ready")

    def _show_summary(self, progress: Progress) -> None:
        if self._summary_session == self.session.session_id:
            return  # the conclusion is reported twice (the outcome's answer, a progress refresh): one summary
        self._summary_session = self.session.session_id
        self.trial_screen = None
        while len(self.screen_stack) > 2:
            self.pop_screen()
        self.switch_screen(SummaryScreen(session_id=self.session.session_id, robot_name=self.session.robot_name,
                                         score=progress.score, rows=progress.rows,
                                         successes_needed=progress.successes_needed,
                                         analysing=self.analysing, store=self.store))

    def new_session(self) -> None:
        """From the summary back to the start screen."""
        self._close_session()
        self.switch_screen(StartScreen(store=self.store, robot=self.robot, operator=self.operator))

    def on_new_session(self, _message: requests.NewSession) -> None:
        self.new_session()

    def open_results(self) -> None:
        """Push the results browser over the current screen."""
        self.push_screen(ResultsScreen(store=self.store))

    def on_open_results(self, _message: requests.OpenResults) -> None:
        self.open_results()

    # the trial

    def start_trial(self) -> None:
        """Start recording and send the walking command (the checklist was ticked)."""
        self.trial_screen.set_phase("starting")
        self._start_trial()

    def on_start_trial(self, _message: requests.StartTrial) -> None:
        self.start_trial()

    @work(thread=True, exclusive=True, group="session-call")
    def _start_trial(self) -> None:
        try:
            self.session.start_trial()
        except Exception as exc:  # noqa: BLE001 - the robot refused or did not answer: tell the operator
            self.call_from_thread(self._start_failed, describe(exc))

    def _start_failed(self, message: str) -> None:
        self.notify(f"trial not started: {self.robot_text(message)}", severity="error", timeout=10)
        if self.trial_screen is not None and self.trial_screen.phase == "starting":
            self.trial_screen.set_phase("recording" if self.session.trial_running else "ready")

    def on_trial_started(self, _message: messages.TrialStarted) -> None:
        if self.trial_screen is not None and self.trial_screen.phase in ("ready", "starting"):
            self.trial_screen.set_phase("recording")

    def on_trial_ended(self, message: messages.TrialEnded) -> None:
        if self.trial_screen is not None:
            self.trial_screen.set_phase("ended")
        if message.event.recorded_by_runner:
            return  # its outcome follows (OutcomeRecordedByRunner): nothing to ask
        question = OutcomeQuestion(message.event.detected.value, messages.ended_detail(message.event))
        if self._fault_open:
            self._pending_outcome = question
            return
        self._ask_outcome(question)

    def _ask_outcome(self, question: OutcomeQuestion) -> None:
        if any(isinstance(s, OutcomeModal) for s in self.screen_stack):
            return
        self.push_screen(OutcomeModal(detected=question.detected, detail=question.detail), self._outcome_entered)

    def on_fault(self, message: messages.Fault) -> None:
        fault = message.event
        if self._stale(fault.trial_id) and fault.fault != "stop_failed":
            return  # a late fault of a trial already reset: it belongs to that trial, not to this one
        self._fault_open = True
        self.bell()
        modal = FaultModal(fault.fault, self.robot_text(fault.message), trial_id=fault.trial_id,
                           stop_sent=fault.stop_sent)
        self.push_screen(modal, lambda estopped, closed=modal: self._fault_acknowledged(closed, estopped))

    def _stale(self, trial_id: int | None) -> bool:
        current = getattr(self.session, "current_trial_id", None) if self.session is not None else None
        return trial_id is not None and current is not None and trial_id != current

    def _fault_acknowledged(self, closed: FaultModal, estopped: bool | None) -> None:
        if estopped and self.session is not None:
            self.session.acknowledge_stop()
            self._refresh_moving()
            self.notify("logged: the robot was stopped with its own emergency stop", severity="warning")
        self._fault_open = any(isinstance(s, FaultModal) and s is not closed for s in self.screen_stack)
        if self._fault_open:
            return
        if self._pending_outcome is not None:
            pending, self._pending_outcome = self._pending_outcome, None
            self._ask_outcome(pending)
        elif self._pending_reset is not None:
            progress, self._pending_reset = self._pending_reset, None
            self._ask_reset(progress)

    def on_stop_answered(self, message: messages.StopAnswered) -> None:
        answer = message.event
        for screen in self.screen_stack:
            if isinstance(screen, FaultModal):
                screen.show_stop(answer.success, self.robot_text(answer.message))
        self._refresh_moving()
        if answer.success:
            again = f" (attempt {answer.attempt})" if answer.attempt > 1 else ""
            self.notify(f"robot confirmed{again}: {self.robot_text(answer.message)}", title="STOP", timeout=5)

    def on_link_warning(self, message: messages.LinkWarning) -> None:
        warning = message.event
        self.notify(self.robot_text(warning.message), title=warning.warning.replace("_", " "), severity="warning",
                    timeout=6)

    def on_controller_status(self, message: messages.ControllerStatus) -> None:
        self._refresh_moving()
        panel = self.trial_screen.live_panel() if self.trial_screen is not None else None
        if panel is not None:
            panel.set_robot_status(message.event.status)

    def _refresh_moving(self) -> None:
        """Tell an open reset dialog whether the robot still moves (the session weighs an acknowledged e-stop)."""
        moving = self._reset_blocker()
        for screen in self.screen_stack:
            if isinstance(screen, ResetModal):
                screen.set_moving(moving)

    def _reset_blocker(self) -> str | None:
        """What the reset waits for: the robot's moving status, or its confirmation of the stop."""
        if self.session is None:
            return None
        return self.session.robot_moving or ("stop not confirmed" if self.session.stop_unconfirmed else None)

    def on_health_update(self, message: messages.HealthUpdate) -> None:
        if self.trial_screen is not None:
            self.trial_screen.update_health(message.event.topics)

    def on_protocol_concluded(self, _message: messages.ProtocolConcluded) -> None:
        """The runner says the protocol ended; the summary follows once the outcome is in the store."""

    def on_outcome_recorded_by_runner(self, message: messages.OutcomeRecordedByRunner) -> None:
        """The runner recorded the outcome itself (link loss): no entry, straight on to the reset."""
        self._pending_outcome = None
        if not self.screen_stack:  # the app is closing (its quit aborted the trial): no screen to go on with
            return
        if isinstance(self.screen, OutcomeModal):  # only from the top: dismiss pops the top screen, a fault's too
            self.screen.dismiss(None)
        self._analysed_trial = getattr(self.session, "current_trial_id", None)
        recorded = message.event
        reason = self.robot_text(recorded.reason) or "the runner gave no reason"
        self.notify(f"trial recorded as {recorded.outcome.value} by the runner: {reason}", severity="warning",
                    timeout=8)
        self._progress_after_outcome()

    @work(thread=True, exclusive=True, group="progress")
    def _progress_after_outcome(self) -> None:
        progress = self.session.progress()
        self.call_from_thread(self._after_outcome, progress)

    def _outcome_entered(self, entry: OutcomeEntry | None) -> None:
        if entry is not None:
            self._analysed_trial = getattr(self.session, "current_trial_id", None)
            if self.trial_screen is not None:
                self.trial_screen.set_phase("saving")
            self._record_outcome(entry)

    @work(thread=True, exclusive=True, group="session-call")
    def _record_outcome(self, entry: OutcomeEntry) -> None:
        try:
            self.session.enter_outcome(entry.outcome, entry.reason, entry.note)
        except Exception as exc:  # noqa: BLE001 - keep the app alive; the operator enters it again
            self.call_from_thread(self._outcome_failed, describe(exc))
            return
        progress = self.session.progress()
        self.call_from_thread(self._after_outcome, progress)

    def _outcome_failed(self, why: str) -> None:
        """The outcome was not recorded: say why, and ask for it again while the trial still waits for one."""
        self.notify(f"outcome not recorded: {why}", severity="error", timeout=10)
        if self.session is None or getattr(self.session.phase, "value", None) != "ended":
            return
        if self.trial_screen is not None:
            self.trial_screen.set_phase("ended")
        self._ask_outcome(OutcomeQuestion(self.session.detected, f"not recorded: {why}"))

    def _after_outcome(self, progress: Progress) -> None:
        self.progress = progress
        if self.trial_screen is not None and self.trial_screen.phase == "saving":
            self.trial_screen.set_phase("ended")  # recorded: what follows is the reset (or the next trial)
        self.analyse_in_background()
        if self._quit_pending:
            self._close_and_exit()
            return
        if progress.concluded:
            self._show_summary(progress)
            return
        phase = getattr(self.session, "phase", None)
        if getattr(phase, "value", phase) == "ready":  # the robot never moved: the runner set up the next trial
            self.notify("no lift reset needed: the robot never left its start", timeout=8)
            self._show_progress(progress)
            return
        if self._fault_open:
            self._pending_reset = progress
            return
        self._ask_reset(progress)

    def _ask_reset(self, progress: Progress) -> None:
        if self._fault_open:
            self._pending_reset = progress  # the operator reads the fault first
            return
        if not any(isinstance(s, ResetModal) for s in self.screen_stack):
            moving = self._reset_blocker()
            figures = self.figures if self.figures and self.figures.trial_id == self._analysed_trial else None
            modal = ResetModal(progress.heading.replace("\n", ", "), moving, figures)
            self.push_screen(modal, self._reset_confirmed)

    def _reset_confirmed(self, _ok: bool | None) -> None:
        if self.trial_screen is not None:
            self.trial_screen.set_phase("resetting")
        self._confirm_reset()

    @work(thread=True, exclusive=True, group="session-call")
    def _confirm_reset(self) -> None:
        try:
            self.session.confirm_reset()
        except Exception as exc:  # noqa: BLE001 - the reset dialog comes again; the operator reads why
            self.call_from_thread(self.notify, f"lift reset not confirmed: {describe(exc)}", severity="warning",
                                  timeout=10)
        else:
            self.call_from_thread(self._close_stale_faults)
        progress = self.session.progress()
        self.call_from_thread(self._show_progress, progress)

    def _close_stale_faults(self) -> None:
        """After a reset, the faults of the trials before it are done with: close their dialogs."""
        screen = self.screen
        if isinstance(screen, FaultModal) and self._stale(screen.trial_id) and screen.kind != "stop_failed":
            screen.dismiss(False)

    def add_note(self) -> None:
        """Ask for an operator note (stored as an event of the session and the current trial)."""
        self.push_screen(NoteModal(), self._note_entered)

    def on_add_note(self, _message: requests.AddNote) -> None:
        self.add_note()

    def _note_entered(self, text: str | None) -> None:
        if text:
            self._save_note(text)

    @work(thread=True, group="session-call")
    def _save_note(self, text: str) -> None:
        try:
            self.session.note(text)
        except Exception as exc:  # noqa: BLE001 - the operator must know the note was not stored
            self.call_from_thread(self.notify, f"note not saved: {describe(exc)}", severity="error", timeout=10)
            return
        self.call_from_thread(self.notify, "note saved")

    # background analysis: each trial as soon as its bag is closed

    def analyse_in_background(self) -> None:
        """Analyse the session's recordings so far in a child process (again after it, if one is running)."""
        if self.session is None or getattr(self.session, "session_id", None) is None:
            return
        if self.analysing:
            self._analyse_again = True
            return
        self.analysing = True
        self._analyse_session(self.session.session_id, self.session.robot_name, self._analysed_trial)

    @work(thread=True, group="trial-analysis")
    def _analyse_session(self, session_id: str, robot: str, trial_id: int | None) -> None:
        worker = get_current_worker()  # cancelled when the app exits: the analysis process is then terminated
        outcome = run_analysis(self.store, session_id, robot, lambda _elapsed: None, lambda: worker.is_cancelled,
                               start=self.analysis_starter)
        if worker.is_cancelled:
            return
        figures = trial_figures(self.store, session_id, trial_id) if trial_id is not None else None
        self.call_from_thread(self._analysed, outcome, figures)

    def _analysed(self, outcome, figures: TrialFigures | None) -> None:
        """A background analysis finished: the reset dialog shows the trial's row, the summary its tables."""
        self.analysing = False
        self.figures = figures or self.figures
        message = outcome.message if figures is None else ""
        for screen in self.screen_stack:
            if isinstance(screen, ResetModal):
                screen.show_figures(figures, message)
            if isinstance(screen, SummaryScreen):
                screen.background_done(outcome)
        if self._analyse_again and self.session is not None:
            self._analyse_again = False
            self.analysing = True
            self._analyse_session(self.session.session_id, self.session.robot_name, self._analysed_trial)

    # live data

    def _pump(self) -> None:
        """10 Hz: move the buffered live readings to the trial screen (one refresh for many samples), and say in
        its header how far it is behind the robot."""
        session, screen = self.session, self.trial_screen
        if session is None or screen is None:
            return
        readings = session.drain_live()
        panel = screen.live_panel()
        if panel is None:
            return
        if readings:
            panel.add_readings(readings)
        last = panel.last
        lag = None
        if last is not None and screen.phase in ("recording", "stopping"):
            lag = lag_text(behind_s(last.intake_lag_s, last.taken_ns, time.time_ns()), last.intake_lag_s)
        if lag != screen.lag:
            screen.show_lag(lag)

    # global keys

    def action_stop(self) -> None:
        """The stop key: the robot's stop command now, from any screen."""
        if self.session is None:
            self.notify("STOP: no robot connected", severity="warning")
            return
        self.stops_sent += 1
        self.notify("STOP sent to the robot", severity="error", timeout=3)
        if self.session.trial_running and self.trial_screen is not None and self.trial_screen.phase == "recording":
            self.trial_screen.set_phase("stopping")
        self._send_stop("operator stop key")

    @work(thread=True, group="stop")
    def _send_stop(self, reason: str) -> None:
        self.session.stop(reason)

    def action_help(self) -> None:
        if not isinstance(self.screen, HelpScreen):
            self.push_screen("help")

    async def action_quit(self) -> None:
        """Quit; during a trial the robot is stopped and the outcome asked for first."""
        if self.session is not None and self.session.trial_running:
            self._quit_pending = True
            self.notify("stopping the trial: enter its outcome, then the app quits", severity="warning")
            self._send_stop("quit during trial")
            return
        if self.session is not None and getattr(self.session.phase, "value", None) == "ended":
            self._quit_pending = True
            self.notify("enter the trial's outcome, then the app quits", severity="warning")
            return
        self._close_and_exit()

    def _close_and_exit(self) -> None:
        if self.session is None:
            self.exit(0)
            return
        self.notify("closing the robot link…", timeout=5)
        self._close_in_background()

    @work(thread=True, exclusive=True, group="close")
    def _close_in_background(self) -> None:
        self._close_session()
        self.call_from_thread(self.exit, 0)

    def _close_session(self) -> None:
        session, self.session = self.session, None
        self.trial_screen = None
        if session is not None:
            session.close()

    def on_unmount(self) -> None:
        self._close_session()


def _default_factory(request: SessionRequest, store: Store, post: Callable[[Any], None]):
    from conductor.tui.services.session_adapter import open_session

    return open_session(request, store, post)


def open_run_log() -> logging.Handler:
    """Log to `<data dir>/logs/run.log` while the UI owns the terminal: the session's events, overrides included."""
    from conductor import log_setup
    from robot_config.paths import data_dir

    return log_setup.to_file(data_dir() / "logs" / "run.log")


def run_app(args: argparse.Namespace) -> int:
    """Run the operator UI for `i3sa run` (robot preselected, operator prefilled); returns the exit status."""
    open_run_log()
    store = Store.open()
    try:
        app = I3saApp(store=store, robot=getattr(args, "robot", None), operator=getattr(args, "operator", "") or "",
                      resume=getattr(args, "session", None))
        result = app.run()
    finally:
        store.close()
    return int(result or 0)
