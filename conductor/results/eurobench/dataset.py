"""`export_session(store, session, out)`: a stored session as an EUROBENCH dataset plus the reference PI's inputs.

Layout under `out` (conditions Y = the session's levels in ascending step size, runs Z = the level's analysed
trials in order; fall trials included, see `index.yaml`):
- `cond_Y_run_Z_jointStates.csv`, `cond_Y_run_Z_wrench_left.csv`, `cond_Y_run_Z_wrench_right.csv`,
  `cond_Y_run_Z_com.csv`, `cond_Y_run_Z_angularMomentum.csv`, `cond_Y_run_Z_gaitEvents.yaml`;
- `condition_Y.yaml` (step_length, step_duration, step_amount/step_count, ...), `robot_info.yaml` + the model
  (`robot_info.urdf` or `.lua`), `index.yaml` (which trial each run is, its outcome and bag; the frame: z up,
  x walking direction; the units);
- `pi/cond_Y_run_Z/<indicator>.yaml` (per gait cycle; a fall run's last cycle up to tipping appended as
  `fall_up_to_tipping`) and `pi/cond_Y/<indicator>.yaml` ([mean, sd] over the level's successful cycles) from
  the session's latest analysis, without holes: a value that does not exist is left out and an empty file is
  not written (a level without successful trials gets no level file);
- `eb_hum_bench/robot.yaml`, the model as `robot_model.lua` (the protocol's `input_files` name), and
  `eb_hum_bench/cond_Y_run_Z/{pos,vel,acc,trq,ftl,ftr}.csv` +
  `gaitEvents.yaml`: the input layout of the EUROBENCH reference code (and of `i3sa analyze`);
- with `pi=True`, `eb_hum_bench/cond_Y_run_Z/pi/`: the reference PI's files of the run under its protocol names
  (`run_i3sa` over the run's reference inputs), for a PI manager.

Every CSV is on the time base `settings.rate` (Hz, `index.yaml` `rate_hz`; the analysis' 200 Hz by default, so
the files analyse to the stored figures). `index.yaml` names, per run, the columns that are derived rather than
recorded and how (`provenance.derived_columns`).

A trial whose recording is missing or refused (`analysis.refusals`) is left out (the runs are numbered without
it) and listed under `refused` in `index.yaml` with why; the others are exported. Each run is written in a staging folder of its own
and moved to its `cond_Y_run_Z` names once every run is done, and the whole dataset is built beside `out` and
renamed into place at the end (`output_dir`): an export that fails leaves nothing behind.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from analysis.gait_events import write_gait_events
from analysis.names import TABLE2_KEYS
from analysis.number_format import tidy
from analysis.pi_export import level_pi, trial_pi_values, write_pi
from analysis.pipeline import AnalysisSettings, died_on, load_model, map_recordings
from analysis.ratios import percent_text, ratio_key
from analysis.refusals import Refusal, attempt
from conductor.results.analysis_service import robot_config_ref, trial_inputs
from conductor.results.eurobench.csv_files import eurobench_tables, reference_tables
from conductor.results.eurobench.lua_writer import lua_model_text
from conductor.results.eurobench.output_dir import check_output, whole_directory
from conductor.results.eurobench.robot_files import FRAME, UNITS, reference_robot_yaml, robot_info_yaml
from conductor.results.eurobench.trial_series import trial_series
from conductor.results.queries import load_session
from conductor.results.session_analysis import latest_run, stored_levels, stored_trials
from i3sa_errors import I3saError
from robot_config import load_robot_config

if TYPE_CHECKING:
    from analysis.model import RobotModel
    from conductor.results.analysis_service import TrialInput
    from db.models import AnalysisResult, AnalysisRun, Session
    from db.store import Store
    from robot_config.loader import LoadedConfig

REFERENCE_DIR = "eb_hum_bench"
REFERENCE_MODEL = "robot_model.lua"  # the name the EUROBENCH I3SA protocol's input_files give the model
STAGED = "run"  # the prefix of a run's files in its staging folder, until its cond_Y_run_Z is known
STAGING = ".staging"
PI_FOLDER = "pi"  # eb_hum_bench/cond_Y_run_Z/pi/: the reference PI's files of the run (`--pi`)


class ExportError(RuntimeError, I3saError):
    """The session cannot be exported (unknown, nothing recorded, recordings missing)."""


@dataclass(frozen=True)
class ExportedRun:
    """One exported trial: its condition and run numbers and where its files went."""

    condition: int
    run: int
    trial_id: int
    ratio: float
    outcome: str
    reference_folder: Path


@dataclass(frozen=True)
class Export:
    """What `export_session` wrote, and the trials it left out (`trial N (outcome at X %): why`)."""

    session_id: str
    out: Path
    runs: tuple[ExportedRun, ...]
    analysis_version: str | None
    files: int
    left_out: tuple[str, ...] = ()


def _yaml(path: Path, doc: object, flow: bool | None = None) -> None:
    """YAML `key: value` lines (`flow` None: lists of scalars inline, as in the EUROBENCH examples); floats at
    9 significant digits (`analysis.number_format`), so `0.11` is not written `0.11000000000000001`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(tidy(doc), default_flow_style=flow, sort_keys=False))


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def condition_doc(trial: TrialInput, leg_length: float, distance: float | None) -> dict[str, float]:
    """`condition_Y.yaml`: the controlled variables of a level (m, s, count)."""
    doc = {"step_length": float(trial.step_length), "step_duration": float(trial.step_time),
           "step_amount": int(trial.step_count), "step_count": int(trial.step_count),
           "step_length_ratio": float(trial.ratio), "leg_length": float(leg_length)}
    if distance is not None:
        doc["distance"] = float(distance)
    return doc


