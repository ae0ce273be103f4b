"""The trial screen: protocol progress, the next trial with its checklist, the live panel and topic health.

The screen only displays and forwards keys; the app drives the trial lifecycle (start, end, outcome, reset)
through the session adapter and tells the screen what to show.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Header, Static

from conductor.run.topic_health import TopicHealth
from conductor.tui.screens.requests import AddNote, StartTrial
from conductor.tui.services.literal import literal
from conductor.tui.services.records import LevelRow
from conductor.tui.widgets.checklist import Checklist
from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.live_panel import LivePanel
from conductor.tui.widgets.progress_table import ProgressLegend, ProgressTable
from conductor.tui.widgets.topic_health import TopicHealthTable


@dataclass(frozen=True)
class PhaseView:
    """How the screen shows one phase: the trial panel's title, what a wait is for (its seconds are counted
    beside it), and the word in the live panel."""

    title: str
    waiting_for: str = ""
    word: str = ""


PHASES = {
    "ready": PhaseView("Next trial", word="ready"),
    "starting": PhaseView("Starting trial", "the walk command", "starting"),
    "recording": PhaseView("Running", word="recording"),
    "stopping": PhaseView("Stopping", "the trial's end", "stopping"),
    "ended": PhaseView("Ended", word="ended"),
    "saving": PhaseView("Recording outcome", "closing the bag", "saving outcome"),
    "resetting": PhaseView("Lift reset", "robot's reset service", "lift reset"),
}
"""`ready` -> `starting` -> `recording` (-> `stopping`) -> `ended` -> `saving` -> (the reset dialog) ->
`resetting` -> `ready`."""
TICKING = ("ready", "resetting")
"""Phases in which the checklist takes ticks (during the lift reset: for the trial that follows it)."""


def phase_title(phase: str, waited_s: float = 0.0) -> str:
    """The trial panel's title: `Recording outcome… (closing the bag) 12 s` while waiting."""
    view = PHASES.get(phase, PhaseView(phase))
    if not view.waiting_for:
        return view.title
    return f"{view.title}… ({view.waiting_for}) {waited_s:.0f} s"


BUSY = {
    "starting": "the trial is starting",
    "recording": "a trial is running",
    "stopping": "the trial is stopping",
    "ended": "the trial ended: its outcome comes first",
    "saving": "the outcome is being recorded, then the lift reset is asked for",
    "resetting": "the lift reset is still being confirmed",
}
"""Why the start and checklist keys wait, by phase."""


def refusal(action: str, phase: str) -> str:
    """Why a key does nothing now (said on the screen, so that no key is lost without a sign)."""
    busy = BUSY.get(phase, f"the trial is {phase}")
    if action == "start_trial":
        then = "; the ticks are kept, press enter again once the panel reads Next trial" if phase in TICKING else ""
        return f"trial not started: {busy}{then}"
    return f"checklist not ticked: {busy}; tick it for the next trial once the lift reset is confirmed"


