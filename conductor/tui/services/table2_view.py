"""Table II for a reader: one row per figure with its unit, one column per level, each cell `mean ± SD`."""

from __future__ import annotations

from analysis.names import TABLE2_LABELS, in_paper_units, paper_unit
from conductor.results.reports.numbers import fixed, mean_sd
from conductor.results.rows import Table2Row

MISSING = "–"


def figure_label(key: str) -> str:
    """`min d_BC (cm)`: the figure's display name with the unit the paper prints it in."""
    return f"{TABLE2_LABELS[key]} ({paper_unit(key)[0]})"


def figure_cell(key: str, value: float | None, sd: float | None) -> str:
    """`3.12 ± 0.45` in the paper's decimals for `key` (more when the SD needs them); `–` without a value."""
    if value is None:
        return MISSING
    return mean_sd(value, sd, paper_unit(key)[2])


def table2_cell(key: str, row: Table2Row) -> str:
    """The `mean ± SD` cell of figure `key` in a Table II row (SI), in the paper's units and decimals."""
    return figure_cell(key, in_paper_units(key, row.mean.get(key)), in_paper_units(key, row.sd.get(key)))


def level_header(percent: int | float | None, cycles: int | None) -> str:
    """`20 % (12 cycles)`, the cycles left out when unknown."""
    return f"{percent} %" if cycles is None else f"{percent} % ({cycles} cyc.)"


def per_leg(value: float | None) -> str:
    """A margin divided by the leg length, 3 decimals; `–` without one."""
    return MISSING if value is None else fixed(value, 3)
