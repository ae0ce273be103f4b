"""The typed events a session runner emits to its subscribers (a UI, a headless script, a test).

All are frozen dataclasses; `kind` names each for logs and JSON. Events are emitted from the runner's own
threads: a subscriber must be quick and thread-safe (a Textual app posts a message, a script uses a queue).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from conductor.run.protocol import Level, Outcome, Score
from conductor.run.topic_health import TopicHealth


@dataclass(frozen=True)
class TrialInfo:
    """The trial the runner is on: its database id, level, counted attempt, trial number and bag."""

    trial_id: int
    level: Level
    attempt: int
    trial_number: int
    bag_path: Path


@dataclass(frozen=True)
class SessionEvent:
    """Base of every runner event."""

    @property
    def kind(self) -> str:
        """The event's type name, for logs and JSON."""
        return type(self).__name__


@dataclass(frozen=True)
class SessionOpened(SessionEvent):
    """The session is open (new or resumed); `recovered` lists bags rebuilt at start-up."""

    session_id: str
    robot: str
    operator: str
    resumed: bool
    phase: str
    recovered: tuple[str, ...] = ()


@dataclass(frozen=True)
class HealthReport(SessionEvent):
    """Health of every configured topic (about once a second)."""

    topics: tuple[TopicHealth, ...]


@dataclass(frozen=True)
class PreflightReport(SessionEvent):
    """Whether a trial can start now, and if not, why; `duplicates` are the problems of more than one robot
    (or conductor) answering on the ROS domain, which no waiting fixes."""

    ok: bool
    problems: tuple[str, ...]
    duplicates: tuple[str, ...] = ()
    topics: tuple[TopicHealth, ...] = ()
    controller_ok: bool = False
    controller_detail: str = "not checked yet"
    disk_free_bytes: int | None = None
    disk_path: str = ""
    space_problem: str | None = None
    real_time_factor: tuple[float, float] | None = None
    """The simulator's [achieved, requested] clock report; None from a real robot."""


@dataclass(frozen=True)
class TrialReady(SessionEvent):
    """The next trial is set up and waits for `start_trial()`."""

    trial: TrialInfo


@dataclass(frozen=True)
class TrialStarted(SessionEvent):
    """Recording runs and the walk command was sent."""

    trial: TrialInfo
    command: str


@dataclass(frozen=True)
class Live(SessionEvent):
    """A live sample of the running trial (about 10 Hz)."""

    trial_id: int
    elapsed_s: float
    touchdowns: int
    expected_touchdowns: int
    tilt_deg: float
    cop_margin_m: float | None
    controller_status: str | None
    real_time_factor: tuple[float, float] | None = None


@dataclass(frozen=True)
class Fault(SessionEvent):
    """Something went wrong: `link_lost`, `fall`, `plan_failed`, `command_failed`, `stop_failed`, `reset_failed`,
    `recorder`.

    `stop_sent` tells whether the runner sent the stop command for it; whether the robot confirmed that stop
    follows as `StopSent` events.
    """

    fault: str
    message: str
    trial_id: int | None = None
    stop_sent: bool = False


@dataclass(frozen=True)
class StopSent(SessionEvent):
    """One stop call and the robot's answer: `success` only when the robot confirmed it.

    A failed stop is retried; `attempt` counts the calls of one request, `final` marks its last report.
    """

    reason: str
    success: bool
    message: str
    attempt: int = 1
    final: bool = True


@dataclass(frozen=True)
class LinkWarning(SessionEvent):
    """Something the operator should know that is not a fault: `conductor_lag` (a late burst the robot sent on
    time: this machine slowed the conductor) or `robot_gap` (the robot itself paused its sensors briefly)."""

    warning: str
    message: str
    trial_id: int | None = None


@dataclass(frozen=True)
class ControllerStatus(SessionEvent):
    """The walking controller reported a new status (`idle`, `planning`, `walking`, `done`, `fallen`)."""

    status: str


@dataclass(frozen=True)
class TrialEnded(SessionEvent):
    """The trial ended; `detected` is the conductor's proposal for the operator's outcome, unless
    `recorded_by_runner`: then the runner records that outcome itself (a link loss) and nobody is asked."""

    trial: TrialInfo
    detected: Outcome
    reason: str
    duration_s: float
    counts: dict[str, int] = field(default_factory=dict)
    recorded_by_runner: bool = False


@dataclass(frozen=True)
class OutcomeRecorded(SessionEvent):
    """The trial's outcome is stored; the protocol state moved on."""

    trial: TrialInfo
    outcome: Outcome
    reason: str
    note: str
    next_level_index: int
    next_attempt: int
    concluded: bool


@dataclass(frozen=True)
class ResetConfirmed(SessionEvent):
    """The operator confirmed the lift reset (and the robot's reset service answered)."""

    trial_id: int
    success: bool
    message: str


@dataclass(frozen=True)
class NoteAdded(SessionEvent):
    """An operator note was stored (and published on /i3sa/events)."""

    text: str
    trial_id: int | None


@dataclass(frozen=True)
class ProtocolConcluded(SessionEvent):
    """The protocol is over; `score` is the I3SA score."""

    score: Score
    reason: str
