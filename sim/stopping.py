"""Where a stop takes effect on the walk being streamed, and what the robot then does (pure, no ROS).

A stop is re-planned from a grid sample a margin ahead of the next one out, so that the stream can be held
there while the stop is planned. Whether there is anything to re-plan depends on the walk: one already
re-planned by a stop only goes on to rest, a walk on its last step ends anyway, and a robot that is falling
before the stop could take effect cannot stop walking at all. The sim's reply to stop names the case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from sim.streamer import Segment


class StopKind(Enum):
    """What a stop does to the walk being streamed."""

    REPLAN = "replan"  # hold the stream at `g_stop` and re-plan the walk to rest from there
    HALTING = "halting"  # the walk is already a stop's re-plan: it comes to rest at its end
    LAST_STEP = "last_step"  # nothing left to shorten: the walk ends with the step under way
    FALLING = "falling"  # the fall begins before the stop could take effect: it goes on to the ground


@dataclass(frozen=True)
class StopPoint:
    """A stop's kind; `t_stop` (s into the trial) and `g_stop` where a re-plan starts; `g_fall` where a fall does."""

    kind: StopKind
    t_stop: float
    g_stop: int
    g_fall: int | None = None


def stop_point(seg: Segment, g_next: int, rate: float, margin_s: float, halting: bool) -> StopPoint:
    """Where a stop asked for when grid sample `g_next` is the next out takes effect on `seg` (streamed at
    `rate` samples per sim second, `margin_s` sim seconds later); `halting`: `seg` is a stop's re-plan."""
    trial = seg.trial
    t_stop = (g_next - seg.g0) / rate + margin_s
    g_stop = seg.g0 + int(math.ceil(t_stop * rate))
    if trial.falling_by(t_stop):
        return StopPoint(StopKind.FALLING, t_stop, g_stop, seg.g0 + int(math.ceil(trial.fall_start * rate)))
    if halting and seg.end is not None:
        return StopPoint(StopKind.HALTING, t_stop, g_stop)
    if seg.end is None or g_stop >= seg.end or trial.plan is None:
        return StopPoint(StopKind.LAST_STEP, t_stop, g_stop)
    return StopPoint(StopKind.REPLAN, t_stop, g_stop)
