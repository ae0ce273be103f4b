"""The protocol progress: levels as rows, each with its trials' outcome marks and whether it was passed."""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.widgets import DataTable

from conductor.tui.services.records import LevelRow

MARK_STYLES = {"✓": "bold green", "✗": "bold red", "∅": "yellow", "!": "magenta", "⊘": "magenta", "·": "dim"}


def level_status(row: LevelRow, current: int | None, successes_needed: int) -> str:
    """`passed`, `failed`, `current` or blank for one level row."""
    if row.successes >= successes_needed:
        return "passed"
    if current is not None and row.level.index == current:
        return "current"
    if row.falls:
        return "failed"
    return ""


def marks_text(row: LevelRow) -> Text:
    """The outcome glyphs of a level's trials, coloured."""
    text = Text()
    for i, trial in enumerate(row.trials):
        if i:
            text.append(" ")
        text.append(trial.mark, style=MARK_STYLES.get(trial.mark, ""))
    return text


class ProgressTable(DataTable, can_focus=False):
    """Levels run so far (and the current one) with attempts and outcomes; the current level highlighted."""

    def __init__(self, **kwargs) -> None:
        super().__init__(cursor_type="row", zebra_stripes=False, **kwargs)

    def _ensure_columns(self) -> None:
        if not self.columns:
            self.add_columns("% leg", "step cm", "trials", "✓", "✗", "status")

    def on_mount(self) -> None:
        self._ensure_columns()

    def set_rows(self, rows: Sequence[LevelRow], current: int | None, successes_needed: int = 3) -> None:
        """Show the level rows; `current` is the level index of the next trial (None once concluded)."""
        self._ensure_columns()
        self.clear()
        for row in rows:
            status = level_status(row, current, successes_needed)
            style = {"passed": "green", "failed": "red", "current": "bold reverse"}.get(status, "")
            self.add_row(
                Text(f"{row.level.percent}", style=style), f"{row.level.step_length_cm:.2f}",
                marks_text(row), f"{row.successes}", f"{row.falls}",
                Text(status, style=style), key=str(row.level.index),
            )
        if current is not None and any(r.level.index == current for r in rows):
            self.move_cursor(row=[r.level.index for r in rows].index(current))
