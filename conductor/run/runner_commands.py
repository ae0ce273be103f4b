"""The commands the runner's actor thread runs, in order: one named dataclass per command (not a lambda), so that
a reader, a log line or a tool sees what is queued and can follow it to the step it runs (`run(steps)`, a
method of `conductor.run.trial_steps.TrialSteps`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from conductor.run.monitor import MonitorEvent
from conductor.run.protocol import Outcome
from i3sa_records.event_kinds import EventKind

if TYPE_CHECKING:
    from conductor.run.trial_steps import TrialSteps


class Command(Protocol):
    """A step for the actor thread; its result is the caller's Future's."""

    def run(self, steps: TrialSteps) -> object: ...


@dataclass(frozen=True)
class StartTrial:
    """Open the bag, send the walk command, arm the monitor (`override`: despite a failed pre-flight)."""

    override: bool = False

    def run(self, steps: TrialSteps) -> object:
        return steps.start_trial(self.override)


@dataclass(frozen=True)
class OverridePreflight:
    """The operator overrides a failed pre-flight for the rest of the session."""

    problems: tuple[str, ...]

    def run(self, steps: TrialSteps) -> object:
        return steps.override_preflight(list(self.problems))


@dataclass(frozen=True)
class EnterOutcome:
    """The operator's outcome of the ended trial."""

    outcome: Outcome
    reason: str = ""
    note: str = ""

    def run(self, steps: TrialSteps) -> object:
        return steps.enter_outcome(self.outcome, self.reason, self.note)


@dataclass(frozen=True)
class ConfirmReset:
    """The robot is back at the start: call its reset service, set up the next trial."""

    def run(self, steps: TrialSteps) -> object:
        return steps.confirm_reset()


@dataclass(frozen=True)
class AddNote:
    """An operator note, into the bag too while a trial records."""

    text: str

    def run(self, steps: TrialSteps) -> object:
        return steps.note(self.text)


@dataclass(frozen=True)
class EndTrial:
    """End the recording trial with the detected outcome (`record`: and record that outcome at once)."""

    detected: Outcome
    reason: str
    record: bool = False

    def run(self, steps: TrialSteps) -> object:
        return steps.end_trial(self.detected, self.reason, record=self.record)


@dataclass(frozen=True)
class EndStopped:
    """End a trial the operator stopped (`done`: the robot had reported its walk done before the stop)."""

    reason: str
    done: bool

    def run(self, steps: TrialSteps) -> object:
        return steps.end_stopped(self.reason, self.done)


@dataclass(frozen=True)
class FindingEnds:
    """A terminal finding of the monitor ends the trial it was made in (if that trial still records)."""

    running: object  # the runner's bookkeeping of the trial the finding is about
    detected: Outcome
    finding: MonitorEvent
    record: bool = False

    def run(self, steps: TrialSteps) -> object:
        return steps.finding_ends(self.running, self.detected, self.finding, self.record)


@dataclass(frozen=True)
class Annotate:
    """An event of the current trial when it runs (of the session between trials), through the journal."""

    kind: EventKind
    payload: Mapping[str, object] = field(default_factory=dict)

    def run(self, steps: TrialSteps) -> object:
        return steps.annotate(self.kind, **self.payload)


@dataclass(frozen=True)
class Record:
    """An event of trial `trial_id` through the journal."""

    kind: EventKind
    trial_id: int | None
    payload: Mapping[str, object]

    def run(self, steps: TrialSteps) -> object:
        return steps.journal.record(self.kind, self.trial_id, self.payload)


@dataclass(frozen=True)
class CloseRecorder:
    """Close the recording trial's bag (the runner is closing)."""

    def run(self, steps: TrialSteps) -> object:
        return steps.close_recorder()
