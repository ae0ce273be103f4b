"""The I3SA protocol rules, pure: the level schedule, which trial comes next, when it ends, and the score.

Level k has step length `(start_ratio + k * increment) * leg_length` and `ceil(distance / step_length)` steps.
A level is passed after `successes_to_advance` successes; it is failed (and the protocol concluded) as soon as
the remaining attempts can no longer reach that many. Only successes and falls count as attempts: an invalid,
interrupted or aborted trial is recorded but repeated.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from typing import TypeAlias

from analysis.outcomes import Outcome
from analysis.ratios import percent
from robot_config.schema import ProtocolSpec, RobotConfig

Rules: TypeAlias = ProtocolSpec
"""The protocol parameters: a robot config's `protocol:` section (`Rules()` holds the paper's defaults)."""


@dataclass(frozen=True)
class Level:
    """One step-size condition of the schedule."""

    index: int
    ratio: float
    step_length: float
    step_count: int
    step_time: float

    @property
    def percent(self) -> int | float:
        """The ratio in percent, whole unless the level needs decimals (`analysis.ratios.percent`)."""
        return percent(self.ratio)

    @property
    def step_length_cm(self) -> float:
        """Step length in cm truncated to two decimals, as the paper's Table I prints it (30.0475 -> 30.04)."""
        return math.floor(self.step_length * 1e4 + 1e-6) / 100

    @property
    def covered(self) -> float:
        """Distance the steps cover, m (at least the protocol distance)."""
        return self.step_count * self.step_length


def ratio_of(rules: Rules, index: int) -> float:
    """Step-length ratio of level `index`, rounded so that 0.2 + 3 * 0.05 is exactly 0.35."""
    return round(rules.start_ratio + index * rules.ratio_increment, 9)


def schedule(rules: Rules, leg_length: float, step_time: Callable[[float], float]) -> list[Level]:
    """Every level from the start ratio up to and including `max_ratio`."""
    levels = []
    index = 0
    while ratio_of(rules, index) <= rules.max_ratio + 1e-9:
        ratio = ratio_of(rules, index)
        step_length = ratio * leg_length
        count = math.ceil(rules.distance / step_length - 1e-9)
        levels.append(Level(index, ratio, step_length, count, step_time(ratio)))
        index += 1
    return levels


@dataclass(frozen=True)
class LevelTally:
    """What has happened at one level so far."""

    successes: int = 0
    falls: int = 0
    uncounted: int = 0

    @property
    def attempts(self) -> int:
        return self.successes + self.falls

    @property
    def trials(self) -> int:
        return self.attempts + self.uncounted


@dataclass(frozen=True)
class State:
    """Where a session stands: the current level and attempt, or why it concluded."""

    rules: Rules
    n_levels: int
    level_index: int = 0
    tally: LevelTally = LevelTally()
    completed: tuple[int, ...] = ()
    concluded: bool = False
    reason: str = ""

    @property
    def attempt(self) -> int:
        """1-based counted attempt at the current level (the next one, while not concluded)."""
        return self.tally.attempts + (0 if self.concluded else 1)

    @property
    def trial_number(self) -> int:
        """1-based number of the next trial at this level, uncounted trials included (names its bag)."""
        return self.tally.trials + 1


def start(rules: Rules, n_levels: int) -> State:
    """The state before the first trial."""
    if n_levels < 1:
        raise ValueError("a protocol needs at least one level")
    return State(rules=rules, n_levels=n_levels)


def record(state: State, outcome: Outcome) -> State:
    """The state after a trial at the current level ended with `outcome`."""
    if state.concluded:
        raise ValueError(f"the protocol has concluded ({state.reason}); no further trial can be recorded")
    rules, tally = state.rules, state.tally
    if not outcome.counts:
        return replace(state, tally=replace(tally, uncounted=tally.uncounted + 1))
    if outcome is Outcome.SUCCESS:
        tally = replace(tally, successes=tally.successes + 1)
    else:
        tally = replace(tally, falls=tally.falls + 1)
    if tally.successes >= rules.successes_to_advance:
        completed = state.completed + (state.level_index,)
        if state.level_index + 1 >= state.n_levels:
            return replace(state, tally=tally, completed=completed, concluded=True, reason="all levels completed")
        return replace(state, level_index=state.level_index + 1, tally=LevelTally(), completed=completed)
    remaining = rules.attempts_per_level - tally.attempts
    if tally.successes + remaining < rules.successes_to_advance:
        return replace(state, tally=tally, concluded=True, reason="level failed")
    return replace(state, tally=tally)


def replay(rules: Rules, n_levels: int, outcomes: Iterable[Outcome]) -> State:
    """The state after a sequence of outcomes (used to resume a session from its stored trials)."""
    state = start(rules, n_levels)
    for outcome in outcomes:
        state = record(state, outcome)
    return state


@dataclass(frozen=True)
class Score:
    """The I3SA score: the highest ratio completed, and where the protocol ended."""

    highest_ratio: float | None
    ended_ratio: float
    ended_attempt: int
    successes_at_end: int
    concluded: bool
    reason: str


def score(state: State) -> Score:
    """The score of a (possibly unfinished) session."""
    highest = ratio_of(state.rules, max(state.completed)) if state.completed else None
    return Score(
        highest_ratio=highest,
        ended_ratio=ratio_of(state.rules, state.level_index),
        ended_attempt=state.tally.attempts,
        successes_at_end=state.tally.successes,
        concluded=state.concluded,
        reason=state.reason,
    )


def rules_from_config(config: RobotConfig) -> Rules:
    """The protocol rules a robot config asks for (its `protocol:` overrides on the paper's defaults)."""
    return config.protocol


def schedule_for(config: RobotConfig) -> list[Level]:
    """The level schedule of a robot config."""
    return schedule(rules_from_config(config), config.leg_length, config.step_time)
