"""The results browser: past sessions (robot, date, operator, score); enter drills into a session's levels
and trials, and into one trial's facts and timed events; escape goes back up. Uses the lab-lead queries."""

from __future__ import annotations

from rich.console import Group
from rich.table import Table
from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.screen import Screen
from textual.widgets import DataTable, Header, Static

from analysis.ratios import percent_text
from conductor.results import queries
from conductor.tui.services.analysis_job import ranking_place
from conductor.tui.services.literal import cell, literal
from conductor.tui.services.records import OUTCOME_MARKS
from conductor.tui.services.trial_detail import TrialDetail, trial_detail
from conductor.tui.widgets.key_bar import KeyBar
from db.store import Store


def detail_renderable(detail: TrialDetail) -> Group:
    """The trial's facts as a two-column table, then its events as `+t s  what  details` lines."""
    facts = Table.grid(padding=(0, 1))
    facts.add_column(style="bold", no_wrap=True)
    facts.add_column()
    for label, value in detail.facts:
        facts.add_row(cell(label), cell(value))
    events = Table.grid(padding=(0, 1))
    events.add_column(justify="right", no_wrap=True, style="dim")
    events.add_column(style="bold", no_wrap=True)
    events.add_column()
    for e in detail.events:
        events.add_row("" if e.offset_s is None else f"{e.offset_s:+.2f} s", cell(e.kind), cell(e.text))
    if not detail.events:
        events.add_row("", "no events", "")
    return Group(cell(detail.title, style="bold underline"), facts, Text("events", style="bold underline"), events)


def score_cell(s: queries.SessionSummary) -> str:
    """`35 % end 40/3` (highest ratio completed; ratio and attempt where it ended) from the stored score."""
    best = f"{percent_text(s.highest_ratio)} %" if s.highest_ratio is not None else "–"
    end = f" end {percent_text(s.ended_ratio)}/{s.ended_attempt}" if s.ended_ratio is not None else ""
    return best + end


class ResultsScreen(Screen):
    """Sessions -> trials -> one trial's detail, in three stacked panes."""

    BINDINGS = [
        Binding("escape", "up", "Back"),
        Binding("f5", "reload", "Reload"),
    ]

    def __init__(self, *, store: Store) -> None:
        super().__init__()
        self._store = store
        self.summaries: list[queries.SessionSummary] = []
        self.detail: queries.SessionDetail | None = None
        self.shown_trial: TrialDetail | None = None

    @property
    def store(self) -> Store:
        """The store the app passed in."""
        return self._store

    def compose(self) -> ComposeResult:
        yield Header()
        with Vertical(id="sessions-box", classes="box"):
            yield DataTable(id="sessions", cursor_type="row")
        with Horizontal(id="results-bottom"):
            with Vertical(id="trials-box", classes="box"):
                yield DataTable(id="trials", cursor_type="row")
            with VerticalScroll(id="detail-box", classes="box"):
                yield Static("enter on a trial shows its facts and events", id="trial-detail")
        yield KeyBar()

    def on_mount(self) -> None:
        self.query_one("#sessions-box").border_title = "Sessions"
        self.query_one("#trials-box").border_title = "Levels and trials"
        self.query_one("#detail-box").border_title = "Trial"
        self.query_one("#sessions", DataTable).add_columns("date", "robot", "operator", "state", "trials", "score")
        self.query_one("#trials", DataTable).add_columns("%", "#", "att", "outcome")
        self.action_reload()
        self.query_one("#sessions", DataTable).focus()

    @work(thread=True, exclusive=True, group="results")
    def action_reload(self) -> None:
        rows = queries.list_sessions(self.store)
        self.app.call_from_thread(self._show_sessions, rows)

    def _show_sessions(self, rows: list[queries.SessionSummary]) -> None:
        self.summaries = rows
        table = self.query_one("#sessions", DataTable)
        table.clear()
        for s in rows:
            date = (s.started_at or "")[5:16].replace("T", " ")
            table.add_row(cell(date), cell(s.robot), cell(s.operator), cell(s.state), str(s.trials), score_cell(s),
                          key=s.id)
        self.query_one("#sessions-box").border_subtitle = f"{len(rows)} session(s)"

    @on(DataTable.RowSelected, "#sessions")
    def _open_session(self, event: DataTable.RowSelected) -> None:
        self.load_session(str(event.row_key.value))

    @work(thread=True, exclusive=True, group="results")
    def load_session(self, session_id: str) -> None:
        """Read one session's detail and the robot's ranking place off the UI thread."""
        detail = queries.show_session(self.store, session_id)
        place = ranking_place(self.store, detail.summary.robot)
        self.app.call_from_thread(self._show_session, detail, place)

    def _show_session(self, detail: queries.SessionDetail, place: str) -> None:
        self.detail = detail
        table = self.query_one("#trials", DataTable)
        table.clear()
        for t in detail.trials:
            table.add_row(f"{percent_text(t.ratio)}", str(t.trial_number), str(t.attempt),
                          cell(f"{OUTCOME_MARKS.get(t.outcome, '?')} {t.outcome or t.state}"), key=str(t.id))
        levels = " ".join(f"{percent_text(lv.ratio)}%:{lv.successes}✓{lv.falls}✗" for lv in detail.levels)
        self.query_one("#trials-box").border_subtitle = levels or "no trials"
        self.query_one("#trial-detail", Static).update(literal(
            f"session {detail.summary.id}  controller {detail.controller or '–'}\n"
            f"notes: {detail.operator_notes or '–'}\n{len(detail.analysis_runs)} analysis run(s); "
            f"ranking: {place or 'not ranked yet'}"))
        table.focus()

    @on(DataTable.RowSelected, "#trials")
    def _open_trial(self, event: DataTable.RowSelected) -> None:
        self.load_trial(int(event.row_key.value))

    @work(thread=True, exclusive=True, group="results")
    def load_trial(self, trial_id: int) -> None:
        """Read one trial's notes and events off the UI thread."""
        if self.detail is None:
            return
        trial = next(t for t in self.detail.trials if t.id == trial_id)
        detail = trial_detail(self.store, self.detail.summary.id, trial)
        self.app.call_from_thread(self._show_trial, detail)

    def _show_trial(self, detail: TrialDetail) -> None:
        self.shown_trial = detail
        self.query_one("#trial-detail", Static).update(detail_renderable(detail))
        self.query_one("#detail-box").focus()

    def action_up(self) -> None:
        focused = self.focused
        if focused is not None and focused.id == "detail-box":
            self.query_one("#trials", DataTable).focus()
        elif focused is not None and focused.id == "trials":
            self.query_one("#sessions", DataTable).focus()
        else:
            self.app.pop_screen()
