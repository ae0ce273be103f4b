"""The read rows of the lab lead's results: a session in a line, a level of it, a trial, a level of Table II.

One type per concept for the command line (`i3sa sessions/show/trials`), the TUI (start screen, progress tables,
results browser, summary) and the reports: frozen dataclasses of plain values (times ISO 8601 UTC, lengths m,
times s, Table II in SI units). `conductor.results.queries` builds them from the store; the builders here are
pure over other rows.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from analysis.outcomes import FALL, INVALID, SUCCESS
from conductor.results.session_analysis import stored_levels

if TYPE_CHECKING:
    from db.models import AnalysisResult


@dataclass(frozen=True)
class TrialRow:
    """One trial as the lab lead sees it (times ISO 8601 UTC, lengths m, times s)."""

    id: int
    session_id: str
    robot: str
    level_index: int
    ratio: float
    step_length: float
    step_count: int
    step_time: float
    attempt: int
    trial_number: int
    state: str
    outcome: str | None
    detected_outcome: str | None
    invalid_reason: str
    notes: str
    bag_path: str
    started_at: str | None
    ended_at: str | None
    abort_reason: str = ""
    end_reason: str = ""
    outcome_reason: str = ""
    # recorded, expected, missing, lossy_topics (queries.message_account)
    messages: dict[str, Any] = field(default_factory=dict)

    @property
    def reason(self) -> str:
        """The reason a lab lead asks about: why it was aborted/interrupted, or why it was voided."""
        return self.invalid_reason if self.outcome == INVALID else self.abort_reason


@dataclass(frozen=True)
class LevelRow:
    """One level of a session (its index, ratio, step length m, step count, step time s) and its trials in order."""

    index: int
    ratio: float
    step_length: float
    step_count: int
    step_time: float
    trials: tuple[TrialRow, ...] = ()

    @property
    def successes(self) -> int:
        """Successful trials at this level."""
        return sum(t.outcome == SUCCESS for t in self.trials)

    @property
    def falls(self) -> int:
        """Falls at this level."""
        return sum(t.outcome == FALL for t in self.trials)

    @property
    def uncounted(self) -> int:
        """Trials at this level that are neither a success nor a fall (no outcome yet included)."""
        return len(self.trials) - self.successes - self.falls


@dataclass(frozen=True)
class SessionSummary:
    """One session in a line: robot, operator, state, trial counts and the I3SA score fields."""

    id: str
    robot: str
    leg_length: float
    operator: str
    state: str
    started_at: str | None
    ended_at: str | None
    trials: int
    successes: int
    falls: int
    highest_ratio: float | None
    ended_ratio: float | None
    ended_attempt: int | None


@dataclass(frozen=True)
class Table2Row:
    """One level of the latest analysis: Table II as measured (SI units: m, m/s, 1/s) over its gait cycles."""

    ratio: float
    step_length: float
    cycles: int
    mean: dict[str, float | None]
    sd: dict[str, float | None]


def level_rows(trials: Iterable[TrialRow]) -> tuple[LevelRow, ...]:
    """The levels the trials were run at, in ascending level index (Table I as run), each with its trials."""
    levels: dict[int, list[TrialRow]] = {}
    for row in trials:
        levels.setdefault(row.level_index, []).append(row)
    return tuple(LevelRow(index, rows[0].ratio, rows[0].step_length, rows[0].step_count, rows[0].step_time,
                          tuple(rows)) for index, rows in sorted(levels.items()))


def table2_rows(results: Iterable[AnalysisResult]) -> tuple[Table2Row, ...]:
    """Table II of one analysis run's stored result rows: per level the mean and SD of each figure."""
    return tuple(Table2Row(lv.ratio, lv.step_length, lv.cycles, {k: v[0] for k, v in lv.table2.items()},
                           {k: v[1] for k, v in lv.table2.items()}) for lv in stored_levels(results))
