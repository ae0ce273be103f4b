"""Table II on the summary: figures as rows (with units), levels as columns, `mean ± SD` over gait cycles."""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.widgets import DataTable

from analysis.names import TABLE2_KEYS
from analysis.ratios import percent, ratio_key
from conductor.results.rows import Table2Row
from conductor.tui.services.table2_view import figure_label, level_header, table2_cell


class Table2Grid(DataTable):
    """The session's Table II; empty until an analysis has stored it."""

    def __init__(self, **kwargs) -> None:
        super().__init__(cursor_type="none", zebra_stripes=True, **kwargs)

    def show(self, rows: Sequence[Table2Row]) -> None:
        """Fill the grid from the level rows (SI), shown in the paper's units."""
        self.clear(columns=True)
        self.add_column("figure (unit)", key="figure")
        for row in rows:
            self.add_column(Text(level_header(percent(row.ratio), row.cycles), justify="right"),
                            key=str(ratio_key(row.ratio)))
        for key in TABLE2_KEYS:
            cells = [Text(table2_cell(key, r), justify="right") for r in rows]
            self.add_row(figure_label(key), *cells, key=key)
