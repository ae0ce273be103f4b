"""Textual messages that carry the session runner's events into the app (posted from any thread)."""

from __future__ import annotations

from collections.abc import Sequence

from textual.message import Message

from conductor.tui.widgets.topic_health import HealthLike


class TrialStarted(Message):
    """The recording runs and the walking command was sent."""

    def __init__(self, detail: str = "") -> None:
        super().__init__()
        self.detail = detail


class TrialEnded(Message):
    """The trial ended (completion, fall, stop, link loss); `detected` is the monitor's outcome."""

    def __init__(self, detected: str | None, detail: str = "") -> None:
        super().__init__()
        self.detected = detected
        self.detail = detail


class Fault(Message):
    """A fault the operator must see at once (link loss, fall); `stop_sent` when the runner sent stop for it."""

    def __init__(self, kind: str, message: str, trial_id: int | None = None, stop_sent: bool = False) -> None:
        super().__init__()
        self.kind = kind
        self.message = message
        self.trial_id = trial_id
        self.stop_sent = stop_sent


class LinkWarning(Message):
    """A warning that is not a fault (the conductor's own lag, a brief pause of the robot's sensors)."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__()
        self.kind = kind
        self.message = message


class ControllerStatus(Message):
    """The walking controller's new status."""

    def __init__(self, status: str) -> None:
        super().__init__()
        self.status = status


class HealthUpdate(Message):
    """A fresh topic health snapshot."""

    def __init__(self, topics: Sequence[HealthLike]) -> None:
        super().__init__()
        self.topics = topics


class ProtocolConcluded(Message):
    """The protocol has ended (level failed or all levels completed)."""

    def __init__(self, reason: str) -> None:
        super().__init__()
        self.reason = reason


class OutcomeRecordedByRunner(Message):
    """The runner recorded a trial's outcome itself (link loss, failed command): no operator entry needed."""

    def __init__(self, outcome: str, reason: str) -> None:
        super().__init__()
        self.outcome = outcome
        self.reason = reason


class StopAnswered(Message):
    """The robot's answer to one stop call (a request's first failure also comes as a Fault; it is retried)."""

    def __init__(self, success: bool, message: str, attempt: int = 1, final: bool = True) -> None:
        super().__init__()
        self.success = success
        self.message = message
        self.attempt = attempt
        self.final = final
