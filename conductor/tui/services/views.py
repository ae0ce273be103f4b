"""Plain view types the screens show, independent of the runner's own classes (the adapter converts)."""

from __future__ import annotations

from dataclasses import dataclass

from conductor.run.session_events import PreflightReport
from conductor.tui.widgets.topic_health import required_healthy


NOT_CHECKED = PreflightReport(False, ("not checked yet",))


@dataclass(frozen=True)
class PreflightView:
    """The pre-flight screen's input: the runner's report, which alone decides whether a trial may start, and
    whether the first full check has finished (before it the screen says `connecting…`)."""

    report: PreflightReport = NOT_CHECKED
    checked: bool = False

    @property
    def topics_ok(self) -> bool:
        """Every required topic healthy (the screen's `topics` line)."""
        return required_healthy(self.report.topics)

    @property
    def ready(self) -> bool:
        """The runner's pre-flight passed."""
        return self.report.ok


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
