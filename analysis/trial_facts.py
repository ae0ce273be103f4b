"""`TrialFacts`: what is stated about a trial apart from its data — its level, its commanded steps, its outcome.

A recording states its own (`recording_facts`: the bag's custom data and final `outcome` event, or an i3sa
export's index.yaml); someone outside it (the user, the database) may state some too, and theirs win
(`TrialFacts.over`). The level's ratio and step length go together: given a ratio, the recording's step length
is not used.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from analysis.outcomes import StatedOutcome, stated_in_recording


@dataclass(frozen=True)
class TrialFacts:
    """A trial's level (ratio, step length in m), commanded step count and step time (s), and stated outcome."""

    ratio: float | None = None
    step_length: float | None = None
    step_count: int | None = None
    step_time: float | None = None
    outcome: StatedOutcome | None = None

    def over(self, recorded: TrialFacts) -> TrialFacts:
        """These facts, with the recording's where these state none (the level as a whole)."""
        level = self if self.ratio is not None else recorded
        return TrialFacts(level.ratio, level.step_length,
                          recorded.step_count if self.step_count is None else self.step_count,
                          recorded.step_time if self.step_time is None else self.step_time,
                          self.outcome or recorded.outcome)


def _number(meta: Mapping[str, str], key: str) -> float | None:
    """A finite number under `key`, None when absent or not one."""
    try:
        value = float(meta[key])
    except (KeyError, TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _positive(value: float | None) -> float | None:
    return value if value is not None and value > 0 else None


def _count(meta: Mapping[str, str], key: str) -> int | None:
    """A positive whole number under `key`, None when absent or not one."""
    try:
        value = int(meta[key])
    except (KeyError, TypeError, ValueError):
        return None
    return value if value > 0 else None


def recording_facts(meta: Mapping[str, str]) -> tuple[TrialFacts, tuple[str, ...]]:
    """The facts a recording's `meta` states about itself, and warnings about statements that disagree."""
    outcome, notes = stated_in_recording(meta)
    facts = TrialFacts(_number(meta, "ratio"), _number(meta, "step_length"), _count(meta, "step_count"),
                       _positive(_number(meta, "step_time")), outcome)
    return facts, notes
