"""The default analyzer of `conductor.results.analysis_service`: `analysis.pipeline` over a session's bags -> `SessionAnalysis`.

The database is the authority on each trial's level and outcome (the operator's word), so they are given to the
pipeline as the trial's facts (`analysis.trial_facts`) and win over what the bag says, the outcome as a stated
outcome of source `database`; the fall detector still cross-checks it (a warning, never an override). Trials run
in the pipeline's processes (`analysis.pipeline.map_recordings`, one model load per worker); levels pool their
successful trials with `analysis.levels.analyze_levels` (a fall aligned to the level's phases). A trial whose
recording cannot be analysed never fails the others: a successful or fall trial is kept as refused, with the
reason (`analysis.refusals`), and left out of its level; a partial trial (aborted, interrupted), analysed for its
per-cycle values only, keeps the reason as a warning. Each job names its trial (`analysis.pipeline.TrialJob`), and
its result or refusal comes back with that trial id, which is how results, levels and falls are matched to trials.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from analysis.band import Band
from analysis.levels import analyze_levels
from analysis.model import RobotModel
from analysis.names import TABLE2_KEYS
from analysis.outcomes import ABORTED, INTERRUPTED, SOURCE_DATABASE, StatedOutcome
from analysis.pipeline import AnalysisSettings, LevelResult, TrialJob, TrialResult, analyze_job, died_on, map_recordings
from analysis.refusals import Refusal
from analysis.trial_facts import TrialFacts
from conductor.results.session_analysis import FallCurve, LevelAnalysis, SessionAnalysis, TrialAnalysis
from conductor.results.trial_cache import TrialCache, trial_key

if TYPE_CHECKING:
    from conductor.results.analysis_service import TrialInput
    from robot_config.loader import LoadedConfig

PARTIAL = (ABORTED, INTERRUPTED)


def stored_facts(trial: TrialInput) -> TrialFacts:
    """What the database states about a trial (`analysis_service.TrialInput`): its level and its outcome."""
    return TrialFacts(trial.ratio, trial.step_length, outcome=StatedOutcome(trial.outcome, SOURCE_DATABASE))


def trial_job(trial: TrialInput, settings: AnalysisSettings) -> TrialJob:
    """The job of one stored trial: its bag, the stored level and outcome as facts, and its trial id."""
    return TrialJob(str(trial.bag_path), stored_facts(trial), settings, trial.trial_id)


def analyze_one(loaded: LoadedConfig, model: RobotModel, job: TrialJob) -> TrialResult | Refusal:
    """Analyse one stored trial's bag (a `map_recordings` task); a recording that cannot be analysed gives its
    `Refusal` instead of raising. Either carries the job's trial id."""
    return analyze_job(loaded, model, job)


def run_trials(config_ref: str, trials: Sequence[TrialInput], settings: AnalysisSettings, workers: int | None = None,
               cache: TrialCache | None = None) -> list[TrialResult | Refusal]:
    """Every trial's `TrialResult` (or why its recording was refused), in order, in the pipeline's processes.

    A trial analysed before with the same recording, config, facts, settings and version is read back from
    `cache` (default: the data directory's `TrialCache`) instead: each trial is analysed once. Every result (and
    refusal) carries its trial's id; a cached one is given the id of the trial it is read back for."""
    cache = cache if cache is not None else TrialCache()
    jobs = [trial_job(t, settings) for t in trials]
    keys = [trial_key(job.source, config_ref, job.facts, job.settings) for job in jobs]
    results: dict[int, TrialResult | Refusal] = {}  # by trial index: the cached ones first
    for i, key in enumerate(keys):
        if (cached := cache.get(key)) is not None:
            results[i] = dataclasses.replace(cached, trial_id=jobs[i].trial_id)
    todo = [i for i in range(len(jobs)) if i not in results]
    for i, result in zip(todo, map_recordings(analyze_one, [jobs[i] for i in todo], config_ref, workers=workers,
                                              on_crash=died_on), strict=True):
        results[i] = result
        if isinstance(result, TrialResult):
            cache.put(keys[i], result)
    return [results[i] for i in range(len(jobs))]


def refused_analysis(trial: TrialInput, refusal: Refusal) -> TrialAnalysis:
    """The stored shape of a trial without results: refused (a success or fall), or a partial trial's warning."""
    if trial.outcome in PARTIAL:
        return TrialAnalysis(trial.trial_id, trial.ratio, trial.outcome, {},
                             warnings=(f"{trial.outcome} trial not analysed: {refusal.reason}",))
    return TrialAnalysis(trial.trial_id, trial.ratio, trial.outcome, {}, refused=refusal.reason)


def _tuple(values: ArrayLike) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(values, dtype=float).ravel())


def trial_analysis(trial_id: int, ratio: float, result: TrialResult) -> TrialAnalysis:
    """The stored shape of one trial's result."""
    per_cycle = {key: tuple(float(row[key]) for row in result.table2) for key in TABLE2_KEYS}
    return TrialAnalysis(trial_id, ratio, result.outcome, per_cycle, result.tipping_time,
                         result.gait_events.as_dict(), result.detected_outcome, result.warnings, result.notes)


def fall_curve(trial_id: int, level: LevelResult) -> FallCurve | None:
    """The level's fall cycle as stored: its curves on its own `s` up to the tipping fraction, its Table II."""
    cycle = level.fall_cycle
    if cycle is None:
        return None
    return FallCurve(trial_id, cycle.tipping, _tuple(cycle.s), {k: _tuple(v) for k, v in cycle.curves.items()},
                     {k: float(v) for k, v in cycle.table2.items()}, cycle.tipping_time, cycle.table2_window,
                     cycle.aligned_to)


def level_analysis(ratio: float, step_length: float, level: LevelResult, fall_id: int | None) -> LevelAnalysis:
    """The stored shape of one level's result."""
    table2 = {k: (v["mean"], v["sd"]) for k, v in level.table2.items() if k in TABLE2_KEYS}
    curves = {name: Band(_tuple(b.mean), _tuple(b.low), _tuple(b.high)) for name, b in level.bands.items()
              if np.isfinite(np.asarray(b.mean, dtype=float)).any()}
    fall = fall_curve(fall_id, level) if fall_id is not None else None
    return LevelAnalysis(ratio, step_length, level.cycles, table2, curves, tuple(level.double_support), fall)


def analyze_trials(config_ref: str, trials: Sequence[TrialInput], settings: AnalysisSettings = AnalysisSettings(),
                   workers: int | None = None) -> SessionAnalysis:
    """Analyse the session's trials (`analysis_service.TrialInput`s) and pool them per level."""
    results = run_trials(config_ref, trials, settings, workers)
    by_id = {t.trial_id: t for t in trials}
    of = {r.trial_id: r for r in results}
    if len(by_id) != len(trials) or of.keys() != by_id.keys():  # a trial id shared or lost: nothing to match by
        raise ValueError(f"trials {[t.trial_id for t in trials]} came back as {[r.trial_id for r in results]}")
    stored = tuple(trial_analysis(t.trial_id, t.ratio, r) if isinstance(r, TrialResult) else refused_analysis(t, r)
                   for t in trials for r in (of[t.trial_id],))
    levels = []
    for level in analyze_levels([r for r in results if isinstance(r, TrialResult)]):
        members = [by_id[i] for i in level.trial_ids if i is not None]
        first = min(members, key=lambda t: t.trial_id)
        fall_id = level.fall.trial_id if level.fall is not None else None
        levels.append(level_analysis(first.ratio, first.step_length, level, fall_id))
    return SessionAnalysis(stored, tuple(levels))