def _model_files(loaded: LoadedConfig, robot: RobotModel) -> dict[str, str | Path]:
    """Model files to ship: the config's own model, plus an RBDL Lua twin for the reference when it is a URDF."""
    path = Path(loaded.model_path)
    files: dict[str, str | Path] = {f"robot_info{path.suffix}": path}
    if path.suffix == ".lua":
        files["reference"] = path
    else:
        text = lua_model_text(robot)
        if text is not None:
            files["reference_lua"] = text
    return files


@dataclass(frozen=True)
class RunJob:
    """One run to write (a `map_recordings` job): its recording, its staging folder, the settings, and the
    reference robot files (robot.yaml, model) when its PI files are wanted too (`--pi`)."""

    recording: str
    folder: str
    settings: AnalysisSettings
    pi_robot: tuple[str, str] | None = None


@dataclass(frozen=True)
class WrittenRun:
    """What a run's worker wrote: how many files, and which of its columns are derived (`provenance`)."""

    files: int
    derived: dict[str, dict[str, str]]


def export_run(loaded: LoadedConfig, robot: RobotModel, job: RunJob) -> WrittenRun | Refusal:
    """Write one run's files under the prefix `STAGED` in its staging folder; returns what it wrote, or the
    recording's `Refusal`."""
    return attempt(job.recording, lambda: _write_run(loaded, robot, job))


def _write_run(loaded: LoadedConfig, robot: RobotModel, job: RunJob) -> WrittenRun:
    out = Path(job.folder)
    series = trial_series(loaded, robot, Path(job.recording), job.settings)
    files = 0
    for name, text in eurobench_tables(STAGED, series).items():
        _write(out / name, text)
        files += 1
    write_gait_events(series.gait_events, out / f"{STAGED}_gaitEvents.yaml")
    folder = out / REFERENCE_DIR / STAGED
    for name, text in reference_tables(series).items():
        _write(folder / name, text)
        files += 1
    write_gait_events(series.gait_events, folder / "gaitEvents.yaml")
    if job.pi_robot is not None:
        files += len(_write_reference_pis(*job.pi_robot, folder))
    return WrittenRun(files + 2, series.derived)


def _write_reference_pis(conf: str, model: str, folder: Path) -> list[Path]:
    """The reference PI's files of one run (`run_i3sa`, its protocol names) in `folder/PI_FOLDER`, computed from
    the run's reference inputs in `folder` and the reference robot files `conf` (robot.yaml) and `model`."""
    from analysis.eurobench_pi.run import run_i3sa
    from analysis.eurobench_pi.run_inputs import RunFiles
    from analysis.sources.csv_folder import TrialFiles

    run = TrialFiles(**{name: folder / f"{name}.csv" for name in ("pos", "vel", "acc", "trq", "ftl", "ftr")},
                     gait_events=folder / "gaitEvents.yaml")
    written, _skipped = run_i3sa(RunFiles(conf=Path(conf), model=Path(model), run=run), folder / PI_FOLDER)
    return written


