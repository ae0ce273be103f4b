"""`write_report(store, session, out_dir)`: a session's figures and Tables I and II from its latest analysis."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from analysis.ratios import percent_text
from conductor.results.queries import load_session, session_detail
from conductor.results.reports.figures import write_figures
from conductor.results.reports.tables import table1_csv, table1_markdown, table2_csv, table2_markdown
from conductor.results.session_analysis import TrialAnalysis, latest_run, stored_levels, stored_trials
from i3sa_errors import I3saError

if TYPE_CHECKING:
    from db.models import Session
    from db.store import Store


class ReportError(RuntimeError, I3saError):
    """The report cannot be made (unknown session, no successful analysis)."""


@dataclass(frozen=True)
class Report:
    """What was written: the session, the analysis version used, the files, and the trials the analysis left
    out (`trial N (outcome at X %): why`)."""

    session_id: str
    analysis_version: str
    files: tuple[Path, ...]
    left_out: tuple[str, ...] = ()
    not_analysed: tuple[str, ...] = ()  # trials recorded after the analysis used: `trial N (outcome at X %)`


def left_out(trial: TrialAnalysis) -> str:
    """One refused trial as a report names it: `trial N (outcome at X %): why`."""
    return f"trial {trial.trial_id} ({trial.outcome} at {percent_text(trial.ratio)} %): {trial.refused}"


ANALYSABLE = ("success", "fall")


def not_analysed(session: Session, analysed_ids: set[int]) -> tuple[str, ...]:
    """The session's successful and fall trials the analysis does not cover (recorded after it was made)."""
    return tuple(f"trial {t.id} ({t.outcome} at {percent_text(t.ratio)} %)" for t in session.trials
                 if t.outcome in ANALYSABLE and t.id not in analysed_ids)


def write_report(store: Store, session_text: str, out_dir: Path,
                 progress: Callable[[int, int], None] | None = None) -> Report:
    """Write Table I/II (Markdown + CSV) and the figures (PNG + PDF) of a session into `out_dir`.

    `progress(done, total)` is called after each figure (they take most of the time). The trials the analysis
    refused are named under Table II and in `Report.left_out`.
    """
    try:
        session = load_session(store, session_text)
    except LookupError as exc:
        raise ReportError(str(exc.args[0])) from None
    runs = store.analysis_runs(session.id)
    run = latest_run(runs)
    if run is None:
        raise ReportError(f"session {session.id} has no successful analysis; run `i3sa analyze --session {session.id}`")
    detail = session_detail(session, (), runs)
    levels = stored_levels(run.results)
    trials = stored_trials(run.results)
    refused = tuple(left_out(t) for t in trials if t.refused)
    newer = not_analysed(session, {t.trial_id for t in trials})
    if newer:
        refused += tuple(f"{line}: recorded after analysis run {run.id}; run `i3sa analyze --session {session.id}`"
                         for line in newer)
    out_dir.mkdir(parents=True, exist_ok=True)
    texts = {
        "table1.md": table1_markdown(detail.levels, session.robot.leg_length),
        "table1.csv": table1_csv(detail.levels),
        "table2.md": table2_markdown(levels, refused),
        "table2.csv": table2_csv(levels),
    }
    files = []
    for name, text in texts.items():
        (out_dir / name).write_text(text, encoding="utf-8")
        files.append(out_dir / name)
    files += write_figures(levels, out_dir, progress)
    return Report(session.id, run.version, tuple(files), refused, newer)
