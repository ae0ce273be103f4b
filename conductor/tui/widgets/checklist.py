"""The pre-trial checklist: the operator ticks each item (keys 1-3) before the trial can start."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.content import Content
from textual.widgets import Checkbox

CHECKLIST_ITEMS = ("robot at the start line", "lift slack", "area clear")


class TickBox(Checkbox):
    """A checkbox that reads `[x]` ticked and `[ ]` unticked, without relying on colour."""

    @property
    def _button(self) -> Content:
        """`[x]` or `[ ]`, bold when ticked."""
        return Content.styled("[x]" if self.value else "[ ]", "bold" if self.value else "")


class Checklist(Vertical):
    """Three checkboxes; `complete` once all are ticked, `clear()` before every trial."""

    def compose(self) -> ComposeResult:
        for i, item in enumerate(CHECKLIST_ITEMS, 1):
            box = TickBox(f"{i} {item}", id=f"check-{i}")
            box.can_focus = False
            yield box

    @property
    def complete(self) -> bool:
        """Every item ticked."""
        return all(box.value for box in self.query(Checkbox))

    def toggle(self, number: int) -> None:
        """Tick or untick item `number` (1-based)."""
        box = self.query_one(f"#check-{number}", Checkbox)
        box.value = not box.value

    def clear(self) -> None:
        """Untick every item (before each trial)."""
        for box in self.query(Checkbox):
            box.value = False
