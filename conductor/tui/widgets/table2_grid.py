"""Table II on the summary: figures as rows (with units), levels as columns, `mean ± SD` over gait cycles."""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.widgets import DataTable

from analysis.names import TABLE2_KEYS
from conductor.tui.services.analysis_job import Table2Row
from conductor.tui.services.table2_view import figure_cell, figure_label, level_header


class Table2Grid(DataTable):
    """The session's Table II; empty until an analysis has stored it."""

    def __init__(self, **kwargs) -> None:
        super().__init__(cursor_type="none", zebra_stripes=True, **kwargs)

    def show(self, rows: Sequence[Table2Row]) -> None:
        """Fill the grid from the level rows (display units already)."""
        self.clear(columns=True)
        self.add_column("figure (unit)", key="figure")
        for row in rows:
            self.add_column(Text(level_header(row.percent, row.cycles), justify="right"), key=str(row.percent))
        for i, key in enumerate(TABLE2_KEYS):
            cells = [Text(figure_cell(key, r.values[i], r.sds[i] if i < len(r.sds) else None), justify="right")
                     for r in rows]
            self.add_row(figure_label(key), *cells, key=key)