class TrialScreen(Screen):
    """One screen for the whole series of trials; `phase` says where the current trial is."""

    BINDINGS = [
        Binding("1", "check(1)", "Start line", show=False),
        Binding("2", "check(2)", "Lift slack", show=False),
        Binding("3", "check(3)", "Area clear", show=False),
        Binding("enter", "start_trial", "Start trial"),
        Binding("1,2,3", "refuse('check')", show=False),
        Binding("enter", "refuse('start_trial')", show=False),
        Binding("n", "note", "Note"),
    ]
    """A key whose action does not fit the phase falls through to `refuse`, which says why."""

    def __init__(self, *, robot_name: str, successes_needed: int = 3) -> None:
        super().__init__()
        self.robot_name = robot_name
        self.successes_needed = successes_needed
        self.phase = "ready"
        self._phase_since = time.monotonic()
        self._progress: tuple | None = None
        self.lag: str | None = None

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="trial-main"):
            with Vertical(id="trial-left"):
                with Vertical(id="progress-box", classes="box"):
                    yield ProgressTable(id="progress")
                    yield ProgressLegend()
                with Vertical(id="next-box", classes="box"):
                    yield Static(id="next-trial")
                    yield Checklist(id="checklist")
            with Vertical(id="trial-right"):
                with Vertical(id="live-box", classes="box"):
                    yield LivePanel(id="live")
                with Vertical(id="health-box", classes="box"):
                    yield TopicHealthTable(compact=True, id="trial-topics")
        yield KeyBar()

    def on_mount(self) -> None:
        self.query_one("#progress-box").border_title = literal(f"Protocol — {self.robot_name}")
        self.query_one("#live-box").border_title = "Live"
        self.query_one("#health-box").border_title = "Topics"
        if self._progress is not None:
            self.show_progress(*self._progress)
        self.set_phase(self.phase)
        if self.lag is not None:
            self.call_after_refresh(self._show_lag)
        self.set_interval(1.0, self._count_wait)

    def _composed(self) -> bool:
        """Whether the widgets are there (the app may report before the screen is composed, or after it left)."""
        return all(self.query(selector) for selector in ("#next-box", "#progress", "#next-trial", "#live"))

    # what the app tells the screen (kept and shown once composed)

    def show_progress(self, rows: Sequence[LevelRow], current: int | None, heading: str,
                      expected_steps: int) -> None:
        """The progress table, the next trial's heading, and a fresh live panel for it."""
        self._progress = (rows, current, heading, expected_steps)
        if not self._composed():
            return
        self.query_one("#progress", ProgressTable).set_rows(rows, current, self.successes_needed)
        self.query_one("#next-trial", Static).update(literal(heading))
        self.query_one("#live", LivePanel).reset(expected_steps, status="ready")

    def set_phase(self, phase: str) -> None:
        """One of `PHASES`; the checklist is cleared when a trial ends (it is the next trial's), and takes ticks
        while the trial is ready or the lift reset is being confirmed."""
        if phase != self.phase:
            self._phase_since = time.monotonic()
        self.phase = phase
        if not self._composed():
            return
        self.query_one("#next-box").border_title = phase_title(phase)
        self.query_one("#live", LivePanel).set_status(PHASES.get(phase, PhaseView(phase, word=phase)).word)
        checklist = self.query_one("#checklist", Checklist)
        checklist.disabled = phase not in TICKING
        if phase == "ended":
            checklist.clear()
        self.refresh_bindings()

    def _count_wait(self) -> None:
        """Once a second: the seconds a waiting phase has waited, in its title."""
        if self._composed() and PHASES.get(self.phase, PhaseView("")).waiting_for:
            self.query_one("#next-box").border_title = phase_title(self.phase, time.monotonic() - self._phase_since)

    def show_lag(self, text: str | None) -> None:
        """Say in the header how far the screen is behind the robot (None: within a second)."""
        if text == self.lag:
            return
        self.lag = text
        if self.is_mounted:
            self._show_lag()

    def _show_lag(self) -> None:
        self.sub_title = self.lag or self.app.sub_title
        for header in self.query(Header):
            header.set_class(self.lag is not None, "-lagging")

    def update_health(self, health: Sequence[TopicHealth]) -> None:
        """Show a topic health snapshot in the compact table."""
        for table in self.query("#trial-topics").results(TopicHealthTable):
            table.update_health(health)

    @property
    def live(self) -> LivePanel:
        """The live panel the app feeds with readings."""
        return self.query_one("#live", LivePanel)

    def live_panel(self) -> LivePanel | None:
        """The live panel, None while the screen is not composed (being switched to, or torn down)."""
        found = self.query("#live").results(LivePanel)
        return next(found, None)

    # keys

    def check_action(self, action: str, parameters: tuple) -> bool | None:
        """Start while a trial is ready, ticks then and during the lift reset; otherwise their keys fall through
        to `refuse`."""
        if action == "start_trial":
            return self.phase == "ready"
        if action == "check":
            return self.phase in TICKING
        if action == "refuse":
            return not self._allowed(parameters[0])
        return True

    def _allowed(self, action: str) -> bool:
        return self.phase == "ready" if action == "start_trial" else self.phase in TICKING

    def action_refuse(self, action: str) -> None:
        self.notify(refusal(action, self.phase), severity="warning", timeout=6)

    def action_check(self, number: int) -> None:
        self.query_one("#checklist", Checklist).toggle(number)

    def action_start_trial(self) -> None:
        if not self.query_one("#checklist", Checklist).complete:
            self.notify("tick the checklist first: 1 start line, 2 lift slack, 3 area clear", severity="warning")
            return
        self.post_message(StartTrial())

    def action_note(self) -> None:
        self.post_message(AddNote())
