"""Analyses a stored session's recordings and keeps the results in the database, one run per analysis version.

`analyze_session(store, id)` runs the analyzer over the session's successful and fall trials, and its aborted
and interrupted ones for their per-cycle values (never pooled into a level), and stores per-trial and per-level
rows (`conductor.results.session_analysis`). A trial whose recording is missing or refused is stored as refused,
with why, and left out; the run fails (kept with its message) only when no trial could be analysed.
`start_background_analysis(id)` is what the runner/TUI call when a protocol concludes: it starts
`i3sa analyze --session ID` as a separate process (the analysis is CPU-bound; the TUI stays responsive).
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from analysis.outcomes import ABORTED, FALL, INTERRUPTED, SUCCESS
from conductor.results.result_keys import RUN_FAILED, RUN_OK
from conductor.results.session_analysis import SessionAnalysis, TrialAnalysis, result_rows
from db.models import AnalysisRun, Session
from db.store import Store
from i3sa_errors import I3saError, user_message
from robot_config.paths import data_dir

ANALYSED_OUTCOMES = (SUCCESS, FALL)  # the trials a level and an export are made of
INSPECTED_OUTCOMES = (ABORTED, INTERRUPTED)  # partial trials: their complete cycles, for inspection only
BACKGROUND_NICE = 10  # the background analysis yields the CPU to the conductor, the recorder and a simulator


class AnalysisError(RuntimeError, I3saError):
    """The session cannot be analysed (unknown session, nothing recorded, analysis unavailable)."""


@dataclass(frozen=True)
class TrialInput:
    """One recorded trial handed to the analyzer: where its bag is and what the protocol knew about it."""

    trial_id: int
    ratio: float
    step_length: float
    step_count: int
    step_time: float
    outcome: str
    bag_path: Path


Analyzer = Callable[[str, Sequence[TrialInput]], SessionAnalysis]


def analysis_version() -> str:
    """The analysis code's version (`analysis.__version__`), stamped on every stored run."""
    import analysis

    return analysis.__version__


def trial_inputs(session: Session, outcomes: Sequence[str] = ANALYSED_OUTCOMES) -> list[TrialInput]:
    """The session's trials with one of `outcomes` and a recording (default: the successful and fall trials)."""
    return [
        TrialInput(t.id, t.ratio, t.step_length, t.step_count, t.step_time, t.outcome, Path(t.bag_path))
        for t in session.trials if t.outcome is not None and t.outcome in outcomes and t.bag_path
    ]


def analysis_inputs(session: Session) -> list[TrialInput]:
    """The trials a session's analysis looks at: successes and falls, and partial trials for inspection."""
    return trial_inputs(session, ANALYSED_OUTCOMES + INSPECTED_OUTCOMES)


def robot_config_ref(session: Session) -> str:
    """The robot config the session ran with: its file if still there, else the robot's name."""
    path = session.robot.config_path
    return path if path and Path(path).is_file() else session.robot.name


def pipeline_analyzer(config: str, trials: Sequence[TrialInput]) -> SessionAnalysis:
    """The default analyzer: `analysis.pipeline` over the trials' bags (imported lazily: it loads Pinocchio)."""
    try:
        from conductor.results.pipeline_adapter import analyze_trials
    except ImportError as exc:
        raise AnalysisError(f"the analysis pipeline is not available ({exc})") from exc
    return analyze_trials(config, trials)


def analyze_session(store: Store, session_id: str, *, analyzer: Analyzer | None = None,
                    version: str | None = None) -> AnalysisRun:
    """Analyse one session and store the results as a new run of `version`; returns the finished run.

    Raises AnalysisError when there is nothing to analyse, or no trial could be; any analyzer error is stored as
    a failed run (its one-line message) and re-raised.
    """
    session = store.get_session(session_id)
    if session is None:
        raise AnalysisError(f"no session {session_id!r} (see `i3sa sessions`)")
    trials = analysis_inputs(session)
    if not any(t.outcome in ANALYSED_OUTCOMES for t in trials):
        raise AnalysisError(f"session {session_id} has no successful or fall trial with a recording to analyse")
    missing = [TrialAnalysis(t.trial_id, t.ratio, t.outcome, {}, refused=f"recording missing: {t.bag_path}")
               for t in trials if t.outcome in ANALYSED_OUTCOMES and not t.bag_path.exists()]
    trials = [t for t in trials if t.bag_path.exists()]
    run = store.create_analysis_run(session_id, version or analysis_version())
    try:
        result = (analyzer or pipeline_analyzer)(robot_config_ref(session), trials) if trials else None
        result = SessionAnalysis((*(result.trials if result else ()), *missing), result.levels if result else ())
        refused = result.refused
        if not any(t.outcome in ANALYSED_OUTCOMES and not t.refused for t in result.trials):
            raise AnalysisError(f"session {session_id}: no trial could be analysed: "
                                + "; ".join(f"trial {t.trial_id}: {t.refused}" for t in refused))
        store.add_results(run.id, result_rows(result))
    except Exception as exc:
        store.finish_analysis_run(run.id, RUN_FAILED, user_message(exc))
        raise
    message = f"{len(result.trials) - len(refused)} trials, {len(result.levels)} levels"
    if refused:
        message += f", {len(refused)} refused ({', '.join(f'trial {t.trial_id}' for t in refused)})"
    return store.finish_analysis_run(run.id, RUN_OK, message)


def analysis_log_path(session_id: str) -> Path:
    """Where the background analysis of a session writes its output."""
    return data_dir() / "sessions" / session_id / "analysis.log"


def start_background_analysis(session_id: str, *, env: dict[str, str] | None = None) -> subprocess.Popen[bytes]:
    """Start `i3sa analyze --session ID` in its own process (same database and data dir); returns the process.

    Call it when a protocol concludes (runner, TUI). It runs at a lower CPU priority; its output goes to
    `analysis_log_path(session_id)`; the outcome is visible as the session's analysis run (`i3sa show`).
    """
    log_path = analysis_log_path(session_id)
    log_path.parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "ab") as log:
        return subprocess.Popen(
            [sys.executable, "-m", "conductor.cli", "analyze", "--session", session_id, "--nice", str(BACKGROUND_NICE)],
            stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env or dict(os.environ),
            start_new_session=True,
        )
