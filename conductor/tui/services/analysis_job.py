"""The summary screen's analysis job: run `i3sa analyze --session ID` in its own process (CPU-bound work must
not starve the UI), wait for it from a worker thread, then read the Table II figures and the ranking place
from the store. Shows what exists: without results it says so instead of inventing figures.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from analysis.ratios import percent
from conductor.results.result_keys import RUN_FAILED
from conductor.results.rows import Table2Row
from db.store import Store

POLL_S = 0.2

Progress = Callable[[float], None]
"""Told the elapsed seconds while the analysis process runs."""


@dataclass(frozen=True)
class RankLine:
    """One robot of the ranking with the values it was ranked by."""

    rank: int
    robot: str
    highest_percent: int | float | None
    ended_percent: int | float | None
    successes_at_end: int
    d_bc_per_leg: float | None


@dataclass(frozen=True)
class RankingView:
    """The whole ranking as the summary shows it: the common level of the margins, the robots in order."""

    common_percent: int | float | None
    lines: tuple[RankLine, ...] = ()


@dataclass(frozen=True)
class AnalysisOutcome:
    """What the analysis job produced."""

    ok: bool
    message: str
    table2: tuple[Table2Row, ...] = ()
    ranking: str = ""
    ranked: RankingView | None = None


def table2_rows(store: Store, session_id: str) -> tuple[Table2Row, ...]:
    """Table II of the session's latest successful analysis run, from its stored level results."""
    from conductor.results import rows
    from conductor.results.session_analysis import latest_run

    run = latest_run(store.analysis_runs(session_id))
    return () if run is None else rows.table2_rows(run.results)


def ranking_view(store: Store) -> RankingView:
    """Every ranked robot with its score, successes at the end level and d_BC/leg at the common level."""
    from conductor.results.ranking import rank_store

    ranking = rank_store(store)
    return RankingView(percent(ranking.common_ratio), tuple(
        RankLine(e.rank, e.robot, percent(e.highest_ratio), percent(e.ended_ratio), e.successes_at_end,
                 e.margins.get("min_d_bc_per_leg")) for e in ranking.robots))


def ranking_place(store: Store, robot: str) -> str:
    """`1 of 2 robots (ranked over concluded sessions)`, or '' when the robot is not ranked yet."""
    from conductor.results.ranking import rank_store

    ranking = rank_store(store)
    for entry in ranking.robots:
        if entry.robot == robot:
            return f"{entry.rank} of {len(ranking.robots)} robots"
    return ""


def last_run_message(store: Store, session_id: str) -> str:
    """What the newest stored analysis run of the session says."""
    runs = store.analysis_runs(session_id)
    if not runs:
        return "analysis not available: no analysis run was stored"
    run = runs[-1]
    return f"analysis {run.status}: {run.message}" if run.status == RUN_FAILED else f"analysis {run.status}"


def run_analysis(store: Store, session_id: str, robot: str, progress: Progress,
                 is_cancelled: Callable[[], bool] = lambda: False, start: Callable | None = None) -> AnalysisOutcome:
    """Analyse the session in a child process and collect what it stored (blocking: call from a worker);
    `start(session_id)` starts the process (default `conductor.results.analysis_service.start_background_analysis`)."""
    try:
        from conductor.results.analysis_service import analysis_log_path, start_background_analysis
    except ImportError as exc:
        return AnalysisOutcome(False, f"analysis not available ({exc})")
    started = time.monotonic()
    process = (start or start_background_analysis)(session_id)
    while process.poll() is None:
        if is_cancelled():
            process.terminate()
            return AnalysisOutcome(False, "analysis cancelled")
        progress(time.monotonic() - started)
        time.sleep(POLL_S)
    table = table2_rows(store, session_id)
    place = ranking_place(store, robot)
    ranked = ranking_view(store)
    if process.returncode not in (0, 1):  # 1: analysed, with trials refused (`i3sa analyze --session`)
        tail = _log_tail(analysis_log_path(session_id))
        return AnalysisOutcome(False, f"analysis not available: {tail or last_run_message(store, session_id)}",
                               table, place, ranked)
    done = f"analysis done: {len(table)} level(s) in {time.monotonic() - started:.1f} s"
    return AnalysisOutcome(True, "; ".join([done, *refused_trials(store, session_id)]), table, place, ranked)


def refused_trials(store: Store, session_id: str) -> list[str]:
    """`trial N refused: why` for each trial the latest successful analysis run left out."""
    from conductor.results.session_analysis import latest_run, stored_trials

    run = latest_run(store.analysis_runs(session_id))
    return [] if run is None else [f"trial {t.trial_id} refused: {t.refused}" for t in stored_trials(run.results)
                                   if t.refused]


def _log_tail(path) -> str:
    try:
        lines = [ln.strip() for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return lines[-1][:120] if lines else ""
