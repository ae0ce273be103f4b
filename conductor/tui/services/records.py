"""Read models over the store for the TUI: robot choices, resumable sessions, where a session's protocol stands.

Rows are the lab lead's (`conductor.results.rows`), so that screens never touch ORM objects and the queries can
run in a worker thread; this module adds what only the operator's screens need (protocol position, glyphs).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from analysis.outcomes import ABORTED, FALL, INTERRUPTED, INVALID, SUCCESS
from analysis.ratios import percent_text
from conductor.results.queries import session_summary, trial_row
from conductor.results.rows import LevelRow, SessionSummary, TrialRow
from conductor.run.protocol import Level, Outcome, State, replay, rules_from_config, schedule_for, score
from db.store import Store
from robot_config import ConfigError, RobotConfig, list_configs, load_robot_config

OUTCOME_MARKS = {
    SUCCESS: "✓",
    FALL: "✗",
    INVALID: "∅",
    INTERRUPTED: "!",
    ABORTED: "⊘",
    None: "·",
}
"""One glyph per trial outcome (None: not entered yet), used in progress tables."""


def outcome_mark(outcome: str | None) -> str:
    """The glyph of a trial outcome (`?` for one this UI does not know)."""
    return OUTCOME_MARKS.get(outcome, "?")


def level_marks(row: LevelRow) -> str:
    """The outcome glyphs of a level's trials, in order."""
    return " ".join(outcome_mark(t.outcome) for t in row.trials)


@dataclass(frozen=True)
class RobotChoice:
    """A robot config offered on the start screen."""

    name: str
    path: Path
    description: str
    simulated: bool
    error: str = ""


@dataclass(frozen=True)
class Resumable:
    """An unfinished session on the start screen and where its protocol would continue (None: unreadable config)."""

    session: SessionSummary
    level_percent: int | float | None
    attempt: int


@dataclass(frozen=True)
class Progress:
    """Where a protocol stands: level rows with their trials, the next trial, and the score."""

    rows: Sequence[LevelRow]
    current: int | None
    heading: str
    expected_steps: int
    concluded: bool
    score: str
    successes_needed: int = 3


def robot_choice(path: Path) -> RobotChoice:
    """The start screen's entry for one config file (with its error if it is broken)."""
    try:
        cfg = load_robot_config(path).config
    except ConfigError as exc:
        return RobotChoice(path.stem, path, "", False, str(exc))
    return RobotChoice(cfg.name, path, cfg.description, cfg.sim is not None)


def robot_choices(extra: str | None = None) -> list[RobotChoice]:
    """Every robot config in the config directories, plus `extra` if it is a config file elsewhere; a broken
    one is listed with its error, not hidden."""
    paths = list_configs()
    if extra and Path(extra).is_file() and Path(extra).resolve() not in [p.resolve() for p in paths]:
        paths.append(Path(extra))
    return [robot_choice(p) for p in paths]


def config_from_snapshot(text: str) -> RobotConfig:
    """The robot config a session stored (the model file is not needed to know the protocol)."""
    return RobotConfig.model_validate(yaml.safe_load(text))


def protocol_state(config: RobotConfig, outcomes: Sequence[str | None]) -> State:
    """Where a protocol stands after the entered outcomes (trials without an outcome are skipped)."""
    levels = schedule_for(config)
    return replay(rules_from_config(config), len(levels), [Outcome(o) for o in outcomes if o])


def score_text(state: State, levels: Sequence[Level]) -> str:
    """The I3SA score in words: highest ratio completed, and where the protocol ended."""
    s = score(state)
    best = f"{percent_text(s.highest_ratio)} %" if s.highest_ratio is not None else "none"
    if not s.concluded:
        return f"best {best}; running at {percent_text(s.ended_ratio)} %"
    if s.reason == "all levels completed":
        return f"best {best}; all levels completed"
    return f"best {best}; ended {percent_text(s.ended_ratio)} % attempt {s.ended_attempt}"


def resumable(session) -> Resumable:
    """A stored session (loaded with its robot and trials) with the level and attempt it would continue at."""
    try:
        cfg = config_from_snapshot(session.robot.config_snapshot)
        state = protocol_state(cfg, [t.outcome for t in session.trials])
        percent, attempt = schedule_for(cfg)[state.level_index].percent, state.attempt
    except (ValueError, TypeError, yaml.YAMLError):
        percent, attempt = None, 0
    return Resumable(session_summary(session), percent, attempt)


def resumable_sessions(store: Store) -> list[Resumable]:
    """Unfinished sessions, newest first, with the level and attempt at which they would continue."""
    return [resumable(s) for s in store.list_sessions(state="active")]


def progress_rows(levels: Sequence[Level], trials: Sequence[TrialRow], *, upto: int | None = None) -> list[LevelRow]:
    """The schedule's levels as rows with their trials; up to `upto` (default: the last one with a trial)."""
    last = max((t.level_index for t in trials), default=0)
    shown = max(last, upto if upto is not None else last)
    return [LevelRow(lv.index, lv.ratio, lv.step_length, lv.step_count, lv.step_time,
                     tuple(t for t in trials if t.level_index == lv.index)) for lv in levels[: shown + 1]]


def next_heading(level: Level, state: State) -> str:
    """`Level 30 % · 25.80 cm × 16 · 1.00 s · attempt 2 (trial 3)`."""
    return (f"Level {level.percent} %  ·  {level.step_length_cm:.2f} cm × {level.step_count}  ·  "
            f"{level.step_time:.2f} s\nattempt {state.attempt} (trial {state.trial_number})")


def session_progress(store: Store, session_id: str) -> Progress:
    """The progress of a stored session, from its robot's config snapshot and its trials' outcomes."""
    session = store.get_session(session_id)
    if session is None:
        raise KeyError(f"no session {session_id}")
    cfg = config_from_snapshot(session.robot.config_snapshot)
    levels = schedule_for(cfg)
    trials = [trial_row(t, session.robot.name) for t in session.trials]
    state = protocol_state(cfg, [t.outcome for t in trials])
    current = None if state.concluded else state.level_index
    rows = progress_rows(levels, trials, upto=state.level_index)
    level = levels[state.level_index]
    heading = "Protocol concluded: " + state.reason if state.concluded else next_heading(level, state)
    return Progress(rows, current, heading, level.step_count, state.concluded, score_text(state, levels),
                    state.rules.successes_to_advance)
