"""Plain view types the screens and widgets show, independent of the runner's own classes (the adapter converts)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from conductor.run.preflight_problem import ProblemKind
from conductor.run.session_events import PreflightReport
from conductor.run.topic_health import TopicHealth

NOT_CHECKED = PreflightReport(False, ("not checked yet",))


@dataclass(frozen=True)
class HealthState:
    """A topic's state word and colour."""

    word: str
    style: str


def health_state(h: TopicHealth) -> HealthState:
    """ok, silent or wrong type (wrong type wins: it never fixes itself)."""
    if h.type_mismatch:
        return HealthState("wrong type", "bold red")
    if h.duplicated:
        return HealthState("2+ publishers", "bold red")
    if h.silent:
        return HealthState("silent", "bold red" if h.required else "yellow")
    return HealthState("ok", "green")


def required_healthy(health: Sequence[TopicHealth]) -> bool:
    """Whether every required topic is ok (the pre-flight start condition)."""
    return bool(health) and all(health_state(h).word == "ok" for h in health if h.required)


@dataclass(frozen=True)
class LiveReading:
    """One live sample as the panel shows it (the runner's live events are converted to this)."""

    elapsed: float
    """Seconds since the trial started (the conductor's clock)."""
    touchdowns: int
    tilt_deg: float
    cop_margin: float | None
    """CoP distance to the base-of-support edge, m, positive inside; None while no foot is loaded."""
    robot_status: str | None = None
    """What the walking controller reports (`walking`, `done`, `fallen`), None without a status topic."""
    real_time_factor: tuple[float, float] | None = None
    """A simulator's (achieved, requested) speed, None from a real robot."""
    trial_s: float | None = None
    """Seconds from the trial's first robot stamp to the newest (the robot's clock), None without stamps."""
    intake_lag_s: float = 0.0
    """How late the runner took the newest sample after its receipt."""
    taken_ns: int | None = None
    """When the runner made this reading (system clock)."""
    status_late_s: float | None = None
    """Set when `robot_status` says the robot does not walk although a touch-down came after it: the status's age
    then (s)."""

    @property
    def time_s(self) -> float:
        """The time shown: on the robot's clock when its stamps are known, else the conductor's."""
        return self.elapsed if self.trial_s is None else self.trial_s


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
