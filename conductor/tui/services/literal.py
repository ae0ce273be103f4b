"""Outside text (configs, robots, operators, notes, bags) for a widget: shown as written, never read as markup.

Textual reads a `str` given to `Static`, `Label`, `border_title`, an `Option`, a toast or a `DataTable` cell as
content markup (`[bold red]`, `[link=…]`, `[@click=…]`), and passes an escape character on to the terminal. So
a string from outside reaches a widget only as `literal()` (Textual `Content`) or `cell()` (Rich `Text`, for
tables and Rich renderables), with its control characters escaped (`conductor.text_safety`); notifications go
through `I3saApp.notify`, which shows every message as plain text.
"""

from __future__ import annotations

from rich.text import Text
from textual.content import Content

from conductor.text_safety import terminal_safe


def literal(text: object, style: str = "") -> Content:
    """`text` as Textual content, markup characters and all; line breaks kept, other controls escaped."""
    safe = terminal_safe("" if text is None else text, newlines=True)
    return Content.styled(safe, style) if style else Content(safe)


def cell(text: object, style: str = "", justify: str | None = None) -> Text:
    """`text` as one line of Rich text (a table cell), markup characters and all; every control escaped."""
    return Text(terminal_safe("" if text is None else text), style=style, justify=justify)
