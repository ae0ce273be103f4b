"""`distance_travelled_`: the reference's travelled distance (eb_hum_bench `distance.py`), a scalar in m.

The reference adds the x displacement of the stance foot's link origin between consecutive samples of each
single support (not at a run's first sample), starting from the world origin; the sum telescopes to the x of
the stance foot at the last single-support sample that was not the first of its run. Its per-step
normalisation by `leg_length` is computed there but not exported, and not here.
"""

from __future__ import annotations

import numpy as np

from analysis.eurobench_pi.documents import PiDocument, scalar
from analysis.eurobench_pi.run_inputs import RunInputs
from analysis.phases import Phase

NAME = "distance_travelled"
NEEDS: tuple[str, ...] = ()


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The distance file."""
    phase = run.split.phase
    x = np.where(phase == Phase.SS_L, run.samples.foot_origin[0, :, 0], run.samples.foot_origin[1, :, 0])
    single = np.isin(phase, (Phase.SS_L, Phase.SS_R))
    counted = single[1:] & (phase[1:] == phase[:-1])
    samples = np.flatnonzero(counted) + 1
    return {f"{NAME}_": scalar(float(x[samples[-1]]) if samples.size else 0.0)}
