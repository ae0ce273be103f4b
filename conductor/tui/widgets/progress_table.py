"""The protocol progress: levels as rows with their outcome counts, the latest trials' marks and the status.

The counts come first and have fixed widths, so they stay readable at any number of trials; the marks column
shows the latest marks that fit, after `+k` for the k earlier ones.
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.widgets import DataTable, Static

from analysis.outcomes import ABORTED, INTERRUPTED, INVALID
from analysis.ratios import percent
from conductor.results.reports.numbers import step_cm
from conductor.results.rows import LevelRow
from conductor.tui.services.records import outcome_mark

MARK_STYLES = {"✓": "bold green", "✗": "bold red", "∅": "yellow", "!": "magenta", "⊘": "magenta", "·": "dim"}
UNCOUNTED = (INVALID, ABORTED, INTERRUPTED)
LEGEND = "✓ success  ✗ fall  ∅ invalid  ⊘ aborted\n! interrupted  · open  (⊘ count: ∅ ⊘ !)"
SHORT_LEGEND = "✓ success ✗ fall · open\n⊘ not counted: ∅ ⊘ !"
"""The marks and counts in words, shown under every progress table and in the help screen."""
MARKS_WIDTH = 13
COUNT_MARKS = ("✓", "✗", "⊘", "·")
STATUS_STYLES = {"passed": "green", "failed": "red", "current": "bold reverse"}


def level_status(row: LevelRow, current: int | None, successes_needed: int) -> str:
    """`passed`, `failed`, `current` or blank for one level row."""
    if row.successes >= successes_needed:
        return "passed"
    if current is not None and row.index == current:
        return "current"
    if row.falls:
        return "failed"
    return ""


def counts(row: LevelRow) -> tuple[int, int, int, int]:
    """(successes, falls, not counted, open) of one level's trials."""
    uncounted = sum(t.outcome in UNCOUNTED for t in row.trials)
    pending = sum(t.outcome is None for t in row.trials)
    return row.successes, row.falls, uncounted, pending


def fitting_marks(marks: Sequence[str], width: int) -> tuple[int, list[str]]:
    """(k hidden, shown marks): the latest marks that fit `width` cells as `+k m m m` (all of them if they fit)."""
    if 2 * len(marks) - 1 <= width:
        return 0, list(marks)
    for shown in range(len(marks) - 1, -1, -1):
        hidden = len(marks) - shown
        if len(f"+{hidden}") + 2 * shown <= width:
            return hidden, list(marks[hidden:])
    return len(marks), []


def marks_text(row: LevelRow, width: int = MARKS_WIDTH) -> Text:
    """The latest outcome glyphs of a level's trials, coloured, after `+k` for the earlier ones."""
    hidden, shown = fitting_marks([outcome_mark(t.outcome) for t in row.trials], width)
    text = Text(no_wrap=True)
    if hidden:
        text.append(f"+{hidden}", style="dim")
    for i, mark in enumerate(shown):
        if i or hidden:
            text.append(" ")
        text.append(mark, style=MARK_STYLES.get(mark, ""))
    return text


def count_cell(value: int, mark: str) -> Text:
    """A count, dim when zero."""
    return Text(str(value), style=MARK_STYLES.get(mark, "") if value else "dim", justify="right")


class ProgressTable(DataTable, can_focus=False):
    """Levels run so far (and the current one) with counts and outcomes; the current level highlighted."""

    def __init__(self, *, marks: bool = True, **kwargs) -> None:
        super().__init__(cursor_type="row", zebra_stripes=False, cell_padding=0, **kwargs)
        self.marks = marks

    def _ensure_columns(self) -> None:
        if not self.columns:
            self.add_column(Text("%", justify="right"), width=3)
            self.add_column(Text("cm", justify="right"), width=6)
            for mark in COUNT_MARKS:
                self.add_column(Text(mark, justify="right", style=MARK_STYLES[mark]), width=3)
            self.add_column(" status", width=8)
            if self.marks:
                self.add_column(" latest", width=MARKS_WIDTH + 1)

    def on_mount(self) -> None:
        self._ensure_columns()

    def set_rows(self, rows: Sequence[LevelRow], current: int | None, successes_needed: int = 3) -> None:
        """Show the level rows; `current` is the level index of the next trial (None once concluded)."""
        self._ensure_columns()
        self.clear()
        for row in rows:
            status = level_status(row, current, successes_needed)
            style = STATUS_STYLES.get(status, "")
            cells = [count_cell(n, mark) for n, mark in zip(counts(row), COUNT_MARKS, strict=True)]
            latest = [Text(" ").append_text(marks_text(row))] if self.marks else []
            self.add_row(Text(f"{percent(row.ratio)}", style=style, justify="right"),
                         Text(step_cm(row.step_length), justify="right"), *cells,
                         Text(f" {status}", style=style), *latest, key=str(row.index))
        if current is not None and any(r.index == current for r in rows):
            self.move_cursor(row=[r.index for r in rows].index(current))


class ProgressLegend(Static):
    """What the marks and the count columns of a progress table mean."""

    def __init__(self, *, short: bool = False, **kwargs) -> None:
        super().__init__(SHORT_LEGEND if short else LEGEND, classes="legend", **kwargs)
