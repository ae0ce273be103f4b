"""The analysis of recordings: one trial -> events, cycles, indicators, Table II; trials of a level -> bands.

`analyze_trial(source, robot_config, model)` reads one recording, completes it (`preprocess`), detects contact
events at 10 N (or takes the recording's own gaitEvents.yaml when asked), computes the per-sample indicators
(`analysis.indicators`), cuts complete gait cycles and normalises them. It decides the trial's outcome
(`analysis.outcomes`: stated by the user, the database or the recording — `analysis.trial_facts` — else
detected; the fall detector of `analysis.fall_detection` cross-checks it), and a fall trial gets its tipping time
and its last cycle up to it.
`analysis.levels.analyze_level` pools the cycles of a level's successful trials. `analyze_recordings` does it
all for many recordings in parallel processes, a recording it refuses left out and listed with its reason
(`analysis.refusals`) while the others go on; `map_recordings` is that one process pool (one model load per
worker), for any per-recording task (the session analysis, the EUROBENCH export); a worker that dies fails only
the recording it was on.
A recording is refused when neither foot ever touches the ground; gait cycles overlapping a gap in the data are
not used, and what is doubtful (gaps, a foot never in contact, no complete gait cycle, edited metadata) is in
`TrialResult.warnings` (`analysis.recording_checks`). A recording is also checked for physics against the model
and config (`analysis.plausibility`: units, swapped feet, a clock offset, frozen streams, another robot's config, a
success cut short): refused, or warned of by name.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from analysis import aggregate as agg
from analysis.cycles import SAMPLES, Cycle, fall_window, gait_cycles, layout_of, normalise, phase_times
from analysis.events import CONTACT_THRESHOLD, MIN_DURATION, ContactEvents, contacts_from_masks, detect_contacts
from analysis.fall_detection import (
    LEAN_DEG,
    FallFinding,
    FallThresholds,
    base_tilt,
    detect_fall,
    ends_at_rest,
    largest_lean_onset,
)
from analysis.gait_events import events_to_contacts
from analysis.indicators import IndicatorConfig, WrenchConvention, compute_indicators
from analysis.levels import analyze_level, analyze_levels
from analysis.model import ModelError, RobotModel, eb_hum_bench_soles, robot_model_from_config
from analysis.outcomes import FALL, SOURCE_USER, SUCCESS, DetectedOutcome, StatedOutcome, decide, detected_outcome
from analysis.plausibility import (
    CSV_STREAMS,
    Finding,
    StreamNames,
    WalkMeasures,
    bag_streams,
    check_kinematics,
    check_recording,
    check_walk,
    refusal_reason,
    warning_texts,
)
from analysis.preprocess import imu_mounting, preprocess, reference_lambda
from analysis.recording_checks import Interval, contact_problems, merge, overlaps
from analysis.refusals import RecordingRefused, Refusal, attempt
from analysis.results import FallCycle, FallSegment, LevelResult, TrialResult, level_key
from analysis.sources import read_source
from analysis.sources.bag import BagTopics
from analysis.trial_data import TrialData
from analysis.trial_facts import TrialFacts, recording_facts
from i3sa_errors import I3saError

if TYPE_CHECKING:
    from robot_config.loader import LoadedConfig
    from robot_config.schema import RobotConfig

__all__ = ["FALL", "SUCCESS", "Analysed", "AnalysisSettings", "FallCycle", "LevelResult", "Refusal", "TrialFacts",
           "TrialJob", "TrialResult", "WorkerDiedError", "analyze_job", "analyze_level", "analyze_levels",
           "analyze_paths", "analyze_recordings", "analyze_trial", "cached_model", "died_on", "level_key",
           "load_model", "map_recordings", "prepare_trial", "same_recording", "stated_for", "wrench_convention"]

J = TypeVar("J")
R = TypeVar("R")


@dataclass(frozen=True)
class AnalysisSettings:
    """Choices of one analysis run (defaults: the project's decisions, see the modules' docstrings).

    `rate` resamples bags to a uniform rate (Hz; None keeps the left wrench's own stamps): 200 Hz is far above
    the gait's content and keeps a 25 s trial well inside the time budget. `recorded_events` uses the
    recording's gaitEvents.yaml (as the reference does) instead of detecting contacts at `threshold`.
    `derive_velocities` ignores recorded velocities and differentiates the positions (smoothing splines): the
    REEM-C `vel.csv` lags the derivative of `pos.csv` by ~3.5 samples (70 ms) and is 15-25 % smaller at the
    knee/hip pitch joints, which lowers the angular momentum; the default keeps what was recorded, as I3SA did.
    `tilt_threshold_deg` is the fall detector's lean threshold (`analysis.fall_detection.LEAN_DEG`); its fall
    threshold and rest time are the robot config's `fall_detection`.
    """

    rate: float | None = 200.0
    recorded_events: bool = False
    threshold: float = CONTACT_THRESHOLD
    debounce: float = MIN_DURATION
    cp_variant: str = "V2"
    fpe_solver: str = "bracketed"
    tilt_threshold_deg: float = LEAN_DEG
    derive_velocities: bool = False
    ratio: float | None = None  # level ratio for sources that do not carry one (CSV folders)


@dataclass(frozen=True)
class TrialJob:
    """One recording to analyse (a `map_recordings` job, pickled to its worker): its path, the facts stated about
    it from outside (`analysis.trial_facts`), the settings, and `trial_id`, the database's id of the trial it is
    (None for a recording analysed on its own, `i3sa analyze BAG`), which its `TrialResult` or `Refusal` carries
    back: results are matched to trials by it, never by their path or their place in a list."""

    source: str
    facts: TrialFacts = TrialFacts()
    settings: AnalysisSettings = AnalysisSettings()
    trial_id: int | None = None


def load_model(loaded: LoadedConfig, model_path: str | Path | None = None) -> RobotModel:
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


def wrench_convention(loaded: LoadedConfig, robot: RobotModel, csv: bool) -> WrenchConvention:
    """Where the wrenches are expressed: EUROBENCH CSVs world-aligned at the sole centre (the reference's
    reading of its data); bags in the configured sensor frame, or the sole frame + `sole_offset` when the
    model lacks that frame."""
    left_sole, right_sole = (robot.model.frames[f].name for f in robot.sole_frames)
    if csv:
        return WrenchConvention(left_sole, right_sole, world_aligned=True)
    topics = loaded.config.topics
    frames: list[str] = []
    offsets: list[tuple[float, float, float]] = []
    for topic, sole in ((topics.left_wrench, left_sole), (topics.right_wrench, right_sole)):
        if robot.model.existFrame(topic.sensor_frame):
            frames.append(topic.sensor_frame)
            offsets.append((0.0, 0.0, 0.0))
        else:
            frames.append(sole)
            offsets.append(topic.sole_offset)
    return WrenchConvention(frames[0], frames[1], offsets[0], offsets[1], world_aligned=False)


def _contacts(trial: TrialData, settings: AnalysisSettings) -> ContactEvents:
    if settings.recorded_events:
        if trial.gait_events is None:
            raise RecordingRefused(f"{trial.source}: no gaitEvents.yaml to use (recorded events requested)")
        left, right = events_to_contacts(trial.gait_events, trial.t)
        return contacts_from_masks(trial.t, left, right)
    return detect_contacts(trial.t, trial.left.force[:, 2], trial.right.force[:, 2], settings.threshold, settings.debounce)


def fall_segment(t: np.ndarray, events: ContactEvents, series: dict[str, np.ndarray],
                 tipping: float) -> FallSegment | None:
    """The fall trial's last cycle up to `tipping` (`analysis.cycles.fall_window`), with its Table II figures
    over the part of [TO_R, TO_L) it reached before tipping (all of it up to tipping without a right swing)."""
    window = fall_window(t, events, tipping)
    if window is None:
        return None
    start = int(np.searchsorted(t, window.start, side="left"))
    tip = int(np.searchsorted(t, tipping, side="right"))
    reached = dict(window.events)
    if window.events[0][0] == "to_r":
        end = min(tip, int(np.searchsorted(t, reached["to_l"], side="left"))) if "to_l" in reached else tip
        label = "right swing + double support up to tipping"
    else:
        end, label = tip, "up to tipping (no right swing reached)"
    stop = min(t.size, tip + 1)  # one sample past tipping, to interpolate at it
    return FallSegment(window, t[start:stop].copy(), {k: np.asarray(v)[start:stop].copy() for k, v in series.items()},
                       agg.table2_figures(series, slice(start, max(end, start + 1))), label)


def detect(t: np.ndarray, q: np.ndarray, events: ContactEvents, d_bc: np.ndarray, cycles: int,
           expected_steps: int | None, thresholds: FallThresholds) -> tuple[FallFinding, DetectedOutcome, int]:
    """The fall detector's finding, the detected outcome and the walk's first toe-off sample."""
    tilt = base_tilt(q[:, 3:7])
    toes = np.concatenate([events.left_events.to_index, events.right_events.to_index])
    walk_start = int(toes.min()) if toes.size else 0
    finding = detect_fall(t, tilt, events.left | events.right, d_bc, walk_start, thresholds)
    at_rest, why = ends_at_rest(t, events.left, events.right, d_bc, tilt, thresholds)
    touchdowns = int(events.left_events.td_index.size + events.right_events.td_index.size)
    detected = detected_outcome(finding.fell, finding.detail, at_rest, why, cycles, touchdowns, expected_steps)
    return finding, detected, walk_start


def with_level(facts: TrialFacts, settings: AnalysisSettings, leg_length: float) -> TrialFacts:
    """`facts` with a ratio (else the settings' ratio) and a step length (else the ratio times the leg length)."""
    ratio = settings.ratio if facts.ratio is None else facts.ratio
    step_length = facts.step_length
    if step_length is None and ratio is not None:
        step_length = ratio * leg_length
    return dataclasses.replace(facts, ratio=ratio, step_length=step_length)


@dataclass(frozen=True)
class PreparedTrial:
    """A recording read (`raw`), its contacts detected and its base pose and rates completed (`full`).

    Every consumer of a recording's arrays starts from this (the analysis, the EUROBENCH export), so that they
    all see the same resampling, contact events and preprocessing.
    """

    raw: TrialData
    full: TrialData
    events: ContactEvents
    warnings: tuple[str, ...] = ()
    walk: WalkMeasures | None = None  # what the kinematics show of the walk (`analysis.plausibility.walk`)

    @property
    def csv(self) -> bool:
        """Whether the recording is an EUROBENCH CSV folder (its wrenches world-aligned at the soles)."""
        return self.raw.meta.get("format") == "eurobench_csv"


def stream_names(trial: TrialData, config: RobotConfig) -> StreamNames:
    """What the plausibility findings call a recording's streams: a CSV folder's files, else the config's topics."""
    if trial.meta.get("format") == "eurobench_csv":
        return CSV_STREAMS
    topics = config.topics
    return bag_streams(topics.joint_states.name, topics.left_wrench.name, topics.right_wrench.name, topics.imu.name,
                       topics.odometry.name if topics.odometry else None)


def _refuse(source: str, findings: Sequence[Finding]) -> None:
    """Raise `RecordingRefused` naming `source` and every refusing finding, if any."""
    reason = refusal_reason(source, findings)
    if reason:
        raise RecordingRefused(reason)


def prepare_trial(source: str | Path | TrialData, robot_config: LoadedConfig, model: RobotModel,
                  settings: AnalysisSettings = AnalysisSettings()) -> PreparedTrial:
    """Read one recording (path or `TrialData`), detect its contacts and preprocess it (no torques).

    The physics checks of `analysis.plausibility` run on the data as read and again on the preprocessed data: a
    refusing finding refuses the recording, a frozen stretch is treated like a gap, warnings join the others."""
    config = robot_config.config
    if isinstance(source, TrialData):
        trial = source
    else:
        trial = read_source(source, model.joint_names, BagTopics.from_config(config, extras=False), settings.rate)
    if settings.derive_velocities:
        trial = dataclasses.replace(trial, v=None, a=None)
    refusal, contact_notes = contact_problems(str(trial.source), trial.left.force[:, 2], trial.right.force[:, 2],
                                              settings.threshold)
    if refusal and not settings.recorded_events:
        raise RecordingRefused(refusal)
    names = stream_names(trial, config)
    recording = check_recording(trial, model, config.mass, config.leg_length, names)
    _refuse(str(trial.source), recording.findings)
    if recording.frozen:
        trial = dataclasses.replace(trial, gaps=tuple(merge([*trial.gaps, *recording.frozen])))
    events = _contacts(trial, settings)
    mounting = None
    if trial.imu is not None and not trial.has_base_pose:
        mounting = imu_mounting(model, config.topics.imu.frame, config.model.base_frame)
    full = preprocess(model, trial, events.left, events.right, torques=False, imu_mounting=mounting)
    kinematics = check_kinematics(model, full, events, names)
    _refuse(str(trial.source), kinematics.findings)
    return PreparedTrial(trial, full, events, (*trial.warnings, *contact_notes, *warning_texts(recording.findings),
                                               *warning_texts(kinematics.findings)), kinematics.walk)


def analyze_trial(source: str | Path | TrialData, robot_config: LoadedConfig, model: RobotModel,
                  settings: AnalysisSettings = AnalysisSettings(), given: TrialFacts = TrialFacts(),
                  trial_id: int | None = None) -> TrialResult:
    """Analyse one recording (path or `TrialData`) with a `robot_config.LoadedConfig` and its `RobotModel`.

    `given` are facts stated from outside (the user, the database); they win over the recording's own.
    `trial_id` (the database's trial, if it is one) is carried into the result.
    """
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
    t = full.t
    cycles, cycle_notes = _usable_cycles(gait_cycles(events), t, trial.gaps)
    curves = {name: np.stack([normalise(t, s, c.start, c.stop) for c in cycles]) if cycles else np.zeros((0, SAMPLES))
              for name, s in series.items()}
    recorded, notes = recording_facts(trial.meta)
    facts = with_level(given.over(recorded), settings, config.leg_length)
    thresholds = FallThresholds.from_config(config.fall_detection, settings.tilt_threshold_deg)
    finding, detected, walk_start = detect(t, full.q, events, ind.d_bc, len(cycles), facts.step_count, thresholds)
    verdict = decide(facts.outcome, detected, () if given.outcome else notes)
    walk = () if prepared.walk is None else check_walk(prepared.walk, verdict.outcome, verdict.source,
                                                        facts.step_count, facts.step_length)
    warnings = [*prepared.warnings, *cycle_notes, *verdict.warnings, *warning_texts(walk)]
    if not cycles and verdict.outcome != FALL:  # a fall's figures come from its fall cycle
        warnings.append("no complete gait cycle (TO_R to the next TO_R, first and last half-steps cropped): "
                        "no Table II figures for this recording")
    tipping, segment = None, None
    if verdict.outcome == FALL:
        tipping = finding.tipping_time if finding.fell else largest_lean_onset(t, base_tilt(full.q[:, 3:7]),
                                                                                walk_start, thresholds)
        segment = fall_segment(t, events, series, tipping) if tipping is not None else None
        if tipping is not None and not finding.fell:
            warnings.append(f"tipping time {tipping:.2f} s taken at the start of the largest lean")
    times = tuple(phase_times(t, c) for c in cycles)
    own = layout_of(list(times), "this trial")
    return TrialResult(
        source=str(trial.source), facts=facts, outcome=verdict.outcome,
        duration=float(t[-1] - t[0]), gait_events=events.gait_events(t),
        cycle_times=tuple((float(t[c.start]), float(t[c.stop])) for c in cycles),
        table2=tuple(agg.table2_row(series, c) for c in cycles), curves=curves,
        double_support=own.double_support if own else (), tipping_time=tipping,
        outcome_source=verdict.source, detected_outcome=detected.outcome, fall_detail=finding.detail,
        warnings=tuple(warnings), phase_times=times, fall_segment=segment, notes=trial.notes, trial_id=trial_id,
    )


def _usable_cycles(cycles: list[Cycle], t: np.ndarray, gaps: Sequence[Interval]) -> tuple[list[Cycle], list[str]]:
    """(the cycles clear of every gap, a warning when some were dropped for a gap)."""
    kept = [c for c in cycles if not overlaps((float(t[c.start]), float(t[c.stop])), gaps)]
    notes = []
    if len(kept) < len(cycles):
        notes.append(f"{len(cycles) - len(kept)} of {len(cycles)} gait cycles overlap a gap and are not used")
    return kept, notes


@lru_cache(maxsize=4)
def cached_model(config_ref: str, model_path: str | None = None) -> tuple[LoadedConfig, RobotModel]:
    """(`LoadedConfig`, `RobotModel`) of a robot config, loaded once per process; a model whose leg length is not
    the config's (`analysis.model_check.leg_length_problem`: another robot's model) is refused."""
    from analysis.model_check import leg_length_problem
    from robot_config import load_robot_config

    loaded = load_robot_config(config_ref)
    model = load_model(loaded, model_path)
    problem = leg_length_problem(loaded.config.leg_length, model, loaded.config.model.base_frame)
    if problem:
        raise ModelError(f"{model.source}: {problem} ({loaded.path})")
    return loaded, model


class WorkerDiedError(RuntimeError, I3saError):
    """A process of the pool died (killed, out of memory) while it ran a job that has no stand-in result."""


def _run_task(task: Callable[..., R], config_ref: str, model_path: str | None, job: J) -> R:
    loaded, model = cached_model(config_ref, model_path)
    return task(loaded, model, job)


def _job_name(job: object) -> str:
    if isinstance(job, TrialJob):
        return job.source
    return str(job[0]) if isinstance(job, tuple) and job else str(job)


def map_recordings(task: Callable[..., R], jobs: Sequence[J], config_ref: str, model_path: str | None = None,
                   workers: int | None = None, progress: Callable[[int, int], None] | None = None,
                   on_crash: Callable[[J], R] | None = None) -> list[R]:
    """`task(loaded, model, job)` for every job, in order, in parallel processes (`workers`, default: the usable
    cores; `task` a module-level function), one model load per process; raises the first job's error.

    A worker that dies takes the pool down with the jobs it held: the jobs left are run again one at a time, each
    in a fresh process, and the job whose own process dies gets `on_crash(job)` (without it: `WorkerDiedError`).
    """
    workers = min(workers or len(os.sched_getaffinity(0)), len(jobs))
    if workers <= 1:
        results: list[R] = []
        for done, job in enumerate(jobs, start=1):
            results.append(_run_task(task, config_ref, model_path, job))
            if progress:
                progress(done, len(jobs))
        return results
    finished: dict[int, R] = {}  # by job index; a job whose pool broke before it finished is missing
    done = 0
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(_run_task, task, config_ref, model_path, job) for job in jobs]
        for k, future in enumerate(futures):
            if not _broken(future):
                finished[k] = future.result()
                done += 1
                if progress:
                    progress(done, len(jobs))
    for k, job in enumerate(jobs):
        if k not in finished:
            finished[k] = _run_alone(task, config_ref, model_path, job, on_crash)
            done += 1
            if progress:
                progress(done, len(jobs))
    return [finished[k] for k in range(len(jobs))]


def _broken(future: Future[R]) -> bool:
    """Whether the future failed because its pool broke (a worker died), waiting for it to finish."""
    return isinstance(future.exception(), BrokenProcessPool)


def _run_alone(task: Callable[..., R], config_ref: str, model_path: str | None, job: J,
               on_crash: Callable[[J], R] | None) -> R:
    """One job in a process of its own, so that a process that dies on it names it."""
    with ProcessPoolExecutor(max_workers=1) as pool:
        future = pool.submit(_run_task, task, config_ref, model_path, job)
        if not _broken(future):
            return future.result()
    if on_crash is None:
        raise WorkerDiedError(f"{_job_name(job)}: the process working on it died (killed, or out of memory?)")
    return on_crash(job)


def died_on(job: object) -> Refusal:
    """The refusal of a recording whose analysis process died (an `on_crash` of `map_recordings`); a `TrialJob`'s
    with its trial id."""
    return Refusal(_job_name(job), f"{_job_name(job)}: the analysis process died on it (killed, or out of memory?)",
                   job.trial_id if isinstance(job, TrialJob) else None)


def analyze_job(loaded: LoadedConfig, model: RobotModel, job: TrialJob) -> TrialResult | Refusal:
    """One `TrialJob` analysed (a `map_recordings` task): its `TrialResult`, or the `Refusal` of a recording that
    cannot be analysed; either carries the job's trial id."""
    return attempt(job.source, lambda: analyze_trial(job.source, loaded, model, job.settings, job.facts,
                                                     job.trial_id), job.trial_id)


def same_recording(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name the same recording (compared resolved)."""
    return Path(a).expanduser().resolve() == Path(b).expanduser().resolve()


def stated_for(path: str | Path, outcomes: Mapping[str, str] | None) -> StatedOutcome | None:
    """The user's outcome for `path` from a {path: outcome} mapping (paths compared resolved), None if not given."""
    for given, outcome in (outcomes or {}).items():
        if same_recording(given, path):
            return StatedOutcome(outcome, SOURCE_USER)
    return None


@dataclass(frozen=True)
class Analysed:
    """What `analyze_recordings` made of many recordings: the trials analysed (in the given order, refused ones
    left out), their levels, and the recordings refused with their reasons."""

    trials: list[TrialResult]
    levels: list[LevelResult]
    refused: list[Refusal]


def analyze_recordings(paths: Sequence[str | Path], config_ref: str, model_path: str | None = None,
                       settings: AnalysisSettings = AnalysisSettings(), workers: int | None = None,
                       progress: Callable[[int, int], None] | None = None,
                       facts: Sequence[TrialFacts] | None = None) -> Analysed:
    """Analyse many recordings in parallel processes (`map_recordings`) and group them by level.

    `facts` (one per path) are what is stated about each trial from outside (the user, the database); they win
    over the recording's. A recording that cannot be analysed is refused (`analysis.refusals`) and the others go
    on; a robot config or model that cannot be loaded raises (it would fail them all).
    """
    given = list(facts) if facts is not None else [TrialFacts()] * len(paths)
    if len(given) != len(paths):
        raise ValueError(f"{len(given)} sets of trial facts for {len(paths)} recordings")
    jobs = [TrialJob(str(p), f, settings) for p, f in zip(paths, given, strict=True)]
    results = map_recordings(analyze_job, jobs, str(config_ref), None if model_path is None else str(model_path),
                             workers, progress, on_crash=died_on)
    trials = [r for r in results if isinstance(r, TrialResult)]
    return Analysed(trials, analyze_levels(trials), [r for r in results if isinstance(r, Refusal)])


def analyze_paths(paths: Sequence[str | Path], config_ref: str, model_path: str | None = None,
                  settings: AnalysisSettings = AnalysisSettings(), workers: int | None = None,
                  progress: Callable[[int, int], None] | None = None,
                  facts: Sequence[TrialFacts] | None = None) -> tuple[list[TrialResult], list[LevelResult]]:
    """`analyze_recordings` where any refusal ends the call: (trials, levels), or `RecordingRefused` for the first
    refused recording (its message names it)."""
    analysed = analyze_recordings(paths, config_ref, model_path, settings, workers, progress, facts)
    if analysed.refused:
        raise RecordingRefused(analysed.refused[0].reason)
    return analysed.trials, analysed.levels
