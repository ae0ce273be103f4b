"""`residual_forces_<phase>`: the free-flyer's generalized forces in trq.csv (eb_hum_bench `res_forces.py`).

For each of robot.yaml's six `base_link` columns, as written in trq.csv (the emulated base's coordinates, not a
wrench): [mean, SD] over steps of the step mean of its absolute value; a 6×2 nesting per phase, no `all` file.
"""

from __future__ import annotations

import numpy as np

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.documents import PiDocument, vector
from analysis.eurobench_pi.run_inputs import RunInputs, needed

NAME = "residual_forces"
NEEDS = ("trq",)


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 4 residual-force files."""
    forces = np.abs(needed(run.residual, "the free-flyer forces (trq.csv)"))
    return {f"{NAME}_{key}": vector([st.step_mean(forces[:, k], steps) for k in range(forces.shape[1])])
            for key, steps in run.split.steps.items()}
