"""`vertical_impact_maximum_aggregated_*`: the vertical ground force (eb_hum_bench `impact.py`), N.

Per sample the stance foot's F_z — in double support the reference adds the left F_z to itself (its contacts
both carry the left force, `cop`), and this mode matches it. `all`: [mean, SD] of the per-sample force over the
kept samples (not of a maximum, despite the name); per phase: [mean, SD] over steps of the step maximum.
"""

from __future__ import annotations

import numpy as np

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.documents import PiDocument, vector
from analysis.eurobench_pi.run_inputs import RunInputs
from analysis.phases import Phase

NAME = "vertical_impact"
NEEDS = ("ftl", "ftr")


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 5 impact files."""
    phase = run.split.phase
    fz_left, fz_right = run.left.force[:, 2], run.right.force[:, 2]
    fz = np.where(phase == Phase.SS_L, fz_left, np.where(phase == Phase.SS_R, fz_right, 2.0 * fz_left))
    out = {f"{NAME}_maximum_aggregated_all": vector(st.mean_sd(fz))}
    for key, steps in run.split.steps.items():
        out[f"{NAME}_maximum_aggregated_{key}"] = vector(st.step_max(fz, steps))
    return out
