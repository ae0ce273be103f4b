"""Trials of a level pooled into its result: the successful trials' statistics, and the fall trial apart.

Only trials whose outcome is `success` are pooled (mean and 95 % band of the normalised curves, Table II mean and
SD over their cycles); aborted, interrupted, invalid and unknown trials keep their per-cycle values in their own
results and are listed in `LevelResult.excluded`, an unknown one with a warning. The level's (first) fall trial
becomes its `FallCycle`: its last cycle aligned to the phase layout of the level's successful cycles
(`analysis.cycles`). A level without successful cycles borrows the layout of the nearest level that has them;
without any, the fall trial's own complete cycles, else a nominal layout from its step time.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from analysis import aggregate as agg
from analysis.cycles import SAMPLES, PhaseLayout, fall_knots, layout_of, nominal_layout, normalise_fall
from analysis.names import CURVE_NAMES
from analysis.outcomes import FALL, SUCCESS
from analysis.results import FallCycle, LevelResult, TrialResult, level_key

DEFAULT_STEP_TIME = 1.0  # s, for the nominal layout of a recording that does not say its step time


def success_layout(results: Sequence[TrialResult]) -> PhaseLayout | None:
    """The mean phase layout of the cycles of the successful trials, None without any."""
    return layout_of([p for r in results if r.outcome == SUCCESS for p in r.phase_times], "successful cycles")


def fall_cycle(result: TrialResult, layout: PhaseLayout) -> FallCycle | None:
    """A fall trial's segment aligned to `layout`, None when it has no segment."""
    segment = result.fall_segment
    if segment is None:
        return None
    _, knots = fall_knots(segment.window, layout)
    curves, s = {}, knots[-1:]
    for name, values in segment.series.items():
        s, curves[name] = normalise_fall(segment.t, values, segment.window, layout)
    return FallCycle(result.source, segment.window.tipping_time, float(s[0]), float(knots[-1]), s, curves,
                     dict(segment.table2), segment.table2_window, layout.source)


def analyze_level(results: Sequence[TrialResult], fallback: PhaseLayout | None = None) -> LevelResult:
    """Pool the cycles of the successful trials of one level; keep its (first) fall trial apart (module docstring)."""
    ok = [r for r in results if r.outcome == SUCCESS]
    falls = [r for r in results if r.outcome == FALL]
    pooled = {n: np.concatenate([r.curves[n] for r in ok if r.curves[n].size], axis=0)
              if any(r.curves[n].size for r in ok) else np.zeros((0, SAMPLES)) for n in CURVE_NAMES}
    rows = [row for r in ok for row in r.table2]
    layout = success_layout(results)
    fall = falls[0] if falls else None
    cycle = None
    if fall is not None:
        frame = (layout or fallback or layout_of(list(fall.phase_times), "the fall trial's own cycles")
                 or nominal_layout(fall.facts.step_time or DEFAULT_STEP_TIME))
        cycle = fall_cycle(fall, frame)
    warnings = [f"{r.source}: {w}" for r in results for w in r.warnings]
    if fall is not None and cycle is None:
        warnings.append(f"{fall.source}: fall without a tipping time in the data: not drawn, no fall entry")
    return LevelResult(
        ratio=results[0].ratio if results else None,
        step_length=next((r.step_length for r in results if r.step_length is not None), None),
        trials=tuple(r.source for r in results), cycles=len(rows), table2=agg.summarise_table2(rows),
        bands={n: agg.band(pooled[n]) for n in CURVE_NAMES},
        double_support=layout.double_support if layout else (), fall=fall, fall_cycle=cycle, layout=layout,
        excluded=tuple(f"{r.source}: {r.outcome}" for r in results if r.outcome != SUCCESS),
        warnings=tuple(warnings), trial_ids=tuple(r.trial_id for r in results),
    )


def analyze_levels(results: Sequence[TrialResult]) -> list[LevelResult]:
    """Group trials by level (`level_key`) in ascending ratio and pool each; a level without successful cycles
    aligns its fall to the nearest level's layout (module docstring)."""
    groups: dict[float | None, list[TrialResult]] = {}
    for r in results:
        groups.setdefault(level_key(r), []).append(r)
    keys = sorted(groups, key=lambda k: (k is None, k or 0.0))
    layouts = {k: layout for k in keys if (layout := success_layout(groups[k])) is not None}
    levels = []
    for key in keys:
        others = [k for k in keys if k != key and k in layouts]
        borrowed = None
        if others:
            nearest = min(others, key=lambda k: abs((k or 0.0) - (key or 0.0)))
            label = "an unknown ratio" if nearest is None else f"ratio {nearest:g}"
            borrowed = dataclasses.replace(layouts[nearest], source=f"successful cycles at {label}")
        levels.append(analyze_level(groups[key], borrowed))
    return levels
