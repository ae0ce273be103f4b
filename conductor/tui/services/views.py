"""Plain view types the screens show, independent of the runner's own classes (the adapter converts)."""

from __future__ import annotations

from dataclasses import dataclass

from conductor.run.preflight_problem import ProblemKind
from conductor.run.session_events import PreflightReport
from conductor.tui.widgets.topic_health import required_healthy

NOT_CHECKED = PreflightReport(False, ("not checked yet",))


@dataclass(frozen=True)
class PreflightView:
    """The pre-flight screen's input: the runner's report, which alone decides whether a trial may start, whether
    the first full check has finished (before it the screen says `connecting…`), and what a resumed session's
    unfinished trial waits for (`trial 3 awaits its lift reset`), which the trial screen asks for first."""

    report: PreflightReport = NOT_CHECKED
    checked: bool = False
    unfinished: str = ""

    @property
    def topics_ok(self) -> bool:
        """No topic keeps the pre-flight from passing (the screen's `topics` line): every required one healthy,
        none published with the wrong type."""
        return required_healthy(self.report.topics) and not any(h.type_mismatch for h in self.report.topics)

    @property
    def ready(self) -> bool:
        """The runner's pre-flight passed."""
        return self.report.ok

    @property
    def robot_problems(self) -> list[str]:
        """What keeps a trial from starting, but for the runner's own phase (an unfinished trial)."""
        busy = {p.text for p in self.report.issues if p.kind is ProblemKind.BUSY}
        return [p for p in self.report.problems if p not in busy]

    @property
    def can_go_on(self) -> bool:
        """Enter leads on: the pre-flight passed, or only a resumed trial's outcome or reset stands before the
        next start (whose pre-flight the runner checks again)."""
        return self.ready or bool(self.unfinished) and not self.robot_problems


def unlisted(view: PreflightView) -> list[str]:
    """The problems that no line of the pre-flight screen shows otherwise (topics are in their table; the
    controller, disk space and refusals have their lines; an unfinished trial has its own)."""
    report = view.report
    in_table = tuple(f"{h.name} is " for h in report.topics)
    return [p for p in view.robot_problems if p != report.space_problem and p not in report.duplicates
            and p not in report.controller_detail and not p.startswith(in_table)]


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
