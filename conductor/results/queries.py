"""The lab lead's queries over the store: session summaries, one session in detail, trials across sessions.

API for the CLI (`i3sa sessions/show/trials`) and the TUI: `list_sessions(store, ...)`, `show_session(store, id)`
and `find_trials(store, ...)` load the rows of `conductor.results.rows`; everything else here is pure over the
loaded rows and returns frozen dataclasses that `as_json()` turns into plain JSON-able dicts.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Collection, Iterable, Sequence
from dataclasses import dataclass, field, fields, is_dataclass
from datetime import datetime, timezone
from typing import Any, cast

from analysis.message_loss import LossReport
from analysis.outcomes import ABORTED, FALL, INTERRUPTED, STATED, SUCCESS
from analysis.ratios import same_ratio
from conductor.results.rows import LevelRow, SessionSummary, Table2Row, TrialRow, level_rows, table2_rows
from conductor.results.session_analysis import latest_run
from db.models import AnalysisRun, Event, Session, Trial
from db.store import Store
from i3sa_records.event_kinds import EventKind
from i3sa_records.events import readable_events

log = logging.getLogger("i3sa.queries")

OUTCOMES = STATED


@dataclass(frozen=True)
class TrialRecord:
    """What a trial's events say beyond its row: why the recording ended, the outcome's reason, notes typed."""

    end_reason: str = ""
    outcome_reason: str = ""
    notes: tuple[str, ...] = ()
    recovered: bool = False
    messages: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class AnalysisRunRow:
    """One analysis run of a session: its version, status and how many results it stored."""

    id: int
    version: str
    status: str
    message: str
    started_at: str | None
    finished_at: str | None
    results: int


@dataclass(frozen=True)
class SessionDetail:
    """Everything `i3sa show` prints: the summary, the per-level table, the trials, events and analysis runs."""

    summary: SessionSummary
    operator_notes: str
    controller: str
    protocol: dict[str, Any]
    levels: tuple[LevelRow, ...]
    trials: tuple[TrialRow, ...]
    events: int
    analysis_runs: tuple[AnalysisRunRow, ...]
    analysis_version: str | None = None
    table2: tuple[Table2Row, ...] = ()


def iso(value: datetime | None) -> str | None:
    """A datetime as ISO 8601 text in UTC (SQLite hands back naive UTC values), None kept."""
    if value is None:
        return None
    return (value if value.tzinfo is not None else value.replace(tzinfo=timezone.utc)).isoformat()


def parse_ratio(text: str) -> float:
    """`0.35`, `35` or `35%` -> 0.35; a clear error otherwise."""
    raw = text.strip().rstrip("%")
    try:
        value = float(raw)
    except ValueError:
        raise ValueError(f"--ratio {text!r}: expected a ratio such as 0.35 or a percent such as 35") from None
    if value > 1.0 or text.strip().endswith("%"):
        value /= 100.0
    if not 0.0 < value <= 1.0:
        raise ValueError(f"--ratio {text!r}: a step-length ratio lies in (0, 1] (or (0, 100] percent)")
    return value


def trial_records(events: Iterable[Event]) -> dict[int, TrialRecord]:
    """Per trial id, from the stored events (read by `i3sa_records.events`): the `trial_ended` and `outcome`
    reasons (the last of each), the `note` texts in order, and whether a crashed bag was recovered (`bag_recovered`)."""
    found: dict[int, dict[str, Any]] = {}
    for event in readable_events(events):
        if event.trial_id is None:
            continue
        rec = found.setdefault(event.trial_id, {"notes": []})
        if event.is_(EventKind.TRIAL_ENDED):
            rec["end_reason"] = event.text("reason")
        elif event.is_(EventKind.OUTCOME):
            rec["outcome_reason"] = event.text("reason")
        elif event.is_(EventKind.NOTE) and event.payload.get("text"):
            rec["notes"].append(event.text("text"))
        elif event.is_(EventKind.BAG_RECOVERED):
            rec["recovered"] = True
        elif event.is_(EventKind.RECORDING_CLOSED):
            rec["messages"] = message_account(cast(dict[str, Any], event.payload.get("topics") or {}))
    return {tid: TrialRecord(rec.get("end_reason", ""), rec.get("outcome_reason", ""), tuple(rec["notes"]),
                             rec.get("recovered", False), rec.get("messages", {})) for tid, rec in found.items()}


def message_account(topics: dict[str, Any]) -> dict[str, Any]:
    """A recording's message totals from its per-topic account (`analysis.message_loss`): recorded, expected,
    missing, and each topic that lost more than 0.1 % with its own counts."""
    report = LossReport(topics)
    return {"recorded": report.recorded, "expected": report.expected, "missing": report.missing,
            "lossy_topics": {name: {k: t[k] for k in ("recorded", "expected", "missing", "holes")}
                             for name, t in report.lossy().items()}}


def abort_reason(outcome: str | None, record: TrialRecord) -> str:
    """Why an aborted or interrupted trial ended: what ended the recording (link lost, a stop, a refused
    command), else the reason entered with the outcome; a crash for an interrupted trial whose bag was recovered."""
    if outcome == INTERRUPTED and not record.end_reason:
        return "conductor crashed; bag recovered" if record.recovered else record.outcome_reason or "interrupted"
    if outcome in (ABORTED, INTERRUPTED):
        return record.end_reason or record.outcome_reason
    return ""


def trial_row(trial: Trial, robot: str, record: TrialRecord = TrialRecord()) -> TrialRow:
    """The row of one trial; `record` (from `trial_records`) adds the reasons and notes kept in events."""
    notes = "; ".join(n for n in (trial.notes, *record.notes) if n)
    return TrialRow(
        id=trial.id, session_id=trial.session_id, robot=robot, level_index=trial.level_index, ratio=trial.ratio,
        step_length=trial.step_length, step_count=trial.step_count, step_time=trial.step_time,
        attempt=trial.attempt, trial_number=trial.trial_number, state=trial.state, outcome=trial.outcome,
        detected_outcome=trial.detected_outcome, invalid_reason=trial.invalid_reason, notes=notes,
        bag_path=trial.bag_path, started_at=iso(trial.started_at), ended_at=iso(trial.ended_at),
        abort_reason=abort_reason(trial.outcome, record), end_reason=record.end_reason,
        outcome_reason=record.outcome_reason, messages=record.messages,
    )


def session_summary(session: Session) -> SessionSummary:
    """The summary of a session loaded with its robot and trials."""
    trials = session.trials
    return SessionSummary(
        id=session.id, robot=session.robot.name, leg_length=session.robot.leg_length, operator=session.operator,
        state=session.state, started_at=iso(session.started_at), ended_at=iso(session.ended_at), trials=len(trials),
        successes=sum(t.outcome == SUCCESS for t in trials), falls=sum(t.outcome == FALL for t in trials),
        highest_ratio=session.highest_ratio, ended_ratio=session.ended_ratio, ended_attempt=session.ended_attempt,
    )


def run_row(run: AnalysisRun) -> AnalysisRunRow:
    """The row of one analysis run (loaded with its results)."""
    return AnalysisRunRow(
        id=run.id, version=run.version, status=run.status, message=run.message, started_at=iso(run.started_at),
        finished_at=iso(run.finished_at), results=len(run.results),
    )


def session_detail(session: Session, events: Sequence[Event], runs: Sequence[AnalysisRun]) -> SessionDetail:
    """The detail of a session loaded with its robot and trials, given its events and analysis runs."""
    records = trial_records(events)
    trials = tuple(trial_row(t, session.robot.name, records.get(t.id, TrialRecord())) for t in session.trials)
    try:
        protocol = json.loads(session.protocol or "{}")
    except json.JSONDecodeError:
        protocol = {"unreadable": session.protocol}
    controller = " ".join(p for p in (session.controller_name, session.controller_version) if p)
    latest = latest_run(runs)
    table2 = () if latest is None else table2_rows(latest.results)
    return SessionDetail(
        summary=session_summary(session), operator_notes=session.notes, controller=controller, protocol=protocol,
        levels=level_rows(trials), trials=trials, events=len(events), analysis_runs=tuple(run_row(r) for r in runs),
        analysis_version=None if latest is None else latest.version, table2=table2,
    )


def filter_trials(rows: Iterable[TrialRow], *, ratio: float | None = None, outcome: str | None = None) -> list[TrialRow]:
    """The rows at `ratio` (tolerant) and with `outcome` (`none` = no outcome yet); None means any."""
    if outcome is not None and outcome not in (*OUTCOMES, "none"):
        raise ValueError(f"--outcome {outcome!r}: expected one of {', '.join((*OUTCOMES, 'none'))}")
    out = []
    for row in rows:
        if ratio is not None and not same_ratio(row.ratio, ratio):
            continue
        if outcome is not None and (row.outcome or "none") != outcome:
            continue
        out.append(row)
    return out


def _undashed(text: str) -> str:
    return text.replace("-", "")


def resolve_session_id(ids: Iterable[str], text: str, with_trials: Collection[str] | None = None) -> str:
    """The one session id equal to `text` or starting with it, dashes ignored (`2026121606` finds
    `20261216-063338-64cf`); `latest` is the newest of `with_trials` when any, else the newest (ids sort by time)."""
    ids = list(ids)
    if text == "latest":
        if not ids:
            raise LookupError("no sessions in the database")
        candidates = [i for i in ids if with_trials is None or i in with_trials]
        return max(candidates or ids)
    if text in ids:
        return text
    matches = [i for i in ids if _undashed(i).startswith(_undashed(text))] if _undashed(text) else []
    if len(matches) == 1:
        return matches[0]
    if not matches:
        raise LookupError(f"no session {text!r} (see `i3sa sessions`)")
    raise LookupError(f"session {text!r} is ambiguous: {', '.join(sorted(matches))}")


def level_json(row: LevelRow) -> dict[str, Any]:
    """A level as the JSON output has it: its step and outcome counts (its trials are listed once, under `trials`)."""
    return {"ratio": row.ratio, "step_length": row.step_length, "step_count": row.step_count,
            "step_time": row.step_time, "successes": row.successes, "falls": row.falls, "uncounted": row.uncounted}


def as_json(value: Any) -> Any:
    """Dataclasses (nested, in tuples/lists) as plain dicts and lists, ready for `json.dumps`."""
    if isinstance(value, LevelRow):
        return level_json(value)
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: as_json(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, (list, tuple)):
        return [as_json(v) for v in value]
    if isinstance(value, dict):
        return {k: as_json(v) for k, v in value.items()}
    return value


def list_sessions(store: Store, *, robot: str | None = None, state: str | None = None) -> list[SessionSummary]:
    """Summaries of the stored sessions, newest first."""
    return [session_summary(s) for s in store.list_sessions(robot=robot, state=state)]


def find_session_id(store: Store, text: str) -> str:
    """The id of the session `text` names: an id, a unique prefix (dashes optional), or `latest` (the newest
    session with trials: one left empty by a quit never shadows it; logged at info level, `-v`)."""
    sessions = store.list_sessions()
    found = resolve_session_id((s.id for s in sessions), text, {s.id for s in sessions if s.trials})
    if text == "latest":
        skipped = [s.id for s in sessions if not s.trials and s.id > found]
        log.info("latest: session %s%s", found, f" (skipped empty {', '.join(skipped)})" if skipped else "")
    return found


def load_session(store: Store, text: str) -> Session:
    """The session whose id is `text`, a unique prefix of it, or `latest` (see `find_session_id`)."""
    session = store.get_session(text)
    if session is None:
        session = store.get_session(find_session_id(store, text))
    if session is None:
        raise LookupError(f"no session {text!r} (see `i3sa sessions`)")
    return session


def show_session(store: Store, text: str) -> SessionDetail:
    """The detail of the session `text` (id, unique prefix or `latest`)."""
    session = load_session(store, text)
    return session_detail(session, store.events(session.id), store.analysis_runs(session.id))


def find_trials(store: Store, *, robot: str | None = None, ratio: float | None = None,
                outcome: str | None = None) -> list[TrialRow]:
    """Trials across all sessions (oldest session first, then in creation order), filtered."""
    rows: list[TrialRow] = []
    for session in reversed(store.list_sessions(robot=robot)):
        records = trial_records(store.events(session.id)) if session.trials else {}
        rows.extend(trial_row(t, session.robot.name, records.get(t.id, TrialRecord())) for t in session.trials)
    return filter_trials(rows, ratio=ratio, outcome=outcome)