def _place_run(staged: Path, out: Path, prefix: str) -> None:
    """Move a run's files from its staging folder to their `prefix` (`cond_Y_run_Z`) names under `out`."""
    for path in staged.iterdir():
        if path.is_file():
            path.rename(out / f"{prefix}{path.name[len(STAGED):]}")
    (staged / REFERENCE_DIR / STAGED).rename(out / REFERENCE_DIR / prefix)


def _left_out(trial: TrialInput, why: str) -> str:
    return f"trial {trial.trial_id} ({trial.outcome} at {percent_text(trial.ratio)} %): {why}"


def export_session(store: Store, session_text: str, out: Path, *, settings: AnalysisSettings = AnalysisSettings(),
                   workers: int | None = None, progress: Callable[[int, int], None] | None = None,
                   pi: bool = False) -> Export:
    """Write the dataset of a session (module docstring) into `out`; returns what was written.

    Runs are written in the pipeline's parallel processes (`analysis.pipeline.map_recordings`; `workers`,
    default: the usable cores), with the reference PI's files of each run when `pi`. Raises `ExportError` (and leaves nothing) when no trial can be exported.
    """
    try:
        session = load_session(store, session_text)
    except LookupError as exc:
        raise ExportError(str(exc.args[0])) from None
    trials = trial_inputs(session)
    if not trials:
        raise ExportError(f"session {session.id} has no successful or fall trial with a recording to export")
    unusable = check_output(Path(out))
    if unusable:
        raise ExportError(unusable)
    loaded = load_robot_config(robot_config_ref(session))
    robot = load_model(loaded)
    analysis_run = latest_run(store.analysis_runs(session.id))
    with whole_directory(Path(out)) as partial:
        runs, left_out, files = _write_dataset(session, trials, loaded, robot, partial, Path(out), settings, workers,
                                               progress, analysis_run, pi)
    return Export(session.id, Path(out), runs, analysis_run.version if analysis_run else None, files, left_out)


def _write_robot_files(out: Path, loaded: LoadedConfig, robot: RobotModel) -> tuple[int, tuple[str, str]]:
    """`robot_info.yaml` and the model, the reference's `robot.yaml` and model; returns how many files, and the
    paths of the reference's two."""
    config = loaded.config
    ref = out / REFERENCE_DIR
    ref.mkdir(parents=True, exist_ok=True)
    files = 0
    models = _model_files(loaded, robot)
    for name, source in models.items():
        if name.startswith("robot_info"):
            shutil.copyfile(source, out / name)
            files += 1
    if "reference" in models:
        ref_model = REFERENCE_MODEL
        shutil.copyfile(models["reference"], ref / ref_model)
    elif "reference_lua" in models:
        ref_model = REFERENCE_MODEL
        _write(ref / ref_model, str(models["reference_lua"]))
    else:
        ref_model = f"robot_model{Path(loaded.model_path).suffix}"
        shutil.copyfile(loaded.model_path, ref / ref_model)
    _yaml(ref / "robot.yaml", reference_robot_yaml(config.name, robot, config.leg_length, config.mass, ref_model))
    _yaml(out / "robot_info.yaml", robot_info_yaml(config.name, robot, config.leg_length, config.mass,
                                                   f"robot_info{Path(loaded.model_path).suffix}"))
    return files + 3, (str(ref / "robot.yaml"), str(ref / ref_model))


def _died(job: RunJob) -> Refusal:
    """The refusal of a run whose export process died (`map_recordings`' `on_crash`)."""
    return died_on(job.recording)


