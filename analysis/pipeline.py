"""The analysis of recordings: one trial -> events, cycles, indicators, Table II; trials of a level -> bands.

`analyze_trial(source, robot_config, model)` reads one recording, completes it (`preprocess`), detects contact
events at 10 N (or takes the recording's own gaitEvents.yaml when asked), computes the per-sample indicators
(`analysis.indicators`), cuts complete gait cycles and normalises them. A fall trial (outcome `fall`) also gets
its tipping time and its last cycle up to it. `analyze_level` pools the cycles of a level's successful trials.
`analyze_paths` does it all for many recordings in parallel processes (one model load per worker).
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from analysis import aggregate as agg
from analysis.cycles import (SAMPLES, Cycle, base_tilt, fall_cycle, gait_cycles, median_duration, normalise,
                             tipping_index)
from analysis.events import CONTACT_THRESHOLD, MIN_DURATION, ContactEvents, contacts_from_masks, detect_contacts
from analysis.gait_events import GaitEvents, events_to_contacts
from analysis.indicators import IndicatorConfig, WrenchConvention, compute_indicators
from analysis.model import ModelError, RobotModel, eb_hum_bench_soles, robot_model_from_config
from analysis.names import CURVE_NAMES
from analysis.phases import Phase
from analysis.preprocess import imu_mounting, preprocess, reference_lambda
from analysis.sources import is_csv_folder, read_source
from analysis.sources.bag import BagTopics
from analysis.trial_data import TrialData

SUCCESS = "success"
FALL = "fall"


@dataclass(frozen=True)
class AnalysisSettings:
    """Choices of one analysis run (defaults: the project's decisions, see the modules' docstrings).

    `rate` resamples bags to a uniform rate (Hz; None keeps the left wrench's own stamps): 200 Hz is far above
    the gait's content and keeps a 25 s trial well inside the time budget. `recorded_events` uses the
    recording's gaitEvents.yaml (as the reference does) instead of detecting contacts at `threshold`.
    `derive_velocities` ignores recorded velocities and differentiates the positions (smoothing splines): the
    REEM-C `vel.csv` lags the derivative of `pos.csv` by ~3.5 samples (70 ms) and is 15-25 % smaller at the
    knee/hip pitch joints, which lowers the angular momentum; the default keeps what was recorded, as I3SA did.
    """

    rate: float | None = 200.0
    recorded_events: bool = False
    threshold: float = CONTACT_THRESHOLD
    debounce: float = MIN_DURATION
    cp_variant: str = "V2"
    fpe_solver: str = "bracketed"
    tilt_threshold_deg: float = 10.0
    derive_velocities: bool = False
    ratio: float | None = None  # level ratio for sources that do not carry one (CSV folders)


@dataclass(frozen=True)
class TrialResult:
    """One trial's analysis: events, cycles (times), Table II per cycle, normalised curves, fall data."""

    source: str
    meta: dict[str, str]
    ratio: float | None
    step_length: float | None
    outcome: str
    duration: float
    gait_events: GaitEvents
    cycle_times: tuple[tuple[float, float], ...]
    table2: tuple[dict[str, float], ...]
    curves: dict[str, np.ndarray]  # name -> (n_cycles, 101)
    double_support: tuple[tuple[float, float], ...]  # mean DS windows of the normalised cycle
    tipping_time: float | None = None
    fall_curves: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (101,), NaN past tipping

    @property
    def cycles(self) -> int:
        """Number of complete gait cycles."""
        return len(self.cycle_times)


@dataclass(frozen=True)
class LevelResult:
    """One level: the pooled cycles of its successful trials and its fall trial (if any)."""

    ratio: float | None
    step_length: float | None
    trials: tuple[str, ...]
    cycles: int
    table2: dict[str, dict[str, float]]
    bands: dict[str, agg.Band]
    double_support: tuple[tuple[float, float], ...]
    fall: TrialResult | None = None


def _float(meta: dict[str, str], *keys: str) -> float | None:
    for key in keys:
        try:
            value = float(meta[key])
        except (KeyError, ValueError):
            continue
        if math.isfinite(value):
            return value
    return None


def load_model(loaded, model_path: str | Path | None = None) -> RobotModel:
    """The analysis model of a robot config; a Lua model without sole frames takes its soles from an
    eb_hum_bench `robot.yaml` beside it (the layout of eb_hum_bench's `tests/reemc_conf/`)."""
    path = Path(model_path) if model_path is not None else Path(loaded.model_path)
    try:
        return robot_model_from_config(loaded, path)
    except ModelError as exc:
        beside = path.parent / "robot.yaml"
        if "no sole frame" in str(exc) and beside.is_file():
            return robot_model_from_config(loaded, path, soles=eb_hum_bench_soles(beside))
        raise


def wrench_convention(loaded, robot: RobotModel, csv: bool) -> WrenchConvention:
    """Where the wrenches are expressed: EUROBENCH CSVs world-aligned at the sole centre (the reference's
    reading of its data); bags in the configured sensor frame, or the sole frame + `sole_offset` when the
    model lacks that frame."""
    left_sole, right_sole = (robot.model.frames[f].name for f in robot.sole_frames)
    if csv:
        return WrenchConvention(left_sole, right_sole, world_aligned=True)
    topics = loaded.config.topics
    frames, offsets = [], []
    for topic, sole in ((topics.left_wrench, left_sole), (topics.right_wrench, right_sole)):
        if robot.model.existFrame(topic.sensor_frame):
            frames.append(topic.sensor_frame)
            offsets.append((0.0, 0.0, 0.0))
        else:
            frames.append(sole)
            offsets.append(tuple(topic.sole_offset))
    return WrenchConvention(frames[0], frames[1], offsets[0], offsets[1], world_aligned=False)


def _contacts(trial: TrialData, settings: AnalysisSettings) -> ContactEvents:
    if settings.recorded_events:
        if trial.gait_events is None:
            raise ValueError(f"{trial.source}: no gaitEvents.yaml to use (recorded events requested)")
        left, right = events_to_contacts(trial.gait_events, trial.t)
        return contacts_from_masks(trial.t, left, right)
    return detect_contacts(trial.t, trial.left.force[:, 2], trial.right.force[:, 2], settings.threshold, settings.debounce)


def _ds_windows(cycles: list[Cycle], t: np.ndarray) -> tuple[tuple[float, float], ...]:
    if not cycles:
        return ()
    frac = np.array([[(t[c.td_r] - t[c.start]), (t[c.to_l] - t[c.start]), (t[c.td_l] - t[c.start])]
                     / (t[c.stop] - t[c.start]) for c in cycles])
    m = frac.mean(axis=0)
    return ((float(m[0]), float(m[1])), (float(m[2]), 1.0))


def _fall(t: np.ndarray, q: np.ndarray, ind, events: ContactEvents, cycles: list[Cycle], settings: AnalysisSettings,
          series: dict[str, np.ndarray]) -> tuple[float | None, dict[str, np.ndarray]]:
    """(tipping time, the last cycle's curves up to it) of a fall trial (see `analysis.cycles`)."""
    toes = np.concatenate([events.left_events.to_index, events.right_events.to_index, [t.size - 1]])
    single = (ind.phase == Phase.SS_L) | (ind.phase == Phase.SS_R)
    tip = tipping_index(t, base_tilt(q[:, 3:7]), ind.d_bp, single, int(toes.min()),
                        np.radians(settings.tilt_threshold_deg))
    if tip is None:
        return None, {}
    window = fall_cycle(events, tip, cycles)
    if window is None:
        return float(t[tip]), {}
    span = float(t[window[1]] - t[window[0]])
    duration = max(median_duration(t, cycles) or span, span)
    return float(t[tip]), {name: normalise(t, s, window[0], window[1], duration) for name, s in series.items()}


def _level_of(meta: dict[str, str], settings: AnalysisSettings, leg_length: float) -> tuple[float | None, float | None]:
    """(ratio, step length) from the recording's custom data, else the settings' ratio times the leg length."""
    ratio = _float(meta, "ratio")
    ratio = settings.ratio if ratio is None else ratio
    step_length = _float(meta, "step_length")
    if step_length is None and ratio is not None:
        step_length = ratio * leg_length
    return ratio, step_length


@dataclass(frozen=True)
class PreparedTrial:
    """A recording read (`raw`), its contacts detected and its base pose and rates completed (`full`).

    Every consumer of a recording's arrays starts from this (the analysis, the EUROBENCH export), so that they
    all see the same resampling, contact events and preprocessing.
    """

    raw: TrialData
    full: TrialData
    events: ContactEvents
    csv: bool


def prepare_trial(source: str | Path | TrialData, robot_config, model: RobotModel,
                  settings: AnalysisSettings = AnalysisSettings()) -> PreparedTrial:
    """Read one recording (path or `TrialData`), detect its contacts and preprocess it (no torques)."""
    config = robot_config.config
    if isinstance(source, TrialData):
        trial, csv = source, source.meta.get("format") == "eurobench_csv"
    else:
        csv = is_csv_folder(source)
        trial = read_source(source, model.joint_names, BagTopics.from_config(config, extras=False), settings.rate)
    if settings.derive_velocities:
        trial = dataclasses.replace(trial, v=None, a=None)
    events = _contacts(trial, settings)
    mounting = None
    if trial.imu is not None and not trial.has_base_pose:
        mounting = imu_mounting(model, config.topics.imu.frame, config.model.base_frame)
    full = preprocess(model, trial, events.left, events.right, torques=False, imu_mounting=mounting)
    return PreparedTrial(trial, full, events, csv)


def analyze_trial(source: str | Path | TrialData, robot_config, model: RobotModel,
                  settings: AnalysisSettings = AnalysisSettings()) -> TrialResult:
    """Analyse one recording (path or `TrialData`) with a `robot_config.LoadedConfig` and its `RobotModel`."""
    config = robot_config.config
    prepared = prepare_trial(source, robot_config, model, settings)
    trial, full, events, csv = prepared.raw, prepared.full, prepared.events, prepared.csv
    ind_config = IndicatorConfig(
        leg_length=config.leg_length, norm_mass=config.mass, cp_variant=settings.cp_variant,
        fpe_solver=settings.fpe_solver, wrench=wrench_convention(robot_config, model, csv),
        smoothing_lam=reference_lambda(full.t),
    )
    ind = compute_indicators(model, full, events.left, events.right, ind_config)
    series = agg.indicator_series(ind)
    cycles = gait_cycles(events)
    t = full.t
    curves = {name: np.stack([normalise(t, s, c.start, c.stop) for c in cycles]) if cycles else np.zeros((0, SAMPLES))
              for name, s in series.items()}
    meta = dict(trial.meta)
    ratio, step_length = _level_of(meta, settings, config.leg_length)
    outcome = meta.get("outcome", SUCCESS)
    tipping, fall_curves = _fall(t, full.q, ind, events, cycles, settings, series) if outcome == FALL else (None, {})
    return TrialResult(
        source=str(trial.source), meta=meta, ratio=ratio, step_length=step_length, outcome=outcome,
        duration=float(t[-1] - t[0]), gait_events=events.gait_events(t),
        cycle_times=tuple((float(t[c.start]), float(t[c.stop])) for c in cycles),
        table2=tuple(agg.table2_row(series, c) for c in cycles), curves=curves,
        double_support=_ds_windows(cycles, t), tipping_time=tipping, fall_curves=fall_curves,
    )


def level_key(result: TrialResult) -> float | None:
    """Results of one level share a key: the ratio rounded to 1e-6 (None for sources without a ratio)."""
    return None if result.ratio is None else round(result.ratio, 6)


def analyze_level(results: Sequence[TrialResult]) -> LevelResult:
    """Pool the cycles of the successful trials of one level; keep its (first) fall trial apart."""
    ok = [r for r in results if r.outcome == SUCCESS]
    falls = [r for r in results if r.outcome == FALL]
    names = CURVE_NAMES
    pooled = {n: np.concatenate([r.curves[n] for r in ok if r.curves[n].size], axis=0) if any(r.curves[n].size for r in ok)
              else np.zeros((0, SAMPLES)) for n in names}
    rows = [row for r in ok for row in r.table2]
    ds = [r.double_support for r in ok if r.double_support]
    windows = tuple(tuple(float(x) for x in np.mean([w[i] for w in ds], axis=0)) for i in range(2)) if ds else ()
    first = results[0] if results else None
    return LevelResult(
        ratio=first.ratio if first else None,
        step_length=next((r.step_length for r in results if r.step_length is not None), None),
        trials=tuple(r.source for r in results), cycles=len(rows), table2=agg.summarise_table2(rows),
        bands={n: agg.band(pooled[n]) for n in names}, double_support=windows, fall=falls[0] if falls else None,
    )


@lru_cache(maxsize=4)
def _worker_model(config_ref: str, model_path: str | None):
    from robot_config import load_robot_config

    loaded = load_robot_config(config_ref)
    return loaded, load_model(loaded, model_path)


def _analyze_path(args: tuple[str, str, str | None, AnalysisSettings]) -> TrialResult:
    path, config_ref, model_path, settings = args
    loaded, model = _worker_model(config_ref, model_path)
    return analyze_trial(path, loaded, model, settings)


def analyze_paths(paths: Sequence[str | Path], config_ref: str, model_path: str | None = None,
                  settings: AnalysisSettings = AnalysisSettings(), workers: int | None = None,
                  progress: Callable[[int, int], None] | None = None) -> tuple[list[TrialResult], list[LevelResult]]:
    """Analyse many recordings in parallel processes (`workers`, default: the usable cores) and group them by level.

    Raises the first trial's error (its message names the recording). Trials come back in the given order.
    """
    jobs = [(str(p), str(config_ref), None if model_path is None else str(model_path), settings) for p in paths]
    workers = workers or len(os.sched_getaffinity(0))
    results: list[TrialResult | None] = [None] * len(jobs)
    if workers <= 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            results[i] = _analyze_path(job)
            if progress:
                progress(i + 1, len(jobs))
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
            futures = [pool.submit(_analyze_path, job) for job in jobs]
            for done, future in enumerate(futures, start=1):
                results[done - 1] = future.result()
                if progress:
                    progress(done, len(jobs))
    trials = [r for r in results if r is not None]
    groups: dict[float | None, list[TrialResult]] = {}
    for r in trials:
        groups.setdefault(level_key(r), []).append(r)
    levels = [analyze_level(groups[k]) for k in sorted(groups, key=lambda k: (k is None, k or 0.0))]
    return trials, levels
