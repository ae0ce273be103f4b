"""One recording made ready for export: the arrays the analysis works on, in the forms the EUROBENCH files want.

`trial_series()` reads and completes the recording with `analysis.pipeline.prepare_trial`, the same first steps
as `analyze_trial` (resampling rate, contact detection, preprocessing), so the exported files analyse to the
same figures.
It adds what only the export needs: accelerations and torques (inverse dynamics where not recorded), the RBDL
base coordinates, the foot wrenches moved to each sole centre in world axes (what the reference PI reads), and
the CoM and centroidal angular momentum.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from analysis.gait_events import GaitEvents
from analysis.indicators import kinematic_samples
from analysis.model import RobotModel
from analysis.pipeline import AnalysisSettings, prepare_trial, wrench_convention
from analysis.preprocess import preprocess
from analysis.trial_data import Wrench
from conductor.results.eurobench import base_coordinates as rbdl
from conductor.results.eurobench.provenance import derived_columns

if TYPE_CHECKING:
    from robot_config.loader import LoadedConfig


@dataclass(frozen=True)
class TrialSeries:
    """Export arrays of one trial on its analysis time base `t` (s from the trial start), SI units.

    `base_*` are the RBDL base coordinates (tx, ty, tz, rz, ry, rx), their rates, accelerations and forces;
    `q/v/a/tau` the joints (model order, `joint_names`). `*_measured` wrenches are as recorded (sensor frame,
    about the sensor); `*_sole` are (force, torque) in world axes about the sole centre. `com`, `vcom` (m, m/s)
    and `h_com` (centroidal angular momentum, J s) are in world axes. `derived`: per exported file type, the
    column groups not recorded and how they were made (`provenance.derived_columns`).
    """

    t: np.ndarray
    joint_names: tuple[str, ...]
    base: np.ndarray
    base_rates: np.ndarray
    base_accelerations: np.ndarray
    base_forces: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    left_measured: Wrench
    right_measured: Wrench
    left_sole: Wrench
    right_sole: Wrench
    com: np.ndarray
    vcom: np.ndarray
    h_com: np.ndarray
    gait_events: GaitEvents
    derived: dict[str, dict[str, str]]


def wrench_at_sole(w: Wrench, rot: np.ndarray, pos: np.ndarray, sole_pos: np.ndarray) -> Wrench:
    """A wrench measured in a frame (rotation `rot`, origin `pos`, per sample) as world axes about `sole_pos`."""
    force = np.einsum("nij,nj->ni", rot, w.force)
    torque = np.einsum("nij,nj->ni", rot, w.torque) + np.cross(pos - sole_pos, force)
    return Wrench(force=force, torque=torque)


def trial_series(loaded: LoadedConfig, model: RobotModel, path: str | Path,
                 settings: AnalysisSettings = AnalysisSettings()) -> TrialSeries:
    """Read and complete one recording (bag or CSV folder) for export (module docstring)."""
    prepared = prepare_trial(path, loaded, model, settings)
    trial, full, events = prepared.raw, prepared.full, prepared.events
    dyn = preprocess(model, full, events.left, events.right, torques=True)
    v, a, tau = full.v, dyn.a, dyn.tau
    assert v is not None and a is not None and tau is not None, "preprocess(torques=True) fills v, a and tau"
    conv = wrench_convention(loaded, model, prepared.csv)
    kin = kinematic_samples(model, full.q, v, conv)
    base = rbdl.coordinates(full.q[:, :7])
    base_rates = rbdl.rates(base, v[:, :6])
    sole_l, sole_r = kin.sole_position[0], kin.sole_position[1]
    return TrialSeries(
        t=full.t, joint_names=tuple(full.joint_names), base=base, base_rates=base_rates,
        base_accelerations=rbdl.accelerations(base, base_rates, v[:, :6], a[:, :6]),
        base_forces=rbdl.generalized_forces(base, tau[:, :6]),
        q=full.q[:, 7:], v=v[:, 6:], a=a[:, 6:], tau=tau[:, 6:],
        left_measured=trial.left, right_measured=trial.right,
        left_sole=wrench_at_sole(trial.left, kin.wrench_rotation[0], kin.wrench_position[0], sole_l),
        right_sole=wrench_at_sole(trial.right, kin.wrench_rotation[1], kin.wrench_position[1], sole_r),
        com=kin.com, vcom=kin.vcom, h_com=kin.h_com, gait_events=events.gait_events(full.t),
        derived=derived_columns(trial),
    )
