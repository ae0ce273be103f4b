"""The topic health table: every configured topic with its type, measured rate and state."""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.widgets import DataTable

from conductor.run.topic_health import TopicHealth
from conductor.tui.services.literal import cell as text_cell
from conductor.tui.services.views import health_state


def compact_rate(rate_hz: float) -> str:
    """A rate in at most 7 cells (`480 Hz`, `12k Hz`), so that a burst's rate never pushes `Hz` off a narrow
    table; `ok` while a healthy topic's rate rounds to nothing."""
    if rate_hz < 0.5:
        return "ok"
    return f"{rate_hz:.0f} Hz" if rate_hz < 9999.5 else f"{rate_hz / 1000:.0f}k Hz"


COMPACT_WORDS = {"wrong type": "bad type", "2+ publishers": "2+ pubs"}
"""The state words of the compact table (trial screen), at most 8 cells."""


def short_name(topic: str) -> str:
    """The last two segments of a topic name, without the leading slash (fits the trial screen)."""
    return "/".join(topic.strip("/").split("/")[-2:])


def short_type(msgtype: str) -> str:
    """`sensor_msgs/msg/Imu` -> `sensor_msgs/Imu` (fits 80 columns)."""
    return msgtype.replace("/msg/", "/")


class TopicHealthTable(DataTable, can_focus=False):
    """One row per configured topic; refreshed in place with `update_health`."""

    def __init__(self, *, compact: bool = False, **kwargs) -> None:
        super().__init__(cursor_type="none", **kwargs)
        self.compact = compact

    def _ensure_columns(self) -> None:
        if self.columns:
            return
        self.add_column("topic", key="topic")
        if self.compact:
            self.add_column("state", key="state")
            return
        self.add_column("type", key="type")
        self.add_column("rate", key="rate")
        self.add_column("state", key="state")

    def on_mount(self) -> None:
        self._ensure_columns()

    def update_health(self, health: Sequence[TopicHealth]) -> None:
        """Show the latest snapshot (rows are updated in place, so the table does not flicker).

        Optional topics are dimmed; the compact form (trial screen) shows the rate when ok, else the state.
        """
        self._ensure_columns()
        for h in health:
            state = health_state(h)
            word = Text(COMPACT_WORDS.get(state.word, state.word) if self.compact else state.word, style=state.style)
            name = text_cell(short_name(h.name) if self.compact else h.name, style="" if h.required else "dim")
            if self.compact:
                cell = Text(compact_rate(h.rate_hz), style=state.style) if state.word == "ok" else word
                if h.name in self.rows:
                    self.update_cell(h.name, "state", cell, update_width=True)
                else:
                    self.add_row(name, cell, key=h.name)
                continue
            rate = Text(f"{h.rate_hz:.1f} Hz", justify="right")
            if h.name in self.rows:
                self.update_cell(h.name, "rate", rate, update_width=True)
                self.update_cell(h.name, "state", word, update_width=True)
            else:
                self.add_row(name, text_cell(short_type(h.type)), rate, word, key=h.name)
