"""The key bar at the bottom of every screen: the screen's active keys as one line, the stop key first.

A light stand-in for Textual's Footer, which re-composes one widget per key on every screen change (tens of
milliseconds on a busy machine); this one re-renders a single line of text when the bindings change.
"""

from __future__ import annotations

from rich.text import Text
from textual.binding import Binding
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

    def entries(self) -> list[tuple[Binding, bool]]:
        """(binding, enabled) to show: the active ones, the screen's own that a focused widget's hidden binding
        shadows (enter on a list), and the app's priority keys, which work on modal screens too (the stop key)."""
        screen, app = self.screen, self.app
        shown: dict[str, tuple[Binding, bool]] = {}
        for active in screen.active_bindings.values():
            if active.binding.show:
                shown.setdefault(active.binding.action, (active.binding, active.enabled))
        for _key, binding in screen._bindings:
            if binding.show and binding.action not in shown:
                state = app._check_action_state(binding.action, screen)
                if state is not False:
                    shown[binding.action] = (binding, bool(state))
        for _key, binding in app._bindings:
            if binding.show and binding.priority and binding.action not in shown:
                shown[binding.action] = (binding, True)
        return sorted(shown.values(), key=lambda entry: entry[0].action != STOP_ACTION)

    def render_keys(self) -> None:
        """Re-render the line from the screen's bindings."""
        text = Text(no_wrap=True, overflow="ellipsis")
        for binding, enabled in self.entries():
            key = self.app.get_key_display(binding)
            if binding.action == STOP_ACTION:
                text.append(f" {key} {binding.description} ", style="bold white on red")
                text.append(" ")
                continue
            text.append(f" {key}", style="bold" if enabled else "dim")
            text.append(f" {binding.description} ", style="" if enabled else "dim")
        self.update(text)
