"""Ranking robots across all their sessions: the I3SA score first, then leg-length-normalised stability margins.

Rule (README "Ranking"): per robot, its best session decides the score: (1) the highest ratio completed, higher
first; (2) the successes at the level where that session ended, more first. Ties are broken by (3) the margins
min d_BC, then min d_BF, then min d_BP, each divided by the robot's leg length, at the *common level*: the
highest ratio at which every ranked robot has stored level results; larger is better, a missing margin last.
Margins pool all the robot's sessions at that level (latest successful analysis per session, cycle-weighted).

Pure: `rank(robots)` over `RobotRecord`s; `load_records(store)` builds them from the store (used by `i3sa rank`
and the TUI summary/results browser).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from analysis.outcomes import SUCCESS
from analysis.ratios import same_ratio
from conductor.results.result_keys import MARGIN_KEYS
from conductor.results.session_analysis import latest_run, level_results, stored_data
from db.models import AnalysisRun, Session

if TYPE_CHECKING:
    from db.store import Store


@dataclass(frozen=True)
class LevelMargin:
    """One session's level statistic: the mean over `n` gait cycles (m)."""

    ratio: float
    key: str
    value: float
    n: int


@dataclass(frozen=True)
class SessionRecord:
    """What ranking needs of one session: its score and its stored level margins."""

    session_id: str
    highest_ratio: float | None
    ended_ratio: float | None
    successes_at_end: int
    margins: tuple[LevelMargin, ...] = ()
    analysis_version: str | None = None


@dataclass(frozen=True)
class RobotRecord:
    """A robot (by name) with its leg length (m) and all its sessions."""

    name: str
    leg_length: float
    sessions: tuple[SessionRecord, ...]


@dataclass(frozen=True)
class RankedRobot:
    """One line of the ranking: place, score, normalised margins at the common level (None when missing)."""

    rank: int
    robot: str
    leg_length: float
    sessions: int
    best_session: str | None
    highest_ratio: float | None
    ended_ratio: float | None
    successes_at_end: int
    margins: dict[str, float | None] = field(default_factory=dict)
    cycles: int = 0


@dataclass(frozen=True)
class Ranking:
    """The whole ranking: the common level the margins are taken at, and the robots in order."""

    common_ratio: float | None
    robots: tuple[RankedRobot, ...]


def session_score_key(s: SessionRecord) -> tuple[float, int]:
    """Higher is better: (highest ratio completed, 0 when none; successes at the level where it ended)."""
    return (s.highest_ratio if s.highest_ratio is not None else 0.0, s.successes_at_end)


def best_session(robot: RobotRecord) -> SessionRecord | None:
    """The robot's best-scoring session (the earliest listed wins a tie)."""
    best = None
    for s in robot.sessions:
        if best is None or session_score_key(s) > session_score_key(best):
            best = s
    return best


def level_ratios(robot: RobotRecord) -> list[float]:
    """The ratios at which any of the robot's sessions has stored level margins."""
    out: list[float] = []
    for s in robot.sessions:
        for m in s.margins:
            if not any(same_ratio(m.ratio, r) for r in out):
                out.append(m.ratio)
    return out


def common_ratio(robots: Sequence[RobotRecord]) -> float | None:
    """The highest ratio at which every robot has level results, or None when there is no such level."""
    if not robots:
        return None
    shared = level_ratios(robots[0])
    for robot in robots[1:]:
        theirs = level_ratios(robot)
        shared = [r for r in shared if any(same_ratio(r, o) for o in theirs)]
    return max(shared) if shared else None


def pooled_margin(robot: RobotRecord, ratio: float, key: str) -> tuple[float | None, int]:
    """Cycle-weighted mean of `key` at `ratio` over the robot's sessions, divided by leg length; and the cycles."""
    rows = [m for s in robot.sessions for m in s.margins if m.key == key and same_ratio(m.ratio, ratio) and m.n > 0]
    n = sum(m.n for m in rows)
    if not n:
        return None, 0
    return sum(m.value * m.n for m in rows) / n / robot.leg_length, n


