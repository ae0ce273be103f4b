"""A recording the analysis refused: which one and why, in one line, so that one bad trial never fails the others.

A per-recording task (the analysis of a trial, its EUROBENCH export) runs through `attempt(source, work)`: what
the recording makes fail comes back as a `Refusal` instead of an exception, so the other recordings of the same
call go on; the callers list the refusals beside their results. The reason is the error's own one-line message
(`i3sa_errors.user_message`: never a Python class name), naming the recording. A fault of the setup (the robot
config, the model) is not a refusal: it is raised before any recording is looked at.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

from i3sa_errors import I3saError, user_message

R = TypeVar("R")
log = logging.getLogger("i3sa.analysis")


@dataclass(frozen=True)
class Refusal:
    """A recording left out: `source` (its path) and `reason`, one line naming it; `trial_id` the database's id of
    the trial its job named (None for a recording analysed on its own)."""

    source: str
    reason: str
    trial_id: int | None = None


class RecordingRefused(ValueError, I3saError):
    """A recording whose data the analysis refuses (no contact ever, ...); also what `analysis.pipeline.analyze_paths`
    raises for the first refusal. The message names the recording."""


def refusal(source: str, exc: BaseException, trial_id: int | None = None) -> Refusal:
    """The `Refusal` of `source` for the error `exc` (its message, prefixed with the source unless it names it)."""
    text = user_message(exc)
    return Refusal(source, text if source in text else f"{source}: {text}", trial_id)


def attempt(source: str, work: Callable[[], R], trial_id: int | None = None) -> R | Refusal:
    """`work()`, or the `Refusal` of `source` (of trial `trial_id`) when it raises (an unexpected error's traceback
    is logged at debug)."""
    try:
        return work()
    except Exception as exc:  # noqa: BLE001 - whatever one recording makes fail must not fail the others
        if not isinstance(exc, (I3saError, ValueError, OSError)):
            log.debug("analysis of %s failed", source, exc_info=True)
        return refusal(source, exc, trial_id)
