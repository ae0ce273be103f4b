"""`center_of_mass_*`: CoM speed and acceleration, and |H_C| per axis (eb_hum_bench `com.py`, RBDL `CalcCenterOfMass`).

- `avg_velocity_`, `avg_acceleration_`: [mean, SD] of |ċ| and |c̈| over the kept samples;
- `average_normalized_ang_mom_<phase>` / `integrate_…`: per axis x, y, z, [mean, SD] over steps of the per-step
  mean / Simpson integral of |H_C| (N m s). Despite the name it is not normalised (the reference's current code
  dropped the m·l² of its older `metrics.py`), and this mode matches it;
- `…_all` (both): the reference indexes rows where it means columns, so its three rows are [mean, SD] of the
  three components |H_C,x|, |H_C,y|, |H_C,z| of the first, second and third kept samples, the same in both files.
"""

from __future__ import annotations

import numpy as np

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.documents import PiDocument, vector
from analysis.eurobench_pi.run_inputs import RunInputs, needed

NAME = "center_of_mass"
NEEDS = ("vel", "acc")


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 12 CoM files."""
    s = run.samples
    h = np.abs(s.kin.h_com)
    first_rows = [st.whole(h[i]) for i in range(3)]
    out = {
        f"{NAME}_avg_velocity_": vector(st.whole(np.linalg.norm(s.kin.vcom, axis=1))),
        f"{NAME}_avg_acceleration_": vector(st.whole(np.linalg.norm(needed(s.com_acceleration, "the CoM acceleration"),
                                                                    axis=1))),
        f"{NAME}_average_normalized_ang_mom_all": vector(first_rows),
        f"{NAME}_integrate_normalized_ang_mom_all": vector(first_rows),
    }
    for phase, steps in run.split.steps.items():
        out[f"{NAME}_average_normalized_ang_mom_{phase}"] = vector([st.step_mean(h[:, k], steps) for k in range(3)])
        out[f"{NAME}_integrate_normalized_ang_mom_{phase}"] = vector(
            [st.step_integral(h[:, k], steps) for k in range(3)])
    return out
