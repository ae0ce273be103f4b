"""`center_of_pressure_*`: the reference's CoP (eb_hum_bench `cop.py`) and its distance to the base of support.

The CSV wrench is read as world-aligned and acting at the sole point (`sole_pos`): one foot gives
(p_x − M_y/F_z, p_y + M_x/F_z). In double support the reference is wrong twice and this mode matches it: both
feet's contacts carry the *left* force as force and the *right force* as moment (`create_contacts`), and the y
term uses the left sole point for both feet, so its DS CoP is (x̄ − F_r,y/F_l,z, p_l,y + F_r,x/F_l,z) with x̄ the
mean of the sole points' x — far outside the feet (docs/eurobench-pi.md).
"""

from __future__ import annotations

import numpy as np

from analysis.cop import wrench_cop
from analysis.eurobench_pi import bos_distance
from analysis.eurobench_pi.documents import PiDocument
from analysis.eurobench_pi.run_inputs import RunInputs
from analysis.phases import Phase

NAME = "center_of_pressure"
NEEDS = ("ftl", "ftr")


def reference_cop(run: RunInputs) -> np.ndarray:
    """(n, 3) the reference's CoP per kept sample, on the stance sole's height (right sole's in DS)."""
    phase = run.split.phase
    left_sole, right_sole = run.samples.kin.sole_position
    cop = np.empty((phase.size, 3))
    for code, sole, wrench in ((Phase.SS_L, left_sole, run.left), (Phase.SS_R, right_sole, run.right)):
        mask = phase == code
        cop[mask, :2] = wrench_cop(wrench.force[mask], wrench.torque[mask], sole[mask])
        cop[mask, 2] = sole[mask, 2]
    ds = ~np.isin(phase, (Phase.SS_L, Phase.SS_R))
    point = np.column_stack([0.5 * (left_sole[:, 0] + right_sole[:, 0]), left_sole[:, 1]])[ds]
    cop[ds, :2] = wrench_cop(run.left.force[ds], run.right.force[ds], point)
    cop[ds, 2] = right_sole[ds, 2]
    return cop


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 15 CoP files."""
    return bos_distance.documents(NAME, bos_distance.distances(run, reference_cop(run)), run)
