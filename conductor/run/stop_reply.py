"""Whether a stop stopped: a stop whose reply, or the robot's status after it, reports a walk begun failed (pure).

A stop service that is really a start (a config naming the start service, a remapped name, a controller that
took the call for another) answers like a start — `planning 10 steps of 0.200 m at 1.00 s` — and the robot's
status goes from rest to planning or walking. Either is a `stop_failed`, never a confirmation, and such a
service must not be called again: every further call would start another walk (`conductor.run.stop_line`).
"""

from __future__ import annotations

import re
from dataclasses import replace

from conductor.run.walking import CallResult

AT_REST = ("idle", "done", "fallen")
"""Controller statuses of a robot standing (or lying) still."""
WALK_BEGUN = ("planning", "walking")
"""Controller statuses of a robot that has begun a walk."""

WALK_REPLY = re.compile(r"\b(?:planning|walking|starting|started|beginning|begins|executing|taking)\b[^.;]*?"
                        r"\b\d+\s+(?:foot)?steps?\b", re.IGNORECASE)
"""A reply that says a walk of some number of steps is being planned or taken (`planning 10 steps of 0.200 m`)."""
STOP_WORDS = re.compile(r"\b(?:stop\w*|halt\w*|cancel\w*|abort\w*|at rest|standing still)\b", re.IGNORECASE)
"""A reply about stopping (`stopping: walking 1 more step, then at rest`) is a stop's, whatever else it says."""


def walk_in_reply(message: str) -> str | None:
    """The words of a stop's reply that report a walk begun (`planning 10 steps`), None for a stop's reply."""
    if STOP_WORDS.search(message):
        return None
    found = WALK_REPLY.search(message)
    return found.group(0) if found else None


def walk_begun(before: str | None, after: str | None) -> bool:
    """Whether the robot's status went from rest (`before`, when the stop was called) to a walk (`after`)."""
    return before in AT_REST and after in WALK_BEGUN


def started_walk_message(service: str, evidence: str) -> str:
    """What the operator reads when the stop service started a walk."""
    return (f"STOP FAILED: the stop service {service} started a walk ({evidence}): it is not a stop service."
            f" The robot may be walking: use its own emergency stop. No more stop calls go to {service} this"
            " session: set controller.stop_service in the robot's config to the controller's stop service")


def judge_stop(result: CallResult, service: str, before: str | None = None, after: str | None = None) -> CallResult:
    """`result` of a stop call, failed (`started_walk`) when its reply reports a walk, or when the robot's status
    went from rest (`before` the call) to a walk (`after` it); unchanged otherwise."""
    if not result.success:
        return result
    words = walk_in_reply(result.message)
    if words is not None:
        evidence = f"its reply: {result.message!r}"
    elif walk_begun(before, after):
        evidence = f"the robot was {before} and reports {after} after the call; its reply: {result.message!r}"
    else:
        return result
    return replace(result, success=False, started_walk=True, message=started_walk_message(service, evidence))
