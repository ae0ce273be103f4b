"""How an unattended run waits on a failed pre-flight: a bounded time for what may still come right, and not at
all for what waiting will not fix (plain logic over successive reports and the clock; the autopilot acts on it).

A robot still starting (topics silent, services not offered) is waited on for `wait_s`, with a line every
`REPORT_EVERY_S` saying what is still missing. A problem no waiting fixes (too little disk, a wrong topic type)
ends the wait once it has held for `CONFIRM_S`; a second robot or conductor after `DUPLICATE_GRACE_S`. A pass
that follows a failure must hold for `SETTLE_S` before the trial starts: topics that have just come up have
their rates measured over a window they only partly fill, and the next bag is sized from those rates.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # kept light: `i3sa run` reads WAIT_S for its --help before anything heavy is imported
    from conductor.run.preflight_problem import Problem
    from conductor.run.session_events import PreflightReport

WAIT_S = 120.0
"""How long a robot that is not ready is waited for before each trial, by default (`i3sa run --wait`)."""
REPORT_EVERY_S = 10.0
FIRST_REPORT_S = 1.0
"""The first line after this long: a robot still being discovered at the start is not worth one."""
CONFIRM_S = 1.0
"""An unresolvable problem must hold this long (a rate window): a burst of late messages can inflate one
measurement of the rates, and so one estimate of the next bag."""
SETTLE_S = 1.5
"""A rate window (1 s) and a few checks more: by then the rates of topics that have just come up are whole."""
DUPLICATE_GRACE_S = 30.0
"""A process killed without closing stays in DDS discovery until its lease runs out (20 s by default): a second
robot seen for less than this may be the ghost of a crashed one."""


class Verdict(Enum):
    """What the unattended run does with a pre-flight report."""

    START = "start"
    WAIT = "wait"
    END = "end"


@dataclass(frozen=True)
class Decision:
    """A verdict, and the line to say now (None: nothing new to say)."""

    verdict: Verdict
    say: str | None = None


class PreflightWait:
    """Judges successive pre-flight reports of one wait (see the module docstring); `judge` is called with each."""

    def __init__(self, wait_s: float, report_every_s: float = REPORT_EVERY_S,
                 first_report_s: float = FIRST_REPORT_S, confirm_s: float = CONFIRM_S,
                 settle_s: float = SETTLE_S, duplicate_grace_s: float = DUPLICATE_GRACE_S) -> None:
        self.wait_s = wait_s
        self.report_every_s = report_every_s
        self.first_report_s = first_report_s
        self.confirm_s = confirm_s
        self.settle_s = settle_s
        self.duplicate_grace_s = duplicate_grace_s
        self._reset()

    def _reset(self) -> None:
        """A trial starts: the next failure starts a new wait."""
        self._since: float | None = None  # the first failed report of this wait
        self._blocked_since: float | None = None  # the first report of an unbroken run with an unresolvable problem
        self._passed_since: float | None = None  # the first report of an unbroken run of passes after a failure
        self._reports = 0
        self._warned_grace = False

    def judge(self, report: PreflightReport, now: float) -> Decision:
        """The verdict on `report`, checked at monotonic time `now`."""
        if report.ok:
            return self._passed(now)
        self._passed_since = None
        if self._since is None:
            self._since = now
        blocking = report.unresolvable
        if blocking:
            return self._blocked(blocking, now)
        self._blocked_since = None
        waited = now - self._since
        missing = "; ".join(p.text for p in report.waiting_on) or "; ".join(report.problems)
        if waited >= self.wait_s:
            return Decision(Verdict.END, f"gave up after waiting {self.wait_s:g} s for the robot: {missing}")
        due = self.first_report_s if self._reports == 0 else self._reports * self.report_every_s
        if waited < due:
            return Decision(Verdict.WAIT)
        self._reports += 1
        return Decision(Verdict.WAIT, f"waiting for the robot ({waited:.0f} s of {self.wait_s:g} s): {missing}")

    def _passed(self, now: float) -> Decision:
        """Start at once when nothing failed in this wait; after a failure, once the pass has held `settle_s`."""
        if self._since is not None:
            if self._passed_since is None:
                self._passed_since = now
            if now - self._passed_since < self.settle_s:
                return Decision(Verdict.WAIT)
        self._reset()
        return Decision(Verdict.START)

    def _blocked(self, blocking: tuple[Problem, ...], now: float) -> Decision:
        """End once an unresolvable problem has held its time; until then say, once, why a duplicate waits."""
        if self._blocked_since is None:
            self._blocked_since = now
        held = now - self._blocked_since
        texts = "; ".join(p.text for p in blocking)
        only_duplicates = all(p.kind.duplicate for p in blocking)
        grace = self.duplicate_grace_s if only_duplicates else self.confirm_s
        if held >= grace:
            seen = f", seen for {held:.0f} s" if only_duplicates else ""
            return Decision(Verdict.END, f"cannot start a trial: {texts} (will not resolve by waiting{seen})")
        if only_duplicates and not self._warned_grace:
            self._warned_grace = True
            return Decision(Verdict.WAIT, f"refusing to start a trial in {grace:g} s unless it goes (a robot killed a"
                            f" moment ago stays in DDS discovery until its lease ends): {texts}")
        return Decision(Verdict.WAIT)
