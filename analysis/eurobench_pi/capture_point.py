"""`capture_point_*`: the reference's capture point (eb_hum_bench `cap.py`) and its distance to the base of support.

ξ = P + (u·ċ) √(h/|g_z|) u with P, u, h from the FPE of the same sample (`analysis.capture_point.capture_point_v2`)
and g_z from robot.yaml. The reference writes no `all` files for it (they are commented out there).
"""

from __future__ import annotations

from analysis import capture_point as cpm
from analysis.eurobench_pi import bos_distance
from analysis.eurobench_pi.documents import PiDocument
from analysis.eurobench_pi.run_inputs import RunInputs, needed

NAME = "capture_point"
NEEDS = ("vel",)


def documents(run: RunInputs) -> dict[str, PiDocument]:
    """The 16 capture-point files."""
    s = run.samples
    u = needed(s.fpe, "the FPE (velocities)").u
    cp = cpm.capture_point_v2(s.kin.com, s.kin.vcom, s.support, u, abs(run.reference.gravity[2]))
    return bos_distance.documents(NAME, bos_distance.distances(run, cp), run, with_all=False, with_percentage=True)
