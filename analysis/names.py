"""Names of the per-cycle curves and of the Table II figures: the vocabulary every consumer of results shares.

Kept free of heavy imports so that command-line parsers, the database glue and the UI can use it cheaply.
"""

TABLE2_KEYS = ("min_d_bp", "min_d_bc", "min_d_bf", "max_dd_bf", "max_abs_am_x", "max_abs_am_y", "max_abs_am_z")
CURVE_NAMES = ("d_bp", "d_bc", "d_bf", "dd_bf", "am_x", "am_y", "am_z", "fpe_projection_error",
               "foot_omega_x", "foot_omega_y", "orbital_energy_x", "orbital_energy_y")