def rank(robots: Iterable[RobotRecord]) -> Ranking:
    """Rank robots by the rule in this module's docstring; equal keys share a place."""
    robots = [r for r in robots if r.sessions]
    ratio = common_ratio(robots)
    lines: list[tuple[RobotRecord, SessionRecord, dict[str, float | None], int]] = []
    for robot in robots:
        best = best_session(robot)
        if best is None:  # not reached: only robots with sessions are ranked
            continue
        margins: dict[str, float | None] = {}
        cycles = 0
        for key in MARGIN_KEYS:
            value, n = pooled_margin(robot, ratio, key) if ratio is not None else (None, 0)
            margins[f"{key}_per_leg"] = value
            cycles = max(cycles, n)
        lines.append((robot, best, margins, cycles))

    def sort_key(item: tuple[RobotRecord, SessionRecord, dict[str, float | None], int]
                 ) -> tuple[float, int, tuple[tuple[int, float], ...], str]:
        robot, best, margins, _ = item
        score = session_score_key(best)
        tail = tuple((0, -v) if v is not None else (1, 0.0) for v in margins.values())  # one per MARGIN_KEYS
        return (-score[0], -score[1], tail, robot.name)

    lines.sort(key=sort_key)
    ranked: list[RankedRobot] = []
    for i, (robot, best, margins, cycles) in enumerate(lines):
        place = i + 1
        if i and sort_key(lines[i - 1])[:-1] == sort_key(lines[i])[:-1]:
            place = ranked[-1].rank
        ranked.append(RankedRobot(
            rank=place, robot=robot.name, leg_length=robot.leg_length, sessions=len(robot.sessions),
            best_session=best.session_id, highest_ratio=best.highest_ratio, ended_ratio=best.ended_ratio,
            successes_at_end=best.successes_at_end, margins=margins, cycles=cycles,
        ))
    return Ranking(common_ratio=ratio, robots=tuple(ranked))


def successes_at_end(session: Session) -> int:
    """Successes at the ratio where the session ended (or at its last trial's ratio while it is active)."""
    trials = session.trials
    ratio = session.ended_ratio
    if ratio is None:
        if not trials:
            return 0
        ratio = trials[-1].ratio
    return sum(t.outcome == SUCCESS and same_ratio(t.ratio, ratio) for t in trials)


def session_record(session: Session, runs: Iterable[AnalysisRun]) -> SessionRecord:
    """The ranking record of a session (loaded with its trials) from its analysis runs."""
    run = latest_run(runs)
    levels = level_results(run.results) if run is not None else {}
    margins = [LevelMargin(ratio, key, value, int(stored_data(rows[key]).get("n", 1)))
               for ratio, rows in levels.items() for key in MARGIN_KEYS
               if key in rows and (value := rows[key].value) is not None]
    return SessionRecord(
        session_id=session.id, highest_ratio=session.highest_ratio, ended_ratio=session.ended_ratio,
        successes_at_end=successes_at_end(session), margins=tuple(margins),
        analysis_version=run.version if run is not None else None,
    )


def load_records(store: Store, *, robots: Sequence[str] | None = None,
                 include_active: bool = False) -> list[RobotRecord]:
    """Robot records from the store: concluded sessions (and active ones if asked), grouped by robot name."""
    grouped: dict[str, list[tuple[Session, SessionRecord]]] = {}
    for session in reversed(store.list_sessions()):
        if session.state != "concluded" and not include_active:
            continue
        if robots and session.robot.name not in robots:
            continue
        record = session_record(session, store.analysis_runs(session.id))
        grouped.setdefault(session.robot.name, []).append((session, record))
    return [
        RobotRecord(name, items[-1][0].robot.leg_length, tuple(rec for _s, rec in items))
        for name, items in sorted(grouped.items())
    ]


def rank_store(store: Store, *, robots: Sequence[str] | None = None, include_active: bool = False) -> Ranking:
    """The ranking of the robots in the store (see `load_records` for the options)."""
    return rank(load_records(store, robots=robots, include_active=include_active))
