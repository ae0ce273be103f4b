"""The schedule preview: one row per protocol level with its step length, count, time and covered distance."""

from __future__ import annotations

from collections.abc import Sequence

from textual.widgets import DataTable

from conductor.run.protocol import Level


class ScheduleTable(DataTable, can_focus=False):
    """Table I of the paper for the chosen robot (read-only)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(cursor_type="none", zebra_stripes=True, **kwargs)

    def _ensure_columns(self) -> None:
        if not self.columns:
            self.add_columns("% leg", "step", "steps", "time", "covered")

    def on_mount(self) -> None:
        self._ensure_columns()

    def set_levels(self, levels: Sequence[Level]) -> None:
        """Show `levels` (replaces the rows)."""
        self._ensure_columns()
        self.clear()
        for lv in levels:
            self.add_row(f"{lv.percent}", f"{lv.step_length_cm:.2f} cm", f"{lv.step_count}",
                         f"{lv.step_time:.2f} s", f"{lv.covered:.2f} m", key=str(lv.index))
