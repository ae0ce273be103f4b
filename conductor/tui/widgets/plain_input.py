"""A text input whose value never holds a control character: a pasted escape shows (and is stored) as `\\x1b`.

Textual's `Input` takes a paste as it comes and draws its value as it is, so an escape pasted into the operator's
name would reach the terminal and the records; this one writes control characters out (`conductor.text_safety`).
"""

from __future__ import annotations

from textual.widgets import Input

from conductor.text_safety import terminal_safe


class PlainInput(Input):
    """`Input` with every control character of what is typed, pasted or set written as an escape."""

    def insert_text_at_cursor(self, text: str) -> None:
        super().insert_text_at_cursor(terminal_safe(text))

    def replace(self, text: str, start: int, end: int) -> None:
        super().replace(terminal_safe(text), start, end)

    def insert(self, text: str, index: int) -> None:
        super().insert(terminal_safe(text), index)

    def validate_value(self, value: str) -> str:
        """Any value set directly (`value=` at construction, a prefilled operator) is written out too."""
        return terminal_safe(value)
