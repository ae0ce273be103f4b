"""What the analysis yields: one trial's result, its fall segment, one level's result and its fall cycle.

Plain data (numpy arrays, no behaviour beyond derived properties), shared by the pipeline (`analysis.pipeline`),
the level pooling (`analysis.levels`), the command line and the database glue.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from analysis.band import Band
from analysis.cycles import FallWindow, PhaseLayout
from analysis.gait_events import GaitEvents
from analysis.outcomes import SOURCE_DETECTED
from analysis.ratios import ratio_key
from analysis.trial_facts import TrialFacts


@dataclass(frozen=True)
class FallSegment:
    """A fall trial's last, incomplete cycle as recorded: its window (events reached, tipping time), the samples
    `t` from the window start to just past tipping with their `series`, and its Table II figures up to tipping
    over `table2_window` (`right swing + double support` when it reached a right swing, else `up to tipping`)."""

    window: FallWindow
    t: np.ndarray
    series: dict[str, np.ndarray]
    table2: dict[str, float]
    table2_window: str


@dataclass(frozen=True, eq=False)
class TrialResult:
    """One trial's analysis: outcome (and where it came from), events, cycles, Table II per cycle, curves, fall.

    `outcome_source` is `user`, `database`, `events`, `custom_data`, `index` or `detected`
    (`analysis.outcomes`); `detected_outcome` is the detector's view whatever the source; `warnings` name
    disagreements and why a trial is left out of its level; `notes` what the reader noticed that does not touch
    the data (the conductor's lag). `trial_id` is the database's id of the trial its job named (`TrialJob`), None
    for a recording analysed on its own (`i3sa analyze BAG`).
    """

    source: str
    facts: TrialFacts  # what it was analysed as: the given facts over the recording's, its level completed
    outcome: str
    duration: float
    gait_events: GaitEvents
    cycle_times: tuple[tuple[float, float], ...]
    table2: tuple[dict[str, float], ...]
    curves: dict[str, np.ndarray]  # name -> (n_cycles, 101)
    double_support: tuple[tuple[float, float], ...]  # mean DS windows of the normalised cycle
    tipping_time: float | None = None
    outcome_source: str = SOURCE_DETECTED
    detected_outcome: str = ""
    fall_detail: str = ""
    warnings: tuple[str, ...] = ()
    phase_times: tuple[tuple[float, float, float, float, float], ...] = ()  # per cycle: TO_R, TD_R, TO_L, TD_L, TO_R
    fall_segment: FallSegment | None = None
    notes: tuple[str, ...] = ()
    trial_id: int | None = None

    @property
    def ratio(self) -> float | None:
        """The trial's level ratio (None for a source without one)."""
        return self.facts.ratio

    @property
    def step_length(self) -> float | None:
        """The level's step length (m)."""
        return self.facts.step_length

    @property
    def cycles(self) -> int:
        """Number of complete gait cycles."""
        return len(self.cycle_times)

    @property
    def outcome_detected(self) -> bool:
        """Whether the outcome was detected from the data (nobody stated one)."""
        return self.outcome_source == SOURCE_DETECTED


@dataclass(frozen=True)
class FallCycle:
    """A level's fall trial in the normalised cycle: its curves on `s` (from `start` to exactly `tipping`, the
    tipping fraction), its Table II figures up to tipping, and the layout it was aligned to."""

    source: str
    tipping_time: float
    start: float
    tipping: float
    s: np.ndarray
    curves: dict[str, np.ndarray]
    table2: dict[str, float]
    table2_window: str
    aligned_to: str


@dataclass(frozen=True, eq=False)
class LevelResult:
    """One level: the pooled cycles of its successful trials, its fall trial (if any) and what was left out.
    `trials` are the sources of all its trials and `trial_ids` their `TrialResult.trial_id`s, in the same order."""

    ratio: float | None
    step_length: float | None
    trials: tuple[str, ...]
    cycles: int
    table2: dict[str, dict[str, float]]
    bands: dict[str, Band]
    double_support: tuple[tuple[float, float], ...]
    fall: TrialResult | None = None
    fall_cycle: FallCycle | None = None
    layout: PhaseLayout | None = None
    excluded: tuple[str, ...] = ()  # "<source>: <outcome>" of every trial not pooled
    warnings: tuple[str, ...] = field(default_factory=tuple)
    trial_ids: tuple[int | None, ...] = ()


def level_key(result: TrialResult) -> float | None:
    """Results of one level share a key: `ratio_key` of the ratio (None for sources without a ratio)."""
    return None if result.ratio is None else ratio_key(result.ratio)
