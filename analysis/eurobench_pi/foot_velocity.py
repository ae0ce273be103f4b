"""`foot_contact_velocity_aggregated_*`: the stance foot's angular speed (eb_hum_bench `foot_contact_velocity.py`).

|ω| of the stance foot (left in fl_single and fl_double, right in fr_single and fr_double), [mean, SD] over
steps of the step mean. The reference's `linear_velocity` files hold the *angular* speed too (it takes the norm
of the angular part twice); this mode writes the same.
"""

from __future__ import annotations

import numpy as np

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.documents import PiDocument, vector
from analysis.eurobench_pi.run_inputs import RunInputs
from analysis.foot_velocity import stance_angular_velocity
from analysis.phases import stance_foot

NAME = "foot_contact_velocity"
NEEDS = ("vel",)


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 8 foot-velocity files."""
    omega = run.samples.kin.sole_angular_velocity
    speed = np.linalg.norm(stance_angular_velocity(omega[0], omega[1], stance_foot(run.split.phase)), axis=1)
    out = {}
    for phase, steps in run.split.steps.items():
        figure = vector(st.step_mean(speed, steps))
        out[f"{NAME}_aggregated_angular_velocity_{phase}"] = figure
        out[f"{NAME}_aggregated_linear_velocity_{phase}"] = figure
    return out
