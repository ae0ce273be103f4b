"""How numbers are written into the files people and tools read (CSV, YAML): 9 significant digits.

Nine significant digits reproduce every float32 exactly and are far finer than any sensor resolves (a 24-bit
encoder or F/T reading, ~6e-8 of its range), and than the analysis' own numerical noise, so they keep all the
information of the data. Writing float64 in full (`repr`) instead prints 16-17 digits of which the last 7-8 are
resampling and rounding noise (`0.11000000000000001`), doubling the files for nothing. The export round trip
(export -> `i3sa analyze` of the CSVs) stays within 1e-6 of the bag analysis (tests/test_eurobench_export.py).
"""

from __future__ import annotations

import math
from typing import Any

DIGITS = 9


def cell(value: float) -> str:
    """A CSV field: the value at 9 significant digits, '' for NaN and infinities (no data)."""
    return format(value, f".{DIGITS}g") if math.isfinite(value) else ""


def tidy(value: Any) -> Any:
    """`value` with every float rounded to 9 significant digits (dicts, lists, tuples walked), for YAML."""
    if isinstance(value, float):
        return float(format(value, f".{DIGITS}g")) if math.isfinite(value) else value
    if isinstance(value, dict):
        return {k: tidy(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [tidy(v) for v in value]
    return value
