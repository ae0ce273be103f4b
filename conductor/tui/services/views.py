"""Plain view types the screens show, independent of the runner's own classes (the adapter converts)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from conductor.run.topic_health import TopicHealth
from conductor.tui.widgets.topic_health import required_healthy


@dataclass(frozen=True)
class PreflightView:
    """The pre-flight check: topics, controller reachability, free disk space."""

    topics: Sequence[TopicHealth] = field(default_factory=tuple)
    controller_ok: bool = False
    controller_detail: str = "not checked yet"
    disk_free_bytes: int | None = None
    disk_path: str = ""
    refusals: tuple[str, ...] = ()
    """What the runner refuses besides topics and controller: two robots answering, another conductor."""
    real_time_factor: tuple[float, float] | None = None
    checked: bool = False
    """The first full check has finished (discovery had its time); before it the screen says `connecting…`."""

    @property
    def topics_ok(self) -> bool:
        """Every required topic healthy."""
        return required_healthy(self.topics)

    @property
    def ready(self) -> bool:
        """Every required topic healthy, the controller reachable, and nothing the runner refuses."""
        return self.topics_ok and self.controller_ok and not self.refusals


def format_bytes(n: int | None) -> str:
    """`12.3 GB`-style text."""
    if n is None:
        return "unknown"
    value = float(n)
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if value < 1000 or unit == "TB":
            return f"{value:.1f} {unit}"
        value /= 1000
    return f"{value:.1f} TB"
