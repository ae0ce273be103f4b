"""The reset dialog's figures: one trial's Table II row beside its level's running mean and the previous level's."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import DataTable

from analysis.names import TABLE2_KEYS, paper_unit
from conductor.reports.numbers import fixed
from conductor.tui.services.table2_view import MISSING, figure_label
from conductor.tui.services.trial_analysis import TrialFigures


def value_cell(key: str, value: float | None) -> Text:
    """A figure in the paper's decimals, right-aligned; `–` without one."""
    return Text(MISSING if value is None else fixed(value, paper_unit(key)[2]), justify="right")


class TrialFiguresTable(DataTable, can_focus=False):
    """Figures as rows; this trial, its level's mean, the previous level's mean as columns."""

    def __init__(self, **kwargs) -> None:
        super().__init__(cursor_type="none", zebra_stripes=True, **kwargs)

    def show(self, figures: TrialFigures) -> None:
        """Fill the table from the figures."""
        self.clear(columns=True)
        self.add_column("figure (unit)")
        self.add_column(Text("trial", justify="right"))
        self.add_column(Text(f"{figures.percent} % mean", justify="right"))
        previous = f"{figures.previous_percent} % mean" if figures.previous_percent is not None else "prev. level"
        self.add_column(Text(previous, justify="right"))
        for i, key in enumerate(TABLE2_KEYS):
            before = figures.previous[i] if figures.previous else None
            self.add_row(figure_label(key), value_cell(key, figures.trial[i]), value_cell(key, figures.level[i]),
                         value_cell(key, before))
