"""Read models over the store for the TUI: robot choices, resumable sessions, session/level/trial summaries.

Everything returned is a frozen dataclass of plain values so that screens never touch ORM objects and the
queries can run in a worker thread.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import yaml

from conductor.run.protocol import Level, Outcome, State, replay, rules_from_config, schedule_for, score
from db.store import Store
from robot_config import ConfigError, RobotConfig, list_configs, load_robot_config

OUTCOME_MARKS = {
    "success": "✓",
    "fall": "✗",
    "invalid": "∅",
    "interrupted": "!",
    "aborted": "⊘",
    None: "·",
}
"""One glyph per trial outcome (None: not entered yet), used in progress tables."""


@dataclass(frozen=True)
class RobotChoice:
    """A robot config offered on the start screen."""

    name: str
    path: Path
    description: str
    simulated: bool
    error: str = ""


@dataclass(frozen=True)
class TrialRow:
    """One trial as the UI lists it."""

    id: int
    level_index: int
    ratio: float
    attempt: int
    trial_number: int
    state: str
    outcome: str | None
    detected_outcome: str | None
    invalid_reason: str
    notes: str
    bag_path: str
    started_at: datetime | None

    @property
    def mark(self) -> str:
        """The outcome glyph of this trial."""
        return OUTCOME_MARKS.get(self.outcome, "?")


@dataclass(frozen=True)
class LevelRow:
    """One protocol level with the trials run at it."""

    level: Level
    trials: tuple[TrialRow, ...]

    @property
    def successes(self) -> int:
        """Successful trials at this level."""
        return sum(t.outcome == "success" for t in self.trials)

    @property
    def falls(self) -> int:
        """Falls at this level."""
        return sum(t.outcome == "fall" for t in self.trials)

    @property
    def marks(self) -> str:
        """The outcome glyphs of the level's trials, in order."""
        return " ".join(t.mark for t in self.trials)


@dataclass(frozen=True)
class SessionRow:
    """A session as listed on the start screen and in the results browser."""

    id: str
    robot: str
    operator: str
    controller: str
    state: str
    started_at: datetime
    n_trials: int
    level_percent: int | None
    attempt: int
    score_text: str
    notes: str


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


@dataclass(frozen=True)
class EventRow:
    """One stored annotation."""

    at: datetime
    kind: str
    payload: str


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
    best = f"{round(s.highest_ratio * 100)} %" if s.highest_ratio is not None else "none"
    if not s.concluded:
        return f"best {best}; running at {round(s.ended_ratio * 100)} %"
    if s.reason == "all levels completed":
        return f"best {best}; all levels completed"
    return f"best {best}; ended {round(s.ended_ratio * 100)} % attempt {s.ended_attempt}"


def _trial_row(t) -> TrialRow:
    return TrialRow(
        id=t.id, level_index=t.level_index, ratio=t.ratio, attempt=t.attempt, trial_number=t.trial_number,
        state=t.state, outcome=t.outcome, detected_outcome=t.detected_outcome, invalid_reason=t.invalid_reason,
        notes=t.notes, bag_path=t.bag_path, started_at=t.started_at,
    )


def _session_row(session) -> SessionRow:
    trials = list(session.trials)
    try:
        cfg = config_from_snapshot(session.robot.config_snapshot)
        levels = schedule_for(cfg)
        state = protocol_state(cfg, [t.outcome for t in trials])
        text = score_text(state, levels)
        percent = levels[state.level_index].percent
        attempt = state.attempt
    except (ValueError, TypeError, yaml.YAMLError):
        text, percent, attempt = "unreadable config snapshot", None, 0
    controller = " ".join(x for x in (session.controller_name, session.controller_version) if x)
    return SessionRow(
        id=session.id, robot=session.robot.name, operator=session.operator, controller=controller,
        state=session.state, started_at=session.started_at, n_trials=len(trials), level_percent=percent,
        attempt=attempt, score_text=text, notes=session.notes,
    )


def sessions(store: Store, *, state: str | None = None) -> list[SessionRow]:
    """Sessions newest first (optionally only those in `state`, e.g. `active` for the resumable ones)."""
    return [_session_row(s) for s in store.list_sessions(state=state)]


def resumable_sessions(store: Store) -> list[SessionRow]:
    """Unfinished sessions, with the level and attempt at which they would continue."""
    return sessions(store, state="active")


def level_rows(levels: Sequence[Level], trials: Sequence[TrialRow], *, upto: int | None = None) -> list[LevelRow]:
    """Levels as rows with their trials; shows levels up to `upto` (default: the last one with a trial)."""
    last = max((t.level_index for t in trials), default=0)
    shown = max(last, upto if upto is not None else last)
    return [LevelRow(lv, tuple(t for t in trials if t.level_index == lv.index)) for lv in levels[: shown + 1]]


def trial_events(store: Store, session_id: str, trial_id: int) -> list[EventRow]:
    """A trial's stored annotations, oldest first, payloads as compact JSON."""
    out = []
    for e in store.events(session_id, trial_id):
        try:
            payload = json.dumps(json.loads(e.payload or "{}"), separators=(", ", ": "))
        except ValueError:
            payload = e.payload
        out.append(EventRow(e.at, e.kind, payload))
    return out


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
    trials = [_trial_row(t) for t in session.trials]
    state = protocol_state(cfg, [t.outcome for t in trials])
    current = None if state.concluded else state.level_index
    rows = level_rows(levels, trials, upto=state.level_index)
    level = levels[state.level_index]
    heading = "Protocol concluded: " + state.reason if state.concluded else next_heading(level, state)
    return Progress(rows, current, heading, level.step_count, state.concluded, score_text(state, levels),
                    state.rules.successes_to_advance)
