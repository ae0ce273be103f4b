"""The feet's wrenches against the legs' kinematics: which foot is down, and when it lands and lifts.

Two recording mistakes leave every stream looking healthy on its own: the left and right wrench topics (or the
legs' joints) swapped, and one stream's clock offset from the others by less than the header-stamp checks see
(`analysis.recording_checks` tolerates 0.25 s). Both show against the joint angles: in single support the foot
the wrenches say is in the air must be the higher one, and a foot's force rises through the contact threshold
when its sole stops moving, and falls through it when the sole starts moving again. Heights and motions are of
one sole relative to the other in world axes (`SoleTrack.relative`), which the base position reconstructed from
those very contacts does not enter. Without foot motion (a robot standing still, the synthetic test walk) the
checks find nothing either way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.events import ContactEvents, FootEvents, debounce
from analysis.plausibility.findings import Finding, Severity
from analysis.plausibility.soles import SoleTrack, runs
from analysis.plausibility.streams import StreamNames

CLEARANCE = 0.005
MIN_PHASES = 3
SWAPPED_SHARE = 0.75
MOTION_SHARE = 0.3
MIN_SPEED = 0.05
SMOOTH_S = 0.05
MIN_MOTION_S = 0.06
MAX_OFFSET_S = 0.1
SEARCH_STEP_SHARE = 0.45
SEARCH_LIMIT_S = 0.5
MIN_EVENTS = 3


def swing_clearances(track: SoleTrack, events: ContactEvents) -> np.ndarray:
    """Per single-support phase of the wrenches, the mean height of the swing sole above the stance sole, m."""
    single = events.left ^ events.right
    out = []
    for a, b in runs(single):
        height = track.relative[a:b, 2]  # left above right
        out.append(float(np.mean(height if events.right[a] else -height)))
    return np.asarray(out)


def swapped_feet(track: SoleTrack, events: ContactEvents, names: StreamNames) -> list[Finding]:
    """Refuse when in most single-support phases the foot the wrenches call the swing foot is the lower one.

    Phases whose mean clearance is under `CLEARANCE` (5 mm) say nothing (feet at one height); of the others, at
    least `MIN_PHASES` (3) and `SWAPPED_SHARE` (75 %) must have the swing sole below the stance sole. In the REEM-C
    runs and the simulator every such phase has it above (by 1-6 cm); swapped feet put it below in all of them.
    """
    clearance = swing_clearances(track, events)
    decisive = clearance[np.abs(clearance) >= CLEARANCE]
    below = decisive[decisive < 0]
    if decisive.size < MIN_PHASES or below.size < SWAPPED_SHARE * decisive.size:
        return []
    depth = float(np.median(below))
    return [Finding(
        "feet-swapped", Severity.REFUSE, f"{names.left_wrench}, {names.right_wrench}", depth, 0.0,
        f"in {below.size} of {decisive.size} single-support phases the foot that {names.left_wrench} and "
        f"{names.right_wrench} show in the air is {-depth * 100:.1f} cm below the stance foot by the joint angles "
        f"(median): the left and right wrench topics, or the legs' joints, are swapped")]


def motion_edges(track: SoleTrack) -> tuple[np.ndarray, np.ndarray] | None:
    """(start times, stop times) of the soles' relative motion: the relative speed (smoothed over `SMOOTH_S`) above
    `MOTION_SHARE` of its 95th percentile, debounced like the contacts; None when the soles hardly move (95th
    percentile under `MIN_SPEED`)."""
    t = track.t
    if t.size < 5:
        return None
    dt = float(np.median(np.diff(t)))
    width = max(1, int(round(SMOOTH_S / dt))) | 1
    kernel = np.ones(width) / width
    smooth = np.column_stack([np.convolve(track.relative[:, i], kernel, mode="same") for i in range(3)])
    speed = np.linalg.norm(np.gradient(smooth, t, axis=0), axis=1)
    fast = float(np.percentile(speed, 95))
    if fast < MIN_SPEED:
        return None
    moving = debounce(speed > MOTION_SHARE * fast, max(2, int(math.ceil(MIN_MOTION_S / dt))))
    change = np.diff(moving.astype(np.int8))
    return t[np.flatnonzero(change == 1) + 1], t[np.flatnonzero(change == -1) + 1]


def event_lags(times: np.ndarray, edges: np.ndarray, search: float) -> np.ndarray:
    """Each event's time minus the nearest edge within `search` s (events without one left out)."""
    if edges.size == 0 or times.size == 0:
        return np.zeros(0)
    nearest = edges[np.argmin(np.abs(edges[None, :] - times[:, None]), axis=1)]
    lag = times - nearest
    return np.asarray(lag[np.abs(lag) <= search])


@dataclass(frozen=True)
class FootOffset:
    """How late a foot's wrench events come after the motion edges: toe-offs, touch-downs and their mean, s."""

    toe_off: float
    touch_down: float
    events: int

    @property
    def offset(self) -> float:
        """The stream offset: the mean of the two medians (the speed threshold is crossed after a toe-off and before
        a touch-down by about as much, so that bias cancels)."""
        return (self.toe_off + self.touch_down) / 2


def foot_offset(foot: FootEvents, starts: np.ndarray, stops: np.ndarray, search: float) -> FootOffset | None:
    """The `FootOffset` of one foot, or None with fewer than `MIN_EVENTS` matched toe-offs or touch-downs."""
    to = event_lags(foot.to_time, starts, search)
    td = event_lags(foot.td_time, stops, search)
    if to.size < MIN_EVENTS or td.size < MIN_EVENTS:
        return None
    return FootOffset(float(np.median(to)), float(np.median(td)), int(to.size + td.size))


def stream_offset(track: SoleTrack, events: ContactEvents, names: StreamNames) -> list[Finding]:
    """Refuse a foot wrench whose contact events are more than `MAX_OFFSET_S` (0.1 s) out of step with the joints.

    A toe-off is paired with the nearest start of relative sole motion, a touch-down with the nearest stop, within
    `SEARCH_STEP_SHARE` (45 %) of the median step time (at most 0.5 s), so an event is never paired with the
    neighbouring step's edge. Measured offsets: REEM-C runs |offset| <= 0.03 s at their 50 Hz, the simulator
    <= 0.005 s; a wrench clock 0.2 s off reads 0.17-0.23 s. Longer offsets the header-stamp checks refuse.
    """
    edges = motion_edges(track)
    touchdowns = np.sort(np.concatenate([events.left_events.td_time, events.right_events.td_time]))
    if edges is None or touchdowns.size < 2:
        return []
    search = min(SEARCH_LIMIT_S, SEARCH_STEP_SHARE * float(np.median(np.diff(touchdowns))))
    findings = []
    for name, foot in ((names.left_wrench, events.left_events), (names.right_wrench, events.right_events)):
        measured = foot_offset(foot, edges[0], edges[1], search)
        if measured is None or abs(measured.offset) <= MAX_OFFSET_S:
            continue
        off = measured.offset
        findings.append(Finding(
            "stream-offset", Severity.REFUSE, name, off, MAX_OFFSET_S,
            f"{name} is {abs(off):.2f} s {'behind' if off > 0 else 'ahead of'} {names.joints}: its touch-downs and "
            f"toe-offs come {abs(off):.2f} s {'after' if off > 0 else 'before'} the soles stop and start moving by "
            f"the joint angles (median over {measured.events} events; bound {MAX_OFFSET_S:g} s): a sensor clock "
            "offset?"))
    return findings