def _write_dataset(session: Session, trials: list[TrialInput], loaded: LoadedConfig, robot: RobotModel, out: Path,
                   final: Path, settings: AnalysisSettings, workers: int | None,
                   progress: Callable[[int, int], None] | None, analysis_run: AnalysisRun | None,
                   pi: bool) -> tuple[tuple[ExportedRun, ...], tuple[str, ...], int]:
    """Write the whole dataset into `out`, the temporary directory that becomes `final`: (runs, trials left out,
    files)."""
    config = loaded.config
    files, reference_robot = _write_robot_files(out, loaded, robot)
    present = [t for t in trials if t.bag_path.exists()]
    refused = {t.trial_id: f"recording missing: {t.bag_path}" for t in trials if not t.bag_path.exists()}
    staging = out / STAGING
    jobs = [RunJob(str(t.bag_path), str(staging / str(t.trial_id)), settings, reference_robot if pi else None)
            for t in present]
    written = map_recordings(export_run, jobs, str(loaded.path), workers=workers, progress=progress,
                             on_crash=_died)
    refused.update({t.trial_id: r.reason for t, r in zip(present, written, strict=True) if isinstance(r, Refusal)})
    exported = [(t, n) for t, n in zip(present, written, strict=True) if not isinstance(n, Refusal)]
    if not exported:
        raise ExportError(f"session {session.id}: no trial could be exported: "
                          + "; ".join(_left_out(t, refused[t.trial_id]) for t in trials))

    ratios = sorted({ratio_key(t.ratio) for t, _ in exported})
    condition_of = {r: i + 1 for i, r in enumerate(ratios)}
    runs: list[ExportedRun] = []
    run_counter: dict[int, int] = {}
    derived: dict[int, dict[str, dict[str, str]]] = {}
    for trial, done in exported:
        cond = condition_of[ratio_key(trial.ratio)]
        run = run_counter[cond] = run_counter.get(cond, 0) + 1
        prefix = f"cond_{cond}_run_{run}"
        _place_run(staging / str(trial.trial_id), out, prefix)
        files += done.files
        derived[trial.trial_id] = done.derived
        if run == 1:
            _yaml(out / f"condition_{cond}.yaml", condition_doc(trial, config.leg_length, config.protocol.distance),
                  flow=False)
            files += 1
        runs.append(ExportedRun(cond, run, trial.trial_id, trial.ratio, trial.outcome, final / REFERENCE_DIR / prefix))
    shutil.rmtree(staging)

    version, tipping = None, {}
    if analysis_run is not None:
        version = analysis_run.version
        files += _write_pis(out, runs, analysis_run.results, condition_of)
        tipping = {t.trial_id: t.tipping_time for t in stored_trials(analysis_run.results)}
    bags = {t.trial_id: str(t.bag_path) for t in trials}
    _yaml(out / "index.yaml", {
        "session": session.id, "robot": config.name, "operator": session.operator, "analysis_version": version,
        "frame": FRAME, "units": UNITS, "rate_hz": settings.rate,
        "reference_pi": f"{REFERENCE_DIR}/cond_Y_run_Z/{PI_FOLDER}/" if pi else None,
        "runs": [{"condition": r.condition, "run": r.run, "trial_id": r.trial_id, "ratio": r.ratio,
                  "outcome": r.outcome, "tipping_time": tipping.get(r.trial_id), "bag": bags[r.trial_id],
                  "derived": derived[r.trial_id]}
                 for r in runs],
        "refused": [{"trial_id": t.trial_id, "ratio": t.ratio, "outcome": t.outcome, "bag": bags[t.trial_id],
                     "reason": refused[t.trial_id]} for t in trials if t.trial_id in refused],
    })
    left_out = tuple(_left_out(t, refused[t.trial_id]) for t in trials if t.trial_id in refused)
    return tuple(runs), left_out, files + 1


def _write_pis(out: Path, runs: list[ExportedRun], results: Iterable[AnalysisResult],
               condition_of: dict[float, int]) -> int:
    """One PI YAML per Table II indicator and trial (per-cycle vector, a fall's last cycle up to tipping
    appended) and per condition ([mean, sd]); files with nothing to hold are not written."""
    count = 0
    by_trial = {t.trial_id: t for t in stored_trials(results)}
    levels = stored_levels(results)
    falls = {lv.fall.trial_id: lv.fall.table2 for lv in levels if lv.fall is not None}
    for r in runs:
        stored = by_trial.get(r.trial_id)
        if stored is None:
            continue
        for key in TABLE2_KEYS:
            doc = trial_pi_values(stored.per_cycle.get(key, ()), falls[r.trial_id].get(key)
                                  if r.trial_id in falls else None)
            if doc is not None:
                write_pi(out / "pi" / f"cond_{r.condition}_run_{r.run}" / f"{key}.yaml", doc)
                count += 1
    for level in levels:
        cond = condition_of.get(ratio_key(level.ratio))
        if cond is None or not level.cycles:
            continue
        for key, (mean, sd) in level.table2.items():
            doc = level_pi(mean, sd)
            if doc is not None:
                write_pi(out / "pi" / f"cond_{cond}" / f"{key}.yaml", doc)
                count += 1
    return count
