"""A session's runner events as log lines under `i3sa.session`: what the session's log file holds.

The operator UI owns the terminal, so its log goes to `<data dir>/logs/run.log` (`conductor.log_setup.to_file`);
subscribing `log_event` to a runner puts every trial's start, end, outcome and reset there, with faults, stop
answers and warnings. The frequent events (live samples, topic health, pre-flight polls) stay out of it.
"""

from __future__ import annotations

import logging

from conductor.run import session_events as ev

log = logging.getLogger("i3sa.session")

QUIET = (ev.Live, ev.HealthReport, ev.PreflightReport)
"""Events too frequent for the log (several a second)."""


def trial_name(trial: ev.TrialInfo) -> str:
    """`trial 3 (25 %, attempt 2)`."""
    return f"trial {trial.trial_number} ({trial.level.percent} %, attempt {trial.attempt})"


def log_line(event: ev.SessionEvent) -> tuple[int, str] | None:
    """The level and text an event is logged with, None for the frequent ones."""
    if isinstance(event, QUIET):
        return None
    if isinstance(event, ev.SessionOpened):
        recovered = f"; recovered {', '.join(event.recovered)}" if event.recovered else ""
        return logging.INFO, (f"session {event.session_id} {'resumed' if event.resumed else 'opened'}: robot "
                              f"{event.robot}, operator {event.operator}, {event.phase}{recovered}")
    if isinstance(event, ev.TrialReady):
        return logging.INFO, f"{trial_name(event.trial)} ready"
    if isinstance(event, ev.TrialStarted):
        return logging.INFO, f"{trial_name(event.trial)} started; the walk command's answer: {event.command}"
    if isinstance(event, ev.TrialEnded):
        return logging.INFO, (f"{trial_name(event.trial)} ended after {event.duration_s:.1f} s: detected "
                              f"{event.detected.value} ({event.reason})")
    if isinstance(event, ev.OutcomeRecorded):
        reason = f": {event.reason}" if event.reason else ""
        return logging.INFO, f"{trial_name(event.trial)} recorded as {event.outcome.value}{reason}"
    if isinstance(event, ev.Fault):
        trial = f" (trial id {event.trial_id})" if event.trial_id is not None else ""
        return logging.ERROR, f"fault {event.fault}{trial}: {event.message}"
    if isinstance(event, ev.StopSent):
        answer = "confirmed" if event.success else "NOT confirmed"
        return (logging.INFO if event.success else logging.WARNING,
                f"stop ({event.reason}), call {event.attempt}: {answer}: {event.message}")
    if isinstance(event, ev.LinkWarning):
        return logging.WARNING, f"{event.warning.replace('_', ' ')}: {event.message}"
    if isinstance(event, ev.ResetConfirmed):
        return logging.INFO, f"lift reset confirmed (trial id {event.trial_id}): {event.message}"
    if isinstance(event, ev.NoteAdded):
        return logging.INFO, f"note: {event.text}"
    if isinstance(event, ev.ProtocolConcluded):
        return logging.INFO, f"protocol concluded: {event.reason}"
    if isinstance(event, ev.ControllerStatus):
        return logging.DEBUG, f"controller status {event.status}"
    return logging.DEBUG, event.kind


def log_event(event: ev.SessionEvent) -> None:
    """Log one runner event (subscribe this to a runner; quick and thread-safe)."""
    line = log_line(event)
    if line is not None:
        log.log(*line)


def log_override(problems: list[str]) -> None:
    """The operator started trials despite a failed pre-flight: logged with what was wrong."""
    log.warning("pre-flight overridden by the operator despite: %s", "; ".join(problems) or "nothing named")
