"""The thread that watches the link during a session: it feeds the monitored samples to the recording trial's
monitor, judges the link's gaps (`conductor.run.liveness`), says what a link loss was once the link comes back,
stops the robot on a fall or a link loss, and emits the live and health events.

What it finds that must be recorded or must end a trial goes to the actor thread as a command
(`conductor.run.runner_commands`): the watch itself writes nothing.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future

from conductor.run.live_tap import LiveTap
from conductor.run.liveness import CONDUCTOR_KINDS, GapSummary, link_loss_cause, summarize_gaps
from conductor.run.monitor import MonitorEvent, link_lost_message
from conductor.run.protocol import Outcome
from conductor.run.runner_commands import Annotate, Command, FindingEnds, Record
from conductor.run.session_events import Fault, HealthReport, LinkWarning, Live, SessionEvent
from i3sa_records.event_kinds import EventKind

LAG_WARNING_PERIOD_S = 5.0
"""At most one warning of each gap kind this often (every gap is still recorded as an event)."""
LOSS_CAUSE_WINDOW_S = 30.0
"""How long after a link loss the first burst that arrives is taken to say what the loss was."""


class LinkWatch:
    """The watch thread's loop and what it does with each finding (module docstring)."""

    def __init__(self, link, tap: LiveTap, timeouts, closing: threading.Event, *,
                 running: Callable[[], object], emit: Callable[[SessionEvent], SessionEvent],
                 submit: Callable[[Command], Future], send_stop: Callable[[str], Future]) -> None:
        self.link = link
        self.tap = tap
        self.timeouts = timeouts
        self.closing = closing
        self.running = running  # the runner's bookkeeping of the recording trial, or None
        self.emit = emit
        self.submit = submit
        self.send_stop = send_stop
        self.lag_events = 0
        self._lag_warned: dict[str, float] = {}
        self._lost: tuple[int | None, float] | None = None  # (trial, monotonic time) of the last link loss

    def run(self) -> None:
        """Decode the monitored samples, check the link, emit live and health events."""
        last_live = last_health = 0.0
        while not self.closing.is_set():
            samples = self.tap.drain(self.timeouts.watch_period)
            running = self.running()
            findings: list[MonitorEvent] = []
            for sample in samples:
                if running is not None and not running.ended:
                    findings += self.tap.feed(running.monitor, sample)
            now = time.monotonic()
            gaps = self.link.take_gaps()
            if self._lost is not None and now - self._lost[1] > LOSS_CAUSE_WINDOW_S:
                self._lost = None
            if self._lost is not None and gaps:
                trial_id, self._lost = self._lost[0], None
                self._explain_loss(trial_id, summarize_gaps(gaps))
            elif running is not None and not running.ended:
                for summary in summarize_gaps(gaps):
                    self._on_gaps(running, summary)
            if running is not None and not running.ended:
                if running.since_ns is not None:
                    watched = (time.time_ns() - running.since_ns) / 1e9
                    findings += running.monitor.check_link(time.time_ns() / 1e9, self.link.silence(), watched)
                for finding in findings:
                    if finding.terminal:
                        self._on_finding(running, finding)
                if now - last_live >= self.timeouts.live_period:
                    last_live = now
                    self._emit_live(running)
            if now - last_health >= self.timeouts.health_period:
                last_health = now
                self.emit(HealthReport(tuple(self.link.health())))

    def _on_gaps(self, running, summary: GapSummary) -> None:
        """Receive gaps of a recording trial: the conductor's lag is a warning, the robot's pause is noted."""
        self.lag_events += summary.kind in CONDUCTOR_KINDS
        self.submit(Annotate(EventKind(summary.kind), summary.payload()))
        now = time.monotonic()
        if now - self._lag_warned.get(summary.kind, -math.inf) >= LAG_WARNING_PERIOD_S:
            self._lag_warned[summary.kind] = now
            self.emit(LinkWarning(summary.kind, summary.describe(), running.info.trial_id))

    def _explain_loss(self, trial_id: int | None, summaries: list[GapSummary]) -> None:
        """The first burst after a link loss: recorded with the aborted trial, and the operator told its cause."""
        cause, message = link_loss_cause(summaries)
        payload = {"cause": cause, "topics": {t: g for s in summaries for t, g in s.payload()["topics"].items()}}
        self.submit(Record(EventKind.LINK_LOSS_CAUSE, trial_id, payload))
        self.emit(LinkWarning(EventKind.LINK_LOSS_CAUSE.value, message, trial_id))

    def _emit_live(self, running) -> None:
        margin = self.tap.support_margin()
        monitor = running.monitor
        rtf = self.link.real_time_factor
        self.emit(Live(running.info.trial_id, time.monotonic() - running.started, monitor.touchdowns,
                       monitor.expected, monitor.tilt, margin, monitor.status,
                       None if rtf is None else (rtf.achieved, rtf.requested), self.tap.intake_times(monitor)))

    def _on_finding(self, running, finding: MonitorEvent) -> None:
        """A terminal finding of the monitor: stop at once on a fall or link loss, then end the trial (actor)."""
        trial_id = running.info.trial_id
        if finding.kind == "completed":
            self.submit(FindingEnds(running, Outcome.SUCCESS, finding))
        elif finding.kind == "fall":
            self.emit(Fault("fall", f"fall detected ({finding.detail.get('by')})", trial_id, stop_sent=True))
            self.send_stop("fall detected")
            self.submit(FindingEnds(running, Outcome.FALL, finding))
        elif finding.kind == "link_lost":
            self._lost = (trial_id, time.monotonic())
            self.emit(Fault("link_lost", link_lost_message(finding.detail), trial_id, stop_sent=True))
            self.send_stop("link lost")
            self.submit(FindingEnds(running, Outcome.ABORTED, finding, record=True))
        elif finding.kind == "plan_failed":
            self.emit(Fault("plan_failed", "the controller could not plan the walk (status planning, then idle; "
                                           "its log says why): the robot did not walk", trial_id, stop_sent=False))
            self.submit(FindingEnds(running, Outcome.ABORTED, finding, record=True))
