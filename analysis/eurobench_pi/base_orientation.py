"""`base_orientation_error_l2_dist_*`: the torso's rotation angle from upright (eb_hum_bench `base_orientation_err.py`).

The reference takes the SO(3) log of the torso orientation against the identity and its Euclidean norm: the
rotation angle (rad). `all`: [mean, SD] over the kept samples; per phase: [mean, SD] over steps of the step mean.
"""

from __future__ import annotations

from scipy.spatial.transform import Rotation

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.documents import PiDocument, vector
from analysis.eurobench_pi.run_inputs import RunInputs

NAME = "base_orientation_error"
NEEDS: tuple[str, ...] = ()


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 5 base-orientation files."""
    angle = Rotation.from_matrix(run.samples.torso_rotation).magnitude()
    out = {f"{NAME}_l2_dist_all": vector(st.whole(angle))}
    for phase, steps in run.split.steps.items():
        out[f"{NAME}_l2_dist_{phase}"] = vector(st.step_mean(angle, steps))
    return out
