"""The vocabulary of stored analysis results: result keys, run statuses and how analysis versions compare.

Per trial (scope `trial`) and per level (scope `level`, successful trials pooled) the Table II statistics are
stored under `analysis.names.TABLE2_KEYS` (labels and units there too): `value` is the mean over gait cycles, `data` is JSON `{"sd", "n", "per_cycle"}`.
A level's normalised curves (`CURVES_KEY`) and a fall trial's curve up to tipping (`FALL_CURVES_KEY`) go in `data`.
"""

from __future__ import annotations

import re

SCOPE_TRIAL = "trial"
SCOPE_LEVEL = "level"

RUN_RUNNING = "running"
RUN_OK = "ok"
RUN_FAILED = "failed"

MARGIN_KEYS = ("min_d_bc", "min_d_bf", "min_d_bp")  # margins (m) that ranking normalises by leg length, in order
CYCLES_KEY = "cycles"
CURVES_KEY = "curves"
FALL_CURVES_KEY = "fall_curves"


def version_key(version: str) -> tuple[tuple[int, int, str], ...]:
    """Sortable key of a version string: `0.10.1` > `0.9.3`; non-numeric parts compare as text after numbers."""
    parts = re.split(r"[.\-+]", version.strip())
    return tuple((0, int(p), "") if p.isdigit() else (1, 0, p) for p in parts if p)
