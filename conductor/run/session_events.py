"""The typed events a session runner emits to its subscribers (a UI, a headless script, a test).

All are frozen dataclasses; `kind` names each for logs and JSON. Events are emitted from the runner's own
threads: a subscriber must be quick and thread-safe (a Textual app posts a message, a script uses a queue).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from analysis.message_loss import LossReport
from conductor.run.preflight_problem import Problem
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
    """Whether a trial can start now, and if not, why. `issues` are the `problems` with their kinds (what waiting
    may fix, what it will not); `duplicates` the texts of more than one robot or conductor on the ROS domain."""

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
    issues: tuple[Problem, ...] = ()
    disk_needed_bytes: int | None = None
    """The free space the next trial needs (`disk_space.MARGIN` times its expected bag); None before it is known."""

    @property
    def unresolvable(self) -> tuple[Problem, ...]:
        """The problems waiting will not fix."""
        return tuple(p for p in self.issues if not p.may_resolve)

    @property
    def waiting_on(self) -> tuple[Problem, ...]:
        """The problems that may go away by themselves."""
        return tuple(p for p in self.issues if p.may_resolve)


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
class IntakeTimes:
    """When the samples the trial's monitor took were stamped and taken, for times from the trial's start and
    for how far the conductor lags the robot.

    Robot stamps (`*_stamp_ns`) are the header stamps, on the robot's clock (a simulator's slips behind the
    wall and runs at its speed factor); receive times (`*_received_ns`) and `taken_ns` are this machine's
    system clock.
    """

    first_stamp_ns: int | None = None
    """The header stamp of the first sensor sample of the trial: the trial's zero on the robot's clock."""
    stamp_ns: int | None = None
    """The header stamp of the newest sensor sample taken."""
    lag_s: float = 0.0
    """How long after its receipt the newest sample was taken by the monitor: the runner's intake lag."""
    status_received_ns: int | None = None
    """When the controller's latest status arrived."""
    touchdown_received_ns: int | None = None
    """When the sample that counted the latest touch-down arrived."""
    taken_ns: int | None = None
    """When these times were read (the event's making)."""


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
    intake: IntakeTimes | None = None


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
    time: this machine slowed the conductor), `conductor_stall` (the conductor itself was held up and missed what
    the robot sent meanwhile) or `robot_gap` (the robot itself paused its sensors briefly)."""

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
    loss: LossReport | None = None  # the recording's account so far: messages expected and recorded per topic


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
    reset_needed: bool = True  # False: the robot never moved (a refused or unanswered start), no lift reset asked
    recording: LossReport | None = None  # the closed bag's account: messages expected and recorded per topic
    bag_kept: str = ""  # a bag whose directory was lost while it recorded: where what it recorded is, or why not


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
