"""Textual messages that carry the session runner's events into the app (posted from any thread).

Each wraps one `conductor.run.session_events` event as `.event`; the class only names the handler
(`on_fault`, `on_trial_ended`, ...), the fields are the event's.
"""

from __future__ import annotations

from typing import Generic, TypeVar

from textual.message import Message

from conductor.run import session_events as ev

E = TypeVar("E", bound=ev.SessionEvent)


class SessionEventMessage(Message, Generic[E]):
    """A runner event delivered to the app."""

    def __init__(self, event: E) -> None:
        super().__init__()
        self.event = event


class TrialStarted(SessionEventMessage[ev.TrialStarted]):
    """The recording runs and the walking command was sent."""


class TrialEnded(SessionEventMessage[ev.TrialEnded]):
    """The trial ended (completion, fall, stop, link loss); the event's `detected` is the monitor's outcome."""


class Fault(SessionEventMessage[ev.Fault]):
    """A fault the operator must see at once (link loss, fall)."""


class LinkWarning(SessionEventMessage[ev.LinkWarning]):
    """A warning that is not a fault (the conductor's own lag, a brief pause of the robot's sensors)."""


class ControllerStatus(SessionEventMessage[ev.ControllerStatus]):
    """The walking controller's new status."""


class HealthUpdate(SessionEventMessage[ev.HealthReport]):
    """A fresh topic health snapshot."""


class ProtocolConcluded(SessionEventMessage[ev.ProtocolConcluded]):
    """The protocol has ended (level failed or all levels completed)."""


class OutcomeRecordedByRunner(SessionEventMessage[ev.OutcomeRecorded]):
    """The runner recorded a trial's outcome itself (link loss, failed command): no operator entry needed."""


class StopAnswered(SessionEventMessage[ev.StopSent]):
    """The robot's answer to one stop call (a request's first failure also comes as a Fault; it is retried)."""


FORWARDED: dict[type[ev.SessionEvent], type[SessionEventMessage]] = {
    ev.TrialStarted: TrialStarted,
    ev.TrialEnded: TrialEnded,
    ev.Fault: Fault,
    ev.LinkWarning: LinkWarning,
    ev.ControllerStatus: ControllerStatus,
    ev.HealthReport: HealthUpdate,
    ev.ProtocolConcluded: ProtocolConcluded,
    ev.StopSent: StopAnswered,
}
"""The runner events the app hears, by type, with the message each arrives as (`OutcomeRecorded` only when
the runner recorded it by itself: the adapter decides)."""


def ended_detail(event: ev.TrialEnded) -> str:
    """What the outcome dialog says about how the trial ended: the reason, its length, the messages recorded,
    and the streams that lost more than 0.1 % of their messages (by the robot's header stamps)."""
    text = f"{event.reason}; {event.duration_s:.1f} s, {sum(event.counts.values())} messages recorded"
    lossy = event.loss.lossy() if event.loss is not None else {}
    return f"{text}; {event.loss.describe()}" if lossy else text
