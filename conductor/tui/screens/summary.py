"""The summary screen: the score, trials per level, the analysis (run in a background worker with a progress
bar), its Table II figures and the robot's place in the ranking where those exist."""

from __future__ import annotations

from collections.abc import Sequence

from textual import work
from textual.worker import get_current_worker
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import DataTable, Header, ProgressBar, Static

from analysis.names import TABLE2_KEYS, TABLE2_LABELS
from conductor.tui.services.analysis_job import (AnalysisOutcome, Table2Row, ranking_place, run_analysis,
                                                  table2_rows)
from conductor.tui.services.records import LevelRow
from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.progress_table import ProgressLegend, ProgressTable


class SummaryScreen(Screen):
    """End of the protocol; `a` analyses the session's recordings."""

    BINDINGS = [
        Binding("a", "analyse", "Analyse"),
        Binding("f2", "results", "Results"),
        Binding("ctrl+n", "new_session", "New session"),
    ]

    def __init__(self, *, session_id: str, robot_name: str, score: str, rows: Sequence[LevelRow],
                 successes_needed: int = 3) -> None:
        super().__init__()
        self.session_id = session_id
        self.robot_name = robot_name
        self.score = score
        self.rows = list(rows)
        self.successes_needed = successes_needed
        self.outcome: AnalysisOutcome | None = None

    def compose(self) -> ComposeResult:
        yield Header()
        yield Static(id="score")
        with Horizontal(id="summary-main"):
            with Vertical(id="levels-box", classes="box"):
                yield ProgressTable(id="summary-levels")
                yield ProgressLegend()
            with Vertical(id="analysis-box", classes="box"):
                yield ProgressBar(total=1, show_eta=False, id="analysis-progress")
                yield Static("press a to analyse the recordings", id="analysis-status")
                yield Static("ranking: not available yet", id="ranking")
        with Vertical(id="table2-box", classes="box"):
            yield DataTable(id="table2", cursor_type="none")
        yield KeyBar()

    def on_mount(self) -> None:
        self.query_one("#score", Static).update(
            f"[b]{self.robot_name}[/b]  session {self.session_id}\n[b]Score:[/b] {self.score}")
        self.query_one("#levels-box").border_title = "Trials per level"
        self.query_one("#analysis-box").border_title = "Analysis"
        self.query_one("#table2-box").border_title = "Table II (cm, cm/s, 1/s)"
        self.query_one("#summary-levels", ProgressTable).set_rows(self.rows, None, self.successes_needed)
        table = self.query_one("#table2", DataTable)
        table.add_columns("% leg", "cycles", *(TABLE2_LABELS[key] for key in TABLE2_KEYS))
        self.query_one("#table2-box").border_subtitle = "not analysed yet: press a"
        self.load_stored()

    @work(thread=True, exclusive=True, group="summary-stored")
    def load_stored(self) -> None:
        """Table II and ranking of an earlier analysis of this session, if any."""
        rows = table2_rows(self.app.store, self.session_id)
        place = ranking_place(self.app.store, self.robot_name)
        self.app.call_from_thread(self._show_stored, rows, place)

    def _show_stored(self, rows: Sequence[Table2Row], place: str) -> None:
        if rows:
            self.show_table2(rows)
        if place:
            self.query_one("#ranking", Static).update(f"ranking: {place}")

    def action_analyse(self) -> None:
        self.query_one("#analysis-status", Static).update("analysing…")
        self.query_one("#analysis-progress", ProgressBar).update(total=None)
        self.analyse()

    @work(thread=True, exclusive=True, group="analysis")
    def analyse(self) -> AnalysisOutcome:
        """The analysis of this session, in a thread worker; progress goes to the bar."""
        worker = get_current_worker()

        def progress(elapsed: float) -> None:
            """Show the elapsed time of the analysis process (thread-safe)."""
            self.app.call_from_thread(self._progress, elapsed)

        outcome = run_analysis(self.app.store, self.session_id, self.robot_name, progress,
                               lambda: worker.is_cancelled)
        self.app.call_from_thread(self.show_analysis, outcome)
        return outcome

    def _progress(self, elapsed: float) -> None:
        self.query_one("#analysis-status", Static).update(f"analysing… {elapsed:.0f} s")

    def show_analysis(self, outcome: AnalysisOutcome) -> None:
        """Show what the analysis produced (or why there is nothing)."""
        self.outcome = outcome
        bar = self.query_one("#analysis-progress", ProgressBar)
        bar.update(total=1, progress=1)
        self.query_one("#analysis-status", Static).update(outcome.message)
        self.query_one("#ranking", Static).update(f"ranking: {outcome.ranking or 'not available yet'}")
        if outcome.table2:
            self.show_table2(outcome.table2)

    def show_table2(self, rows: Sequence[Table2Row]) -> None:
        """Fill the Table II grid (distances cm, speeds cm/s, momenta 1/s)."""
        table = self.query_one("#table2", DataTable)
        table.clear()
        self.query_one("#table2-box").border_subtitle = f"{len(rows)} level(s)"
        for r in rows:
            cycles = "–" if r.cycles is None else str(r.cycles)
            table.add_row(f"{r.percent}", cycles, *[("–" if v is None else f"{v:.{2 if i < 4 else 4}f}")
                                                    for i, v in enumerate(r.values)])

    def action_results(self) -> None:
        self.app.open_results()

    def action_new_session(self) -> None:
        self.app.new_session()
