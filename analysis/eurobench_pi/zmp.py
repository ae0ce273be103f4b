"""`zero_moment_point_*`: the whole-body ZMP (RBDL `CalcZeroMomentPoint`, `samples`) vs the base of support."""

from __future__ import annotations

from analysis.eurobench_pi import bos_distance
from analysis.eurobench_pi.documents import PiDocument
from analysis.eurobench_pi.run_inputs import RunInputs, needed

NAME = "zero_moment_point"
NEEDS = ("vel", "acc")


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 15 ZMP files."""
    zmp = needed(run.samples.zmp, "the ZMP (accelerations)")
    return bos_distance.documents(NAME, bos_distance.distances(run, zmp), run)
