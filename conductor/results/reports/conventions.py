"""The footnotes of the report: what a figure's or a column's sign and estimator mean, where that matters to a reader.

The d/dt d_BF note is built from the analysis' own constants (`analysis.smoothing`), so it stays true if the
cut-off changes.
"""

from __future__ import annotations

from analysis.smoothing import DD_BF_CUTOFF, halfwidth_for_cutoff

FIGURE_CAPTION = ("Mean and 95 % band over the gait cycles of each step size's successful trials (n cycles); "
                  "grey: double support; dashed: the fall trial's last cycle, TO_R to its tipping point (×).")
DISTANCE_NOTE = ("Signed distance to the nearest edge of the base of support (hull of the soles in contact): "
                 "positive inside, negative outside.")
FOOT_OMEGA_NOTE = "Stance foot (in double support the trailing foot), world axes; near zero while it stays flat."
ORBITAL_ENERGY_NOTE = ("LIPM orbital energy relative to the stance point: while the CoM approaches it, > 0 passes over "
                       "it, < 0 falls back.")
PROJECTION_ERROR_NOTE = ("Share of the angular momentum about the vertical through the FPE that its planar model "
                         "ignores; 0 = exact.")


def dd_bf_note() -> str:
    """What d/dt d_BF measures and why its maximum can be negative (the analysis' window, in ms)."""
    half = halfwidth_for_cutoff(DD_BF_CUTOFF) * 1000.0
    return (f"d/dt d_BF: per support phase, the slope of a least-squares quadratic over t ± {half:.0f} ms "
            f"(−3 dB at {DD_BF_CUTOFF:g} Hz), defined only where that window lies inside one phase (the normalised "
            "curves bridge the gaps linearly); positive = the FPE moves deeper inside the base of support. "
            "Table II's max is signed, over [TO_R, TO_L) (right swing and the double support after it): it is "
            "negative when the FPE approaches the edge throughout that window, and a double support shorter than "
            f"{2 * half:.0f} ms adds no slope to it.")
