"""The ranking on the summary: every robot with the values it was ranked by."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import DataTable

from conductor.tui.services.analysis_job import RankingView
from conductor.tui.services.literal import cell
from conductor.tui.services.table2_view import MISSING, per_leg


def percent_text(value: int | None) -> str:
    """`35 %`, `–` when none."""
    return MISSING if value is None else f"{value} %"


class RankingTable(DataTable, can_focus=False):
    """Place, robot, best level completed, successes at the end level, d_BC/leg at the common level."""

    def __init__(self, **kwargs) -> None:
        super().__init__(cursor_type="row", zebra_stripes=False, **kwargs)

    def show(self, view: RankingView, robot: str) -> None:
        """Fill the table; the session's robot highlighted."""
        self.clear(columns=True)
        self.add_columns("#", "robot", "best", "end ✓", "d_BC/leg")
        for line in view.lines:
            style = "bold" if line.robot == robot else ""
            self.add_row(Text(str(line.rank), style=style), cell(line.robot, style=style),
                         percent_text(line.highest_percent),
                         f"{line.successes_at_end}✓ {percent_text(line.ended_percent)}",
                         Text(per_leg(line.d_bc_per_leg), justify="right"), key=line.robot)
        names = [line.robot for line in view.lines]
        if robot in names:
            self.move_cursor(row=names.index(robot))
