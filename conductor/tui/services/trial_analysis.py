"""A trial's Table II figures beside its level's running mean and the previous level's, from the latest stored
analysis run of the session (the background analysis that starts as soon as a trial's bag closes)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from analysis.names import TABLE2_KEYS, in_paper_units
from analysis.ratios import percent, ratio_key, same_ratio
from db.store import Store


@dataclass(frozen=True)
class TrialFigures:
    """Display-unit Table II values (TABLE2_KEYS order, None where missing) of one trial and its levels."""

    trial_id: int
    percent: int | float | None
    trial: tuple[float | None, ...]
    level: tuple[float | None, ...]
    previous_percent: int | float | None = None
    previous: tuple[float | None, ...] = ()


def _values(rows: Mapping[str, Any]) -> tuple[float | None, ...]:
    return tuple(in_paper_units(k, rows[k].value if k in rows else None) for k in TABLE2_KEYS)


def trial_figures(store: Store, session_id: str, trial_id: int) -> TrialFigures | None:
    """The trial's figures, its level's and the previous level's means; None until an analysis has the trial (or
    when it refused the trial's recording)."""
    from conductor.results.result_keys import CYCLES_KEY
    from conductor.results.session_analysis import latest_run, level_results, stored_data, trial_results

    run = latest_run(store.analysis_runs(session_id))
    if run is None:
        return None
    mine = {k: r for k, r in trial_results(run.results).get(trial_id, {}).items() if r.ratio is not None}
    if not mine or (CYCLES_KEY in mine and stored_data(mine[CYCLES_KEY]).get("refused")):
        return None  # not analysed yet, or refused: the analysis' message says why
    ratio = next(iter(mine.values())).ratio
    levels = level_results(run.results)
    level = next((rows for r, rows in levels.items() if same_ratio(r, ratio)), {})
    below = [r for r in levels if ratio_key(r) < ratio_key(ratio)]
    previous = below[-1] if below else None
    return TrialFigures(trial_id, percent(ratio), _values(mine), _values(level), percent(previous),
                        () if previous is None else _values(levels[previous]))
