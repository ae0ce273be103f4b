"""A trial's Table II figures beside its level's running mean and the previous level's, from the latest stored
analysis run of the session (the background analysis that starts as soon as a trial's bag closes)."""

from __future__ import annotations

from dataclasses import dataclass

from analysis.names import TABLE2_KEYS, in_paper_units
from analysis.ratios import ratio_key
from conductor.results.result_keys import SCOPE_LEVEL, SCOPE_TRIAL
from db.store import Store


@dataclass(frozen=True)
class TrialFigures:
    """Display-unit Table II values (TABLE2_KEYS order, None where missing) of one trial and its levels."""

    trial_id: int
    percent: int
    trial: tuple[float | None, ...]
    level: tuple[float | None, ...]
    previous_percent: int | None = None
    previous: tuple[float | None, ...] = ()


def _values(rows, keep) -> tuple[float | None, ...]:
    found = {r.key: r.value for r in rows if keep(r)}
    return tuple(in_paper_units(k, found.get(k)) for k in TABLE2_KEYS)


def trial_figures(store: Store, session_id: str, trial_id: int) -> TrialFigures | None:
    """The trial's figures, its level's and the previous level's means; None until an analysis has the trial."""
    from conductor.results.session_analysis import latest_run

    run = latest_run(store.analysis_runs(session_id))
    if run is None:
        return None
    results = list(run.results)
    mine = [r for r in results if r.scope == SCOPE_TRIAL and r.trial_id == trial_id and r.ratio is not None]
    if not mine:
        return None
    ratio = mine[0].ratio
    levels = sorted({ratio_key(r.ratio) for r in results if r.scope == SCOPE_LEVEL and r.ratio is not None})
    below = [x for x in levels if x < ratio_key(ratio)]
    previous = below[-1] if below else None
    at = lambda x: lambda r: r.scope == SCOPE_LEVEL and r.ratio is not None and ratio_key(r.ratio) == x  # noqa: E731
    return TrialFigures(
        trial_id, round(ratio * 100), _values(mine, lambda r: True), _values(results, at(ratio_key(ratio))),
        None if previous is None else round(previous * 100), () if previous is None else _values(results, at(previous)),
    )
