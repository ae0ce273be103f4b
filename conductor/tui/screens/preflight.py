"""The pre-flight screen: topic health, controller reachability, free disk, and the schedule preview.

Start is allowed when the runner's pre-flight passes (required topics healthy, the controller's services
offered, disk space, no second robot or conductor); otherwise `o` overrides, and the override (with the
runner's list of what was wrong) is logged as an event of the session. A problem that may go away (a robot
still starting) reads as something the screen waits for; one that waiting will not fix (too little disk, a
wrong topic type, a second robot or conductor) reads `cannot start`. A resumed session whose last trial waits
for its outcome or lift reset goes on to it with enter when nothing else is wrong (the next trial's start is
checked again). Every problem is named on the screen, and again when enter is refused. Until the first full
check has finished the screen says `connecting…` and offers neither start nor override.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Header, Static

from conductor.run.disk_space import MARGIN
from conductor.run.preflight_problem import labels
from conductor.run.protocol import Level
from conductor.run.session_events import PreflightReport
from conductor.text_safety import terminal_safe
from conductor.tui.screens.requests import AbandonSetup, PreflightPassed
from conductor.tui.services.literal import literal
from conductor.tui.services.views import PreflightView, format_bytes, unlisted
from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.live_panel import clock_text
from conductor.tui.widgets.schedule_table import ScheduleTable
from conductor.tui.widgets.topic_health import TopicHealthTable

REFRESH_S = 1.0


def problems(view: PreflightView) -> list[str]:
    """What keeps the pre-flight from passing, in the runner's words (logged with an override)."""
    return view.robot_problems


def space_line(report: PreflightReport) -> str:
    """The disk's shortfall in one narrow line (the runner's sentence, with its path, is logged)."""
    if report.disk_needed_bytes is None:
        return f"  {terminal_safe(report.space_problem)}\n"
    return f"  needs {format_bytes(report.disk_needed_bytes)} ({MARGIN:g} × bag)\n"


def verdict(view: PreflightView) -> Text:
    """The last lines: start; waiting for what may still come right; or cannot start, which waiting will not fix."""
    if view.ready:
        return Text("\nenter: start", style="bold green")
    if view.can_go_on:  # only the resumed trial's outcome or reset stands before the next start
        return Text(f"\n{terminal_safe(view.unfinished)}\nenter: go on to it", style="bold green")
    blocking = view.report.unresolvable
    out = Text()
    if view.unfinished:
        out.append(f"{terminal_safe(view.unfinished)}\n", style="bold")
    if blocking:  # no blank line before it: at 80x24 every line of the box is taken by then
        out.append(f"cannot start: {labels(blocking)}\n", style="bold red")
        out.append("(waiting will not fix it)\n", style="red")
    else:
        out.append("\nwaiting for the robot…\n", style="yellow")
    out.append("o: override (logged)", style="bold yellow")
    return out


class PreflightScreen(Screen):
    """Checks the robot link once a second until the operator starts (enter) or overrides (o)."""

    BINDINGS = [
        Binding("enter", "start", "Start protocol"),
        Binding("o", "override", "Override"),
        Binding("r", "recheck", "Re-check"),
        Binding("escape", "back", "Back"),
    ]

    def __init__(self, *, robot_name: str, levels: Sequence[Level], poll: bool = True,
                 run_preflight: Callable[[], PreflightView | None] | None = None) -> None:
        super().__init__()
        self.robot_name = robot_name
        self.levels = list(levels)
        self.poll = poll
        self.run_preflight = run_preflight
        """Runs the session's pre-flight (None once the session is closed); None: nothing to check."""
        self.view = PreflightView()

    def compose(self) -> ComposeResult:
        yield Header()
        with Vertical(id="topics-box", classes="box"):
            yield TopicHealthTable(id="preflight-topics")
        with Horizontal(id="preflight-bottom"):
            with Vertical(id="checks-box", classes="box"):
                yield Static(id="checks")
            with Vertical(id="schedule-box", classes="box"):
                yield ScheduleTable(id="schedule")
        yield KeyBar()

    def on_mount(self) -> None:
        self.query_one("#topics-box").border_title = literal(f"Topics of {self.robot_name}")
        self.query_one("#checks-box").border_title = "Checks"
        self.query_one("#schedule-box").border_title = "Schedule"
        self.query_one("#schedule", ScheduleTable).set_levels(self.levels)
        self.show(self.view)
        if self.poll:
            self.action_recheck()
            self.set_interval(REFRESH_S, self.action_recheck)

    def show(self, view: PreflightView) -> None:
        """Display a pre-flight result."""
        self.view = view
        report = view.report
        self.query_one("#preflight-topics", TopicHealthTable).update_health(report.topics)
        self.refresh_bindings()
        if not view.checked:
            self.query_one("#topics-box").border_subtitle = "connecting…"
            self.query_one("#checks", Static).update(Text(
                "connecting…\n\nwaiting for the robot's topics\nand services to be discovered", style="bold"))
            return
        self.query_one("#topics-box").border_subtitle = ""
        text = Text()
        text.append("topics      ")
        text.append("ok\n" if view.topics_ok else "NOT READY\n", style="green" if view.topics_ok else "bold red")
        text.append("controller  ")
        text.append(f"{'ok' if report.controller_ok else 'unreachable'}\n",
                    style="green" if report.controller_ok else "bold red")
        text.append(f"  {terminal_safe(report.controller_detail)}\n", style="dim")
        text.append(f"disk free   {format_bytes(report.disk_free_bytes)}\n")
        if report.space_problem:
            text.append(space_line(report), style="bold red")
        if report.real_time_factor is not None:
            text.append(f"sim clock   {clock_text(report.real_time_factor)}\n")
        text.append_text(verdict(view))
        for refusal in report.duplicates:  # last: each is several lines at 80x24, and the verdict must show
            text.append(f"\nREFUSED  {terminal_safe(refusal)}", style="bold red")
        for problem in unlisted(view):
            text.append(f"\nNOT READY  {terminal_safe(problem)}", style="bold red")
        self.query_one("#checks", Static).update(text)

    @work(thread=True, exclusive=True, group="preflight")
    def action_recheck(self) -> None:
        """Run the runner's pre-flight off the UI thread and show it."""
        view = self.run_preflight() if self.run_preflight is not None else None
        if view is None:
            return
        self.app.call_from_thread(self.show, view)

    def check_action(self, action: str, parameters: tuple) -> bool | None:
        """Start and override only once the first full check has finished (hidden before)."""
        if action in ("start", "override"):
            return self.view.checked
        return True

    def action_start(self) -> None:
        if not self.view.can_go_on:
            self.notify(f"pre-flight not passed: {'; '.join(self.view.robot_problems)}. Press o to override (it is"
                        " logged)", severity="warning", timeout=10)
            return
        self.post_message(PreflightPassed(override=None))

    def action_override(self) -> None:
        if not self.view.checked:
            return
        if self.view.can_go_on:
            self.action_start()  # nothing of the robot's to override
            return
        self.post_message(PreflightPassed(override=problems(self.view) or ["operator override"]))

    def action_back(self) -> None:
        self.post_message(AbandonSetup())
