"""The reset dialog's figures: one trial's Table II row beside its level's running mean and the previous level's."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text

from analysis.names import TABLE2_KEYS, paper_unit
from conductor.results.reports.numbers import fixed
from conductor.tui.services.table2_view import MISSING, figure_label
from conductor.tui.services.trial_analysis import TrialFigures


def value_cell(key: str, value: float | None) -> Text:
    """A figure in the paper's decimals, right-aligned; `–` without one."""
    return Text(MISSING if value is None else fixed(value, paper_unit(key)[2]), justify="right")


def figures_table(figures: TrialFigures) -> Table:
    """Figures as rows; this trial, its level's mean, the previous level's mean as columns."""
    table = Table(box=None, padding=(0, 1), show_edge=False, row_styles=["", "on #202830"])
    table.add_column("figure (unit)", style="bold", no_wrap=True)
    table.add_column("trial", justify="right")
    table.add_column(f"{figures.percent} % mean", justify="right")
    previous = f"{figures.previous_percent} % mean" if figures.previous_percent is not None else "prev. level"
    table.add_column(previous, justify="right")
    for i, key in enumerate(TABLE2_KEYS):
        before = figures.previous[i] if figures.previous else None
        table.add_row(figure_label(key), value_cell(key, figures.trial[i]), value_cell(key, figures.level[i]),
                      value_cell(key, before))
    return table
