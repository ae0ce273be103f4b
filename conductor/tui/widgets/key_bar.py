"""The key bar at the bottom of every screen: the screen's active keys as one line, the stop key first.

A light stand-in for Textual's Footer, which re-composes one widget per key on every screen change (tens of
milliseconds on a busy machine); this one re-renders a single line of text when the bindings change.
"""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

STOP_ACTION = "stop"


class KeyBar(Static):
    """Shows `key description` for every shown binding of the screen (the app's included)."""

    DEFAULT_CSS = """
    KeyBar {
        dock: bottom;
        height: 1;
        background: $panel;
        color: $text;
    }
    """

    def on_mount(self) -> None:
        self.screen.bindings_updated_signal.subscribe(self, self._bindings_changed)
        self.render_keys()

    def _bindings_changed(self, screen) -> None:
        if self.is_attached and screen is self.screen:
            self.render_keys()

    def render_keys(self) -> None:
        """Re-render the line from the screen's active bindings."""
        entries = [(binding, enabled) for (_node, binding, enabled, _tip) in self.screen.active_bindings.values()
                   if binding.show]
        entries.sort(key=lambda entry: entry[0].action != STOP_ACTION)
        text = Text(no_wrap=True, overflow="ellipsis")
        seen: set[str] = set()
        for binding, enabled in entries:
            if binding.action in seen:
                continue
            seen.add(binding.action)
            key = self.app.get_key_display(binding)
            if binding.action == STOP_ACTION:
                text.append(f" {key} {binding.description} ", style="bold white on red")
                text.append(" ")
                continue
            text.append(f" {key}", style="bold" if enabled else "dim")
            text.append(f" {binding.description} ", style="" if enabled else "dim")
        self.update(text)
