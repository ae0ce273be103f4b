"""The topic health table: every configured topic with its type, measured rate and state."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from rich.text import Text
from textual.widgets import DataTable


class HealthLike(Protocol):
    """What the table reads from a topic health snapshot (conductor.ros_link.TopicHealth has it)."""

    name: str
    type: str
    required: bool
    rate_hz: float

    @property
    def silent(self) -> bool: ...

    @property
    def type_mismatch(self) -> bool: ...


@dataclass(frozen=True)
class HealthState:
    """A topic's state word and colour."""

    word: str
    style: str


def health_state(h: HealthLike) -> HealthState:
    """ok, silent or wrong type (wrong type wins: it never fixes itself)."""
    if h.type_mismatch:
        return HealthState("wrong type", "bold red")
    if h.silent:
        return HealthState("silent", "bold red" if h.required else "yellow")
    return HealthState("ok", "green")


def required_healthy(health: Sequence[HealthLike]) -> bool:
    """Whether every required topic is ok (the pre-flight start condition)."""
    return bool(health) and all(health_state(h).word == "ok" for h in health if h.required)


def short_type(msgtype: str) -> str:
    """`sensor_msgs/msg/Imu` -> `sensor_msgs/Imu` (fits 80 columns)."""
    return msgtype.replace("/msg/", "/")


class TopicHealthTable(DataTable):
    """One row per configured topic; refreshed in place with `update_health`."""

    def __init__(self, *, compact: bool = False, **kwargs) -> None:
        super().__init__(cursor_type="none", **kwargs)
        self.compact = compact

    def on_mount(self) -> None:
        if self.compact:
            self.add_column("topic", key="topic")
        else:
            self.add_column("topic", key="topic")
            self.add_column("type", key="type")
            self.add_column("req", key="req")
        self.add_column("rate", key="rate")
        self.add_column("state", key="state")

    def update_health(self, health: Sequence[HealthLike]) -> None:
        """Show the latest snapshot (rows are updated in place, so the table does not flicker)."""
        for h in health:
            state = health_state(h)
            rate = Text(f"{h.rate_hz:7.1f} Hz", justify="right")
            word = Text(state.word, style=state.style)
            if h.name in self.rows:
                self.update_cell(h.name, "rate", rate)
                self.update_cell(h.name, "state", word)
            elif self.compact:
                self.add_row(h.name, rate, word, key=h.name)
            else:
                self.add_row(h.name, short_type(h.type), "yes" if h.required else "no", rate, word, key=h.name)
