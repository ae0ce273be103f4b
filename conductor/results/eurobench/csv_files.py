"""The CSV files of an export, as text: EUROBENCH pre-processed types and the reference PI's input files.

EUROBENCH rules (eurobench.md §1.1–1.2): `;` separator, a header row of labels, a `time` column (s, one time
reference for every file of a run), no empty column, SI units. Values are written at 9 significant digits (`analysis.number_format`: the
data's precision; the export round trip stays within 1e-6).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from analysis.base_coordinates import BASE_COLUMNS
from analysis.number_format import cell
from analysis.trial_data import Wrench
from conductor.results.eurobench.trial_series import TrialSeries

SEPARATOR = ";"
WRENCH_HEADER = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")


def table(header: Sequence[str], t: np.ndarray, block: np.ndarray) -> str:
    """A time-stamped CSV: `time` then `header`, one row per sample of `t`; refuses empty (NaN-only) columns."""
    block = np.asarray(block, dtype=float).reshape(len(t), -1)
    if block.shape[1] != len(header):
        raise ValueError(f"{len(header)} labels for {block.shape[1]} columns")
    empty = [name for name, col in zip(header, block.T, strict=True) if not np.isfinite(col).any()]
    if empty:
        raise ValueError(f"columns without data must be dropped, not written: {', '.join(empty)}")
    lines = [SEPARATOR.join(("time", *header))]
    for row in np.column_stack([np.asarray(t, dtype=float), block]).tolist():
        lines.append(SEPARATOR.join(map(cell, row)))
    return "\n".join(lines) + "\n"


def joint_states(s: TrialSeries) -> str:
    """`jointStates`: `<joint>_pos; <joint>_vel; <joint>_acc` per joint (rad, rad/s, rad/s²)."""
    header = [f"{j}_{kind}" for j in s.joint_names for kind in ("pos", "vel", "acc")]
    block = np.stack([s.q, s.v, s.a], axis=2).reshape(len(s.t), -1)
    return table(header, s.t, block)


def wrench(t: np.ndarray, w: Wrench) -> str:
    """`wrench`: force (N) and torque (N m)."""
    return table(WRENCH_HEADER, t, np.hstack([w.force, w.torque]))


def com(s: TrialSeries) -> str:
    """`com`: position and velocity (m, m/s) in world axes; the acceleration is not measured, so it is dropped."""
    return table(("x", "y", "z", "vel_x", "vel_y", "vel_z"), s.t, np.hstack([s.com, s.vcom]))


def angular_momentum(s: TrialSeries) -> str:
    """`angularMomentum`: whole-body angular momentum about the CoM, world axes (J s)."""
    return table(("x", "y", "z"), s.t, s.h_com)


def reference_tables(s: TrialSeries) -> dict[str, str]:
    """The eb_hum_bench input files: `pos/vel/acc/trq.csv` (RBDL base + joints) and `ftl/ftr.csv` (sole, world axes)."""
    header = (*BASE_COLUMNS, *s.joint_names)
    return {
        "pos.csv": table(header, s.t, np.hstack([s.base, s.q])),
        "vel.csv": table(header, s.t, np.hstack([s.base_rates, s.v])),
        "acc.csv": table(header, s.t, np.hstack([s.base_accelerations, s.a])),
        "trq.csv": table(header, s.t, np.hstack([s.base_forces, s.tau])),
        "ftl.csv": wrench(s.t, s.left_sole),
        "ftr.csv": wrench(s.t, s.right_sole),
    }


def eurobench_tables(prefix: str, s: TrialSeries) -> dict[str, str]:
    """The EUROBENCH pre-processed files of one run, named `<prefix>_<type>.csv` (prefix `cond_Y_run_Z`)."""
    return {
        f"{prefix}_jointStates.csv": joint_states(s),
        f"{prefix}_wrench_left.csv": wrench(s.t, s.left_measured),
        f"{prefix}_wrench_right.csv": wrench(s.t, s.right_measured),
        f"{prefix}_com.csv": com(s),
        f"{prefix}_angularMomentum.csv": angular_momentum(s),
    }
