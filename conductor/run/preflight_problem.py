"""A pre-flight problem and its kind: whether it may go away while the conductor waits, or needs someone to act.

Topics still silent, services not offered yet, rates not measured yet may all come right by themselves (a robot
that is starting up). Too little free disk for the next bag, a topic or service offered with another type, a stop
service that is the start service, a second robot or conductor on the ROS domain do not: waiting on them is a
hang. Front ends read the kind, not the text.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class ProblemKind(Enum):
    """What keeps a trial from starting; `may_resolve` when waiting can fix it, `label` for a narrow screen."""

    BUSY = ("runner busy", True)
    SILENT_TOPIC = ("topic silent", True)
    RATES_UNMEASURED = ("rates unmeasured", True)
    MISSING_SERVICE = ("service missing", True)
    WRONG_TYPE = ("wrong type", False)
    NO_STOP = ("no stop", False)  # the stop service is the start service, or started a walk this session
    DISK_SPACE = ("low disk", False)
    SECOND_ROBOT = ("2 robots", False)
    SECOND_CONDUCTOR = ("2 conductors", False)

    def __init__(self, label: str, may_resolve: bool) -> None:
        self.label = label
        self.may_resolve = may_resolve

    @property
    def duplicate(self) -> bool:
        """More than one robot or conductor answers: a process killed a moment ago looks like one until its
        DDS lease runs out, so an unattended run gives this kind a grace before it gives up."""
        return self in (ProblemKind.SECOND_ROBOT, ProblemKind.SECOND_CONDUCTOR)


@dataclass(frozen=True)
class Problem:
    """One pre-flight problem: its kind and the operator's words for it (those are logged with an override)."""

    kind: ProblemKind
    text: str

    @property
    def may_resolve(self) -> bool:
        """Whether waiting can fix it."""
        return self.kind.may_resolve


def labels(problems: tuple[Problem, ...] | list[Problem]) -> str:
    """The distinct kinds' short labels, in order (`low disk, 2 robots`)."""
    return ", ".join(dict.fromkeys(p.kind.label for p in problems))
