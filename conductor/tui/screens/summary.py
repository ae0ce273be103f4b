"""The summary screen: the score, trials per level, the analysis (run in a background worker with a progress
bar), Table II as mean ± SD with units, and the ranking with the values it ranked by, where those exist."""

from __future__ import annotations

from collections.abc import Sequence

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.content import Content
from textual.screen import Screen
from textual.widgets import Header, ProgressBar, Static
from textual.worker import get_current_worker

from conductor.tui.screens.requests import NewSession, OpenResults
from conductor.tui.services.analysis_job import (
    AnalysisOutcome,
    RankingView,
    Table2Row,
    ranking_view,
    run_analysis,
    table2_rows,
)
from conductor.tui.services.literal import literal
from conductor.tui.services.records import LevelRow
from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.progress_table import ProgressLegend, ProgressTable
from conductor.tui.widgets.ranking_table import RankingTable
from conductor.tui.widgets.table2_grid import Table2Grid
from db.store import Store


class SummaryScreen(Screen):
    """End of the protocol; `a` analyses the session's recordings."""

    BINDINGS = [
        Binding("a", "analyse", "Analyse"),
        Binding("f2", "results", "Results"),
        Binding("ctrl+n", "new_session", "New session"),
    ]

    def __init__(self, *, session_id: str, robot_name: str, score: str, rows: Sequence[LevelRow],
                 successes_needed: int = 3, analysing: bool = False, store: Store) -> None:
        super().__init__()
        self._store = store
        self.analysing = analysing
        self.session_id = session_id
        self.robot_name = robot_name
        self.score = score
        self.rows = list(rows)
        self.successes_needed = successes_needed
        self.outcome: AnalysisOutcome | None = None

    @property
    def store(self) -> Store:
        """The store the app passed in."""
        return self._store

    def compose(self) -> ComposeResult:
        yield Header()
        yield Static(id="score")
        with Horizontal(id="summary-main"):
            with Vertical(id="levels-box", classes="box"):
                yield ProgressTable(marks=False, id="summary-levels")
                yield ProgressLegend(short=True)
            with Vertical(id="analysis-box", classes="box"):
                yield ProgressBar(total=1, show_eta=False, id="analysis-progress")
                yield Static("press a to analyse the recordings", id="analysis-status")
                yield RankingTable(id="ranking")
        with Vertical(id="table2-box", classes="box"):
            yield Table2Grid(id="table2")
        yield KeyBar()

    def on_mount(self) -> None:
        self.query_one("#score", Static).update(Content.assemble(
            literal(self.robot_name, "bold"), literal(f"  session {self.session_id}\n"), literal("Score:", "bold"),
            literal(f" {self.score}")))
        self.query_one("#levels-box").border_title = "Trials per level"
        self.query_one("#analysis-box").border_title = "Analysis and ranking"
        self.query_one("#analysis-box").border_subtitle = "ranking: not available yet"
        self.query_one("#table2-box").border_title = "Table II: mean ± SD over gait cycles"
        self.query_one("#summary-levels", ProgressTable).set_rows(self.rows, None, self.successes_needed)
        self.query_one("#table2", Table2Grid).show(())
        self.query_one("#table2-box").border_subtitle = "not analysed yet: press a"
        if self.analysing:
            self.query_one("#analysis-status", Static).update("analysing the last trials in the background…")
            self.query_one("#analysis-progress", ProgressBar).update(total=None)
        self.load_stored()

    @work(thread=True, exclusive=True, group="summary-stored")
    def load_stored(self) -> None:
        """Table II and ranking of an earlier analysis of this session, if any."""
        rows = table2_rows(self.store, self.session_id)
        ranked = ranking_view(self.store)
        self.app.call_from_thread(self._show_stored, rows, ranked)

    def _show_stored(self, rows: Sequence[Table2Row], ranked: RankingView) -> None:
        if rows:
            self.show_table2(rows)
            if not self.analysing:
                self.query_one("#analysis-status", Static).update("stored analysis shown; a analyses again")
        self.show_ranking(ranked)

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

        outcome = run_analysis(self.store, self.session_id, self.robot_name, progress,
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
        self.query_one("#analysis-status", Static).update(literal(outcome.message))
        if outcome.ranked is not None:
            self.show_ranking(outcome.ranked)
        if outcome.table2:
            self.show_table2(outcome.table2)

    def background_done(self, outcome: AnalysisOutcome) -> None:
        """The background analysis that ran at the conclusion has finished: show what it stored."""
        self.analysing = False
        self.show_analysis(outcome)

    def show_ranking(self, view: RankingView) -> None:
        """Every ranked robot with its score, successes at the end level and d_BC/leg at the common level."""
        self.query_one("#ranking", RankingTable).show(view, self.robot_name)
        box = self.query_one("#analysis-box")
        if not view.lines:
            box.border_subtitle = "ranking: not available yet"
        else:
            common = f"d_BC/leg at {view.common_percent} %" if view.common_percent is not None else "no common level"
            box.border_subtitle = f"{len(view.lines)} robot(s) ranked; {common}"

    def show_table2(self, rows: Sequence[Table2Row]) -> None:
        """Fill the Table II grid (distances cm, speeds cm/s, momenta 1/s; mean ± SD)."""
        self.query_one("#table2", Table2Grid).show(rows)
        self.query_one("#table2-box").border_subtitle = f"{len(rows)} level(s); tab, ← → to scroll"

    def action_results(self) -> None:
        self.post_message(OpenResults())

    def action_new_session(self) -> None:
        self.post_message(NewSession())
