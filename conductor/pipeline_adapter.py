"""The default analyzer of `conductor.analysis_service`: `analysis.pipeline` over a session's bags -> `SessionAnalysis`.

The database is the authority on each trial's level and outcome (the operator enters the outcome after the
bag was opened), so they override what the bag's custom data says. Trials run in parallel processes, one
model load per worker; levels pool their successful trials with `analysis.pipeline.analyze_level`.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from functools import lru_cache

import numpy as np

from analysis.names import TABLE2_KEYS
from analysis.pipeline import AnalysisSettings, LevelResult, TrialResult, analyze_level, analyze_trial, load_model
from analysis.sources import read_source
from analysis.sources.bag import BagTopics
from conductor.session_analysis import Band, FallCurve, LevelAnalysis, SessionAnalysis, TrialAnalysis


@lru_cache(maxsize=4)
def _robot(config_ref: str):
    from robot_config import load_robot_config

    loaded = load_robot_config(config_ref)
    return loaded, load_model(loaded)


def analyze_one(job: tuple) -> TrialResult:
    """Analyse one bag (`(config_ref, path, ratio, step_length, outcome, settings)`) with the stored level/outcome."""
    config_ref, path, ratio, step_length, outcome, settings = job
    loaded, model = _robot(config_ref)
    trial = read_source(path, model.joint_names, BagTopics.from_config(loaded.config), settings.rate)
    meta = {**trial.meta, "ratio": repr(ratio), "step_length": repr(step_length), "outcome": outcome}
    return analyze_trial(dataclasses.replace(trial, meta=meta), loaded, model, settings)


def run_trials(config_ref: str, trials: Sequence, settings: AnalysisSettings, workers: int | None = None
               ) -> list[TrialResult]:
    """Every trial's `TrialResult`, in order, in parallel processes when there are several."""
    jobs = [(config_ref, str(t.bag_path), t.ratio, t.step_length, t.outcome, settings) for t in trials]
    workers = workers or len(os.sched_getaffinity(0))
    if workers <= 1 or len(jobs) <= 1:
        return [analyze_one(job) for job in jobs]
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
        return list(pool.map(analyze_one, jobs))


def _tuple(values) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(values, dtype=float).ravel())


def trial_analysis(trial_id: int, ratio: float, result: TrialResult) -> TrialAnalysis:
    """The stored shape of one trial's result."""
    per_cycle = {key: tuple(float(row[key]) for row in result.table2) for key in TABLE2_KEYS}
    return TrialAnalysis(trial_id, ratio, result.outcome, per_cycle, result.tipping_time,
                         result.gait_events.as_dict())


def fall_curve(trial_id: int, result: TrialResult) -> FallCurve | None:
    """The fall trial's curves up to tipping; the tipping fraction is the last finite sample's s."""
    if not result.fall_curves:
        return None
    s = np.linspace(0.0, 1.0, 101)
    finite = np.zeros(101, dtype=bool)
    for values in result.fall_curves.values():
        finite |= np.isfinite(np.asarray(values, dtype=float))
    tipping = float(s[np.flatnonzero(finite)[-1]]) if finite.any() else math.nan
    return FallCurve(trial_id, tipping, _tuple(s), {k: _tuple(v) for k, v in result.fall_curves.items()})


def level_analysis(ratio: float, step_length: float, level: LevelResult, fall_id: int | None) -> LevelAnalysis:
    """The stored shape of one level's result."""
    table2 = {k: (v["mean"], v["sd"]) for k, v in level.table2.items() if k in TABLE2_KEYS}
    curves = {name: Band(_tuple(b.mean), _tuple(b.low), _tuple(b.high)) for name, b in level.bands.items()
              if np.isfinite(np.asarray(b.mean, dtype=float)).any()}
    fall = fall_curve(fall_id, level.fall) if level.fall is not None and fall_id is not None else None
    return LevelAnalysis(ratio, step_length, level.cycles, table2, curves, tuple(level.double_support), fall)


def analyze_trials(config_ref: str, trials: Sequence, settings: AnalysisSettings = AnalysisSettings(),
                   workers: int | None = None) -> SessionAnalysis:
    """Analyse the session's trials (`analysis_service.TrialInput`s) and pool them per level."""
    results = run_trials(config_ref, trials, settings, workers)
    stored = tuple(trial_analysis(t.trial_id, t.ratio, r) for t, r in zip(trials, results))
    groups: dict[float, list[int]] = {}
    for i, t in enumerate(trials):
        groups.setdefault(round(t.ratio, 6), []).append(i)
    levels = []
    for key in sorted(groups):
        members = groups[key]
        level = analyze_level([results[i] for i in members])
        fall_id = next((trials[i].trial_id for i in members if results[i].outcome == "fall"), None)
        first = trials[members[0]]
        levels.append(level_analysis(first.ratio, first.step_length, level, fall_id))
    return SessionAnalysis(stored, tuple(levels))
