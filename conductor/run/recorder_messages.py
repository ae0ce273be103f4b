"""What the conductor and its recorder process say to each other (picklable, over one socket).

The conductor sends requests (`OpenBag`, `Annotate`, `Progress`, `CloseBag`, `Quit`), each with an id; the
recorder answers each but `Annotate` with a `Reply` of the same id, and tells `Failed` by itself when a bag's
writing fails. `Ready` is its first word: its subscriptions exist.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from conductor.run.recorder import RecordedTopic, RecordingSummary, WriteFailure


@dataclass(frozen=True)
class Subscribe:
    """The recorder's start-up: the topics to take for the whole session, and the ROS domain."""

    topics: tuple[tuple[str, str], ...]
    domain_id: int | None
    depth: int


@dataclass(frozen=True)
class Ready:
    """The recorder's subscriptions exist (its pid, to report)."""

    pid: int


@dataclass(frozen=True)
class OpenBag:
    """Start writing every message taken from now on into a new bag."""

    id: int
    path: str
    topics: tuple[RecordedTopic, ...]
    custom_data: Mapping[str, str]
    compression: str | None


@dataclass(frozen=True)
class Annotate:
    """One annotation (JSON text) onto the open bag's /i3sa/events."""

    text: str
    t_ns: int


@dataclass(frozen=True)
class Progress:
    """Ask for the open bag's counts and loss so far."""

    id: int


@dataclass(frozen=True)
class CloseBag:
    """Close the open bag once every topic has delivered what the robot sent before `until_ns` (its clock)."""

    id: int
    final: Mapping[str, str] = field(default_factory=dict)
    until_ns: int = 0


@dataclass(frozen=True)
class Stall:
    """Hold the intake for `seconds` while DDS keeps receiving: a starved interpreter, for tests and benchmarks."""

    id: int
    seconds: float


@dataclass(frozen=True)
class Quit:
    """Close whatever is open and end the process."""

    id: int


@dataclass(frozen=True)
class Reply:
    """The answer to request `id`: `value` (a started time, a `RecordingSummary`, ...) or the `error` text."""

    id: int
    value: object = None
    error: str | None = None


@dataclass(frozen=True)
class Failed:
    """The open bag stopped on a write error."""

    failure: WriteFailure


__all__ = ["Annotate", "CloseBag", "Failed", "OpenBag", "Progress", "Quit", "Ready", "RecordingSummary", "Reply",
           "Stall", "Subscribe"]
