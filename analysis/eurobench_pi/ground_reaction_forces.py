"""`ground_reaction_forces_aggregated_*`: the norm of the friction and tipping ratios (eb_hum_bench `grf.py`).

Per sample the 4-vector (|F_x|/F_z, |F_y|/F_z, |M_x|/F_z, |M_y|/F_z) of the stance foot, summed over both feet in
double support, and its Euclidean norm; `all`: [mean, SD] over the kept samples, per phase: [mean, SD] over steps
of the step mean. In double support the reference's contacts carry the left force as force and the right force
as moment (`cop`), so its DS vector is 2·(|F_l,x|, |F_l,y|, |F_r,x|, |F_r,y|)/F_l,z; this mode matches it.
"""

from __future__ import annotations

import numpy as np

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.documents import PiDocument, vector
from analysis.eurobench_pi.run_inputs import RunInputs
from analysis.phases import Phase

NAME = "ground_reaction_forces"
NEEDS = ("ftl", "ftr")


def ratios(force: np.ndarray, moment: np.ndarray) -> np.ndarray:
    """(n, 4) |F_x|/F_z, |F_y|/F_z, |M_x|/F_z, |M_y|/F_z."""
    share: np.ndarray = np.abs(np.column_stack([force[:, :2], moment[:, :2]])) / force[:, 2:3]
    return share


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 5 GRF files."""
    phase = run.split.phase
    left, right = run.left, run.right
    per_sample = np.where((phase == Phase.SS_L)[:, None], ratios(left.force, left.torque),
                          ratios(right.force, right.torque))
    ds = ~np.isin(phase, (Phase.SS_L, Phase.SS_R))
    per_sample[ds] = 2.0 * ratios(left.force, right.force)[ds]
    norm = np.linalg.norm(per_sample, axis=1)
    out = {f"{NAME}_aggregated_all": vector(st.whole(norm))}
    for key, steps in run.split.steps.items():
        out[f"{NAME}_aggregated_{key}"] = vector(st.step_mean(norm, steps))
    return out
