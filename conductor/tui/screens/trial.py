"""The trial screen: protocol progress, the next trial with its checklist, the live panel and topic health.

The screen only displays and forwards keys; the app drives the trial lifecycle (start, end, outcome, reset)
through the session adapter and tells the screen what to show.
"""

from __future__ import annotations

from collections.abc import Sequence

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Header, Static

from conductor.run.topic_health import TopicHealth
from conductor.tui.screens.requests import AddNote, StartTrial
from conductor.tui.services.records import LevelRow
from conductor.tui.widgets.checklist import Checklist
from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.live_panel import LivePanel
from conductor.tui.widgets.progress_table import ProgressLegend, ProgressTable
from conductor.tui.widgets.topic_health import TopicHealthTable

PHASE_TITLES = {"ready": "Next trial", "starting": "Starting trial", "recording": "Running", "ended": "Ended"}
"""The title of the trial panel in each phase."""


class TrialScreen(Screen):
    """One screen for the whole series of trials; `phase` says where the current trial is."""

    BINDINGS = [
        Binding("1", "check(1)", "Start line", show=False),
        Binding("2", "check(2)", "Lift slack", show=False),
        Binding("3", "check(3)", "Area clear", show=False),
        Binding("enter", "start_trial", "Start trial"),
        Binding("n", "note", "Note"),
    ]

    def __init__(self, *, robot_name: str, successes_needed: int = 3) -> None:
        super().__init__()
        self.robot_name = robot_name
        self.successes_needed = successes_needed
        self.phase = "ready"
        self._progress: tuple | None = None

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
        self.query_one("#progress-box").border_title = f"Protocol — {self.robot_name}"
        self.query_one("#live-box").border_title = "Live"
        self.query_one("#health-box").border_title = "Topics"
        if self._progress is not None:
            self.show_progress(*self._progress)
        self.set_phase(self.phase)

    def _composed(self) -> bool:
        """Whether the widgets are there (the app may report before the screen is composed, or after it left)."""
        return bool(self.query("#next-box"))

    # what the app tells the screen (kept and shown once composed)

    def show_progress(self, rows: Sequence[LevelRow], current: int | None, heading: str,
                      expected_steps: int) -> None:
        """The progress table, the next trial's heading, and a fresh live panel for it."""
        self._progress = (rows, current, heading, expected_steps)
        if not self._composed():
            return
        self.query_one("#progress", ProgressTable).set_rows(rows, current, self.successes_needed)
        self.query_one("#next-trial", Static).update(heading)
        self.query_one("#live", LivePanel).reset(expected_steps, status="ready")

    def set_phase(self, phase: str) -> None:
        """`ready` -> `starting` -> `recording` -> `ended`; the checklist is cleared for every new trial."""
        self.phase = phase
        if not self._composed():
            return
        self.query_one("#next-box").border_title = PHASE_TITLES.get(phase, phase)
        self.query_one("#live", LivePanel).set_status(phase)
        checklist = self.query_one("#checklist", Checklist)
        checklist.disabled = phase != "ready"
        if phase == "ready":
            checklist.clear()
        self.refresh_bindings()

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
        """Start and checklist keys only while a trial is ready (hidden otherwise)."""
        if action in ("start_trial", "check"):
            return self.phase == "ready"
        return True

    def action_check(self, number: int) -> None:
        self.query_one("#checklist", Checklist).toggle(number)

    def action_start_trial(self) -> None:
        if not self.query_one("#checklist", Checklist).complete:
            self.notify("tick the checklist first: 1 start line, 2 lift slack, 3 area clear", severity="warning")
            return
        self.post_message(StartTrial())

    def action_note(self) -> None:
        self.post_message(AddNote())
