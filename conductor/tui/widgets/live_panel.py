"""The live trial panel: elapsed time, touch-downs against the expected count, base tilt, and a sparkline of
the CoP's distance to the base of support (positive inside the support polygon)."""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Sparkline, Static

SPARK_SAMPLES = 120


@dataclass(frozen=True)
class LiveReading:
    """One live sample as the panel shows it (the runner's live events are converted to this)."""

    elapsed: float
    touchdowns: int
    tilt_deg: float
    cop_margin: float | None
    """CoP distance to the base-of-support edge, m, positive inside; None while no foot is loaded."""
    robot_status: str | None = None
    """What the walking controller reports (`walking`, `done`, `fallen`), None without a status topic."""
    real_time_factor: tuple[float, float] | None = None
    """A simulator's (achieved, requested) speed, None from a real robot."""


def clock_text(rtf: tuple[float, float] | None) -> str:
    """`3.4× of 4×`, with a warning when the simulator slips below 90 % of its requested speed."""
    if rtf is None:
        return ""
    achieved, requested = rtf
    slipping = "  SLIPPING: this machine is too busy" if achieved < 0.9 * requested else ""
    return f"{achieved:.2g}× of {requested:g}×{slipping}"


class LivePanel(Vertical):
    """Shows the latest reading and the recent CoP margin history; fed with `add_readings`."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.expected_steps = 0
        self.status = "ready"
        self._margins: deque[float] = deque(maxlen=SPARK_SAMPLES)
        self._last: LiveReading | None = None

    def compose(self) -> ComposeResult:
        yield Static(id="live-figures")
        yield Static("CoP distance to BoS (cm)", id="live-spark-label")
        yield Sparkline([], id="live-spark")

    def on_mount(self) -> None:
        self._refresh_all()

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
        if r is None:
            text = (f"status   {self.status}\nelapsed  –\ntouch-downs  – / {self.expected_steps}\n"
                    f"tilt     –\nCoP–BoS  –")
        else:
            margin = "–" if r.cop_margin is None else f"{r.cop_margin * 100:+.1f} cm"
            low = f" (min {min(self._margins):+.1f})" if self._margins else ""
            robot = f" ({r.robot_status})" if r.robot_status else ""
            clock = f"  sim {clock_text(r.real_time_factor)}" if r.real_time_factor else ""
            text = (f"status   {self.status}{robot}\nelapsed  {r.elapsed:6.2f} s{clock}\n"
                    f"touch-downs  {r.touchdowns} / {self.expected_steps}\n"
                    f"tilt     {r.tilt_deg:5.1f}°\nCoP–BoS  {margin}{low}")
        figures.update(text)
