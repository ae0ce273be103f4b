"""The live trial panel: the trial's phase and the robot's status, the time from the trial's start, touch-downs
against the expected count, base tilt, and a sparkline of the CoP's distance to the base of support (positive
inside the support polygon).

Each figure keeps its own row at any width (a row too long for an 80-column terminal is cut at its end, never
wrapped onto the rows below it).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Sparkline, Static

from conductor.text_safety import terminal_safe
from conductor.tui.services.views import LiveReading

SPARK_SAMPLES = 120
RECORDING_PHASES = ("recording", "stopping")
"""Phases in which the robot's status comes with the live readings."""


def clock_text(rtf: tuple[float, float] | None) -> str:
    """`3.4× of 4×`, with a warning when the simulator slips below 90 % of its requested speed."""
    if rtf is None:
        return ""
    achieved, requested = rtf
    slipping = "  SLIPPING: this machine is too busy" if slips(rtf) else ""
    return f"{achieved:.2g}× of {requested:g}×{slipping}"


def slips(rtf: tuple[float, float] | None) -> bool:
    """Whether a simulator runs below 90 % of its requested speed."""
    return rtf is not None and rtf[0] < 0.9 * rtf[1]


def robot_text(reading: LiveReading | None, status: str | None) -> str:
    """The robot row: its status (the robot's own words, control characters escaped), with its age when a
    touch-down came after a status that says it stands."""
    if reading is not None and reading.status_late_s is not None:
        return f"{terminal_safe(reading.robot_status)} ({reading.status_late_s:.0f} s ago)"
    return terminal_safe(status) if status else "–"


class LivePanel(Vertical):
    """Shows the latest reading and the recent CoP margin history; fed with `add_readings`."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.expected_steps = 0
        self.status = "ready"
        self.robot_status: str | None = None
        self._margins: deque[float] = deque(maxlen=SPARK_SAMPLES)
        self._last: LiveReading | None = None

    def compose(self) -> ComposeResult:
        yield Static(id="live-figures")
        yield Static("CoP distance to BoS (cm)", id="live-spark-label")
        yield Sparkline([], id="live-spark")

    def on_mount(self) -> None:
        self._refresh_all()

    @property
    def last(self) -> LiveReading | None:
        """The newest reading of the trial, None before its first."""
        return self._last

    def reset(self, expected_steps: int, status: str = "ready") -> None:
        """Clear the panel for a new trial of `expected_steps` steps."""
        self.expected_steps = expected_steps
        self.status = status
        self._margins.clear()
        self._last = None
        self._refresh_all()

    def set_status(self, status: str) -> None:
        """Show the trial phase in the panel."""
        self.status = status
        self._render_figures()

    def set_robot_status(self, status: str | None) -> None:
        """The controller's status as it comes, shown while no trial records (the readings carry it then)."""
        self.robot_status = status
        if self.status not in RECORDING_PHASES:
            self._render_figures()

    def add_readings(self, readings: Iterable[LiveReading]) -> None:
        """Append readings (oldest first); the figures show the newest."""
        got = False
        for r in readings:
            got = True
            self._last = r
            if r.cop_margin is not None:
                self._margins.append(r.cop_margin * 100.0)
        if got:
            self._refresh_all()

    def _refresh_all(self) -> None:
        for spark in self.query("#live-spark").results(Sparkline):  # none while composing or torn down
            spark.data = list(self._margins)
            self._render_figures()

    def _render_figures(self) -> None:
        figures = next(self.query("#live-figures").results(Static), None)
        if figures is None:
            return
        r = self._last
        recording = self.status in RECORDING_PHASES
        status = r.robot_status if recording and r is not None else self.robot_status
        text = Text(f"status   {self.status}\nrobot    {robot_text(r if recording else None, status)}\n")
        if r is None:
            text.append(f"elapsed  –\ntouch-downs  – / {self.expected_steps}\ntilt     –\nCoP–BoS  –")
            figures.update(text)
            return
        margin = "–" if r.cop_margin is None else f"{r.cop_margin * 100:+.1f} cm"
        low = f" (min {min(self._margins):+.1f})" if self._margins else ""
        text.append(f"elapsed  {r.time_s:6.2f} s")
        if r.real_time_factor is not None:
            text.append(f"  sim {r.real_time_factor[0]:.2g}×",
                        style="bold yellow" if slips(r.real_time_factor) else "")
        text.append(f"\ntouch-downs  {r.touchdowns} / {self.expected_steps}\n"
                    f"tilt     {r.tilt_deg:5.1f}°\nCoP–BoS  {margin}{low}")
        figures.update(text)
