"""`foot_placement_estimator_*`: the FPE point (RBDL `CalculateFootPlacementEstimator`, `samples`) vs the BoS."""

from __future__ import annotations

from analysis.eurobench_pi import bos_distance
from analysis.eurobench_pi.documents import PiDocument
from analysis.eurobench_pi.run_inputs import RunInputs, needed

NAME = "foot_placement_estimator"
NEEDS = ("vel",)


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 20 FPE files."""
    d = bos_distance.distances(run, needed(run.samples.fpe, "the FPE (velocities)").r_f)
    return bos_distance.documents(NAME, d, run, with_percentage=True)
