"""One run as the reference PI sees it: its files read, split into phases and steps, the model evaluated.

`RunFiles` names the inputs of either call form (the run's own files as a `csv_folder.TrialFiles`); `load_run`
reads them (`analysis.sources.csv_folder`, the model by `analysis.model` from a Lua or URDF file with robot.yaml's
soles), splits the run (`gait_split`) and evaluates the model on the kept samples (`samples`). Everything
downstream sees only the kept samples.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import numpy as np

from analysis.eurobench_pi.gait_split import GaitSplit, split
from analysis.eurobench_pi.robot_yaml import ReferenceRobot, read_robot_yaml
from analysis.eurobench_pi.samples import ModelSamples, model_samples
from analysis.model import RobotModel, eb_hum_bench_soles, load_robot_model
from analysis.sources.csv_folder import TrialFiles, columns, on_time_base, read_table, read_trial_files
from analysis.sources.errors import SourceError
from analysis.trial_data import Wrench

T = TypeVar("T")

OPTIONAL = ("vel", "acc", "trq", "ftl", "ftr")


@dataclass(frozen=True)
class RunFiles:
    """The reference's inputs: robot.yaml, the model and the run's files (pos.csv and gaitEvents.yaml required)."""

    conf: Path
    model: Path
    run: TrialFiles


@dataclass(frozen=True)
class RunInputs:
    """The kept samples of a run: split, model quantities, foot wrenches as recorded, raw free-flyer forces."""

    reference: ReferenceRobot
    robot: RobotModel
    split: GaitSplit
    samples: ModelSamples
    left: Wrench
    right: Wrench
    residual: np.ndarray | None  # (n, 6) trq.csv's free-flyer columns, as written
    provided: frozenset[str]
    corners: tuple[np.ndarray, np.ndarray]  # left, right sole corners (k, 3) in the foot-link frames (robot.yaml)


def needed(value: T | None, what: str) -> T:
    """An input a family reads only where it is given (`run.pi_documents` checks each family's `NEEDS`)."""
    if value is None:
        raise ValueError(f"{what} missing: a PI family ran without the input it needs")
    return value


def _kept(wrench: Wrench, keep: slice) -> Wrench:
    return Wrench(wrench.force[keep], wrench.torque[keep])


def free_flyer_forces(path: Path, names: tuple[str, ...], t: np.ndarray) -> np.ndarray:
    """The named free-flyer columns of trq.csv on the pos.csv time base, untransformed."""
    header, data = read_table(path)
    return on_time_base(t, data[:, header.index("time")], columns(path, header, data, names))


def load_run(files: RunFiles) -> RunInputs:
    """Read, split and evaluate one run; bad input raises a `SourceError`/`ModelError` naming the file."""
    given = files.run
    if given.gait_events is None:
        raise SourceError(given.pos.parent, "no gait events file given (the reference PI needs gaitEvents.yaml)")
    for label, path in (("robot file", files.conf), ("model", files.model), ("gait events", given.gait_events)):
        if not Path(path).is_file():
            raise SourceError(path, f"{label} not found")
    for kind in ("pos", *OPTIONAL):
        path = getattr(given, kind)
        if path is not None and not Path(path).is_file():
            raise SourceError(path, f"{kind} file not found")
    reference = read_robot_yaml(files.conf)
    soles = eb_hum_bench_soles(files.conf)
    robot = load_robot_model(files.model, *soles)
    trial = read_trial_files(given, robot.joint_names)
    if not trial.has_base_pose:
        raise SourceError(given.pos, "no free-flyer columns (base_link_tx..rx): the reference PI needs the base pose")
    if trial.gait_events is None:
        raise SourceError(given.gait_events, "no gait events read (the reference PI needs gaitEvents.yaml)")
    gait = split(trial.t, trial.gait_events, str(given.gait_events))
    keep = gait.keep
    v = trial.v[keep] if trial.v is not None else None
    a = trial.a[keep] if trial.a is not None else None
    samples = model_samples(robot, reference.torso, trial.q[keep], v, a, gait.phase)
    residual = None
    if given.trq is not None:
        residual = free_flyer_forces(given.trq, reference.base_columns, trial.t)[keep]
    provided = frozenset(kind for kind in OPTIONAL if getattr(given, kind) is not None)
    corners = (np.asarray(soles[0].corners, dtype=float), np.asarray(soles[1].corners, dtype=float))
    return RunInputs(reference, robot, gait, samples, _kept(trial.left, keep), _kept(trial.right, keep), residual,
                     provided, corners)
