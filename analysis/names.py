"""Names of the per-cycle curves and of the Table II figures: the vocabulary every consumer of results shares.

Keys (`min_d_bp`, `dd_bf`) are what is stored and exported; `LABELS` / `TABLE2_LABELS` are the one display
spelling of each, used by the command line, the operator UI and the reports alike; `TABLE2_UNITS` is the SI
unit of each Table II figure and `PAPER_UNITS` the unit and scale the paper prints it in.
Kept free of heavy imports so that command-line parsers, the database glue and the UI can use it cheaply.
"""

from typing import overload

TABLE2_KEYS = ("min_d_bp", "min_d_bc", "min_d_bf", "max_dd_bf", "max_abs_am_x", "max_abs_am_y", "max_abs_am_z")
CURVE_NAMES = ("d_bp", "d_bc", "d_bf", "dd_bf", "am_x", "am_y", "am_z", "fpe_projection_error",
               "foot_omega_x", "foot_omega_y", "orbital_energy_x", "orbital_energy_y")

LABELS = {"d_bp": "d_BP", "d_bc": "d_BC", "d_bf": "d_BF", "dd_bf": "d/dt d_BF", "am_x": "AM_x", "am_y": "AM_y",
          "am_z": "AM_z"}  # the curves behind Table II
TABLE2_LABELS = {
    "min_d_bp": "min d_BP", "min_d_bc": "min d_BC", "min_d_bf": "min d_BF", "max_dd_bf": "max d/dt d_BF",
    "max_abs_am_x": "max abs AM_x", "max_abs_am_y": "max abs AM_y", "max_abs_am_z": "max abs AM_z",
}
TABLE2_UNITS = {"min_d_bp": "m", "min_d_bc": "m", "min_d_bf": "m", "max_dd_bf": "m/s",
                "max_abs_am_x": "1/s", "max_abs_am_y": "1/s", "max_abs_am_z": "1/s"}
PAPER_UNITS = {"m": ("cm", 100.0, 2), "m/s": ("cm/s", 100.0, 2), "1/s": ("1/s", 1.0, 3)}  # unit, scale, digits


def paper_unit(key: str) -> tuple[str, float, int]:
    """How the paper prints Table II figure `key`: (unit, scale from SI, decimals)."""
    return PAPER_UNITS[TABLE2_UNITS[key]]


@overload
def in_paper_units(key: str, value: float) -> float: ...
@overload
def in_paper_units(key: str, value: float | None) -> float | None: ...
def in_paper_units(key: str, value: float | None) -> float | None:
    """An SI value of Table II figure `key` on the paper's scale (None stays None)."""
    return None if value is None else value * paper_unit(key)[1]
