"""The reference's phase split of a run: contacts from gaitEvents.yaml, phases, the crop, and the steps per phase.

As eb_hum_bench does it (`gait_event_conversion.gaitevents_to_framelist`, `environment.Robot.assign_phase`,
`truncate_gait(remove_ds=True, remove_hs=True)`, `truncate_step_list`):
- an event maps to the frame `searchsorted(t, time)`; a foot's i-th heel strike is paired with its i-th toe-off
  *by position*: down from the strike up to (excluding) the toe-off, to the end when the toe-offs have run out,
  and a pair whose toe-off comes first clears the foot's contact before the strike;
- phases: single support per foot, double support split by the preceding single support (`analysis.phases`);
- the crop drops the initial and final double support and the first and last half-step: at the front, the first
  single-support run of the right foot — but nothing when the left foot has the first single support (the
  reference's `crop_start_end_halfstep` looks at the samples before it); at the back, the last single-support run;
- a step is a run of consecutive samples of one phase lying within the crop; its indices count from the first
  kept sample. A crop whose front index is 0 is not applied at all (the reference tests it for truth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.gait_events import GaitEvents
from analysis.phases import Phase, phases_from_contacts
from analysis.sources.errors import SourceError

PHASE_KEYS = {"fl_single": Phase.SS_L, "fr_single": Phase.SS_R, "fl_double": Phase.DS_FL, "fr_double": Phase.DS_FR}


@dataclass(frozen=True)
class GaitSplit:
    """The kept samples (`keep`, a slice of the run), their phase codes, and each phase key's steps."""

    keep: slice
    phase: np.ndarray
    steps: dict[str, list[np.ndarray]]


def foot_contact(t: np.ndarray, heel_strikes: tuple[float, ...], toe_offs: tuple[float, ...]) -> np.ndarray:
    """(n,) contact of one foot by the reference's pairing of the i-th heel strike with the i-th toe-off."""
    down = np.zeros(t.shape[0], dtype=bool)
    strikes = np.searchsorted(t, np.asarray(heel_strikes, dtype=float))
    offs = np.searchsorted(t, np.asarray(toe_offs, dtype=float))
    for i in range(max(strikes.size, offs.size)):
        strike = int(strikes[min(i, strikes.size - 1)])
        if i >= offs.size:
            down[strike:] = True
        elif strike < offs[i]:
            down[strike:offs[i]] = True
        elif strike > offs[i]:
            down[:strike] = False
    return down


def _first_false(flags: np.ndarray) -> int:
    """Index of the first False (0 when every flag is True: pandas' idxmin of an all-True run)."""
    return int(np.argmin(flags))


def crop(phase: np.ndarray) -> tuple[int, int]:
    """(front, back): the reference keeps samples front + 1 .. back (see the module docstring)."""
    fl, fr = phase == Phase.SS_L, phase == Phase.SS_R
    n = phase.size
    start = min(int(np.argmax(fl)), int(np.argmax(fr))) - 1
    end = max(n - int(np.argmax(fl[::-1])), n - int(np.argmax(fr[::-1])))
    front = -1 if fl[start + 1] else start + 1 + _first_false(fr[start + 1:]) - 1
    last = fl if fl[end - 1] else fr
    back = end - 1 - _first_false(last[end - 1::-1])
    return front, back


def split(t: np.ndarray, events: GaitEvents, where: str) -> GaitSplit:
    """The reference's split of a run with time base `t`; `where` names the events file in errors."""
    for side, strikes in (("left", events.l_heel_strike), ("right", events.r_heel_strike)):
        if not strikes:
            raise SourceError(where, f"no {side} heel strike: the reference PI cannot split such a run")
    left = foot_contact(t, events.l_heel_strike, events.l_toe_off)
    right = foot_contact(t, events.r_heel_strike, events.r_toe_off)
    phase = phases_from_contacts(left, right)
    for side, code in (("left", Phase.SS_L), ("right", Phase.SS_R)):
        if not np.any(phase == code):
            raise SourceError(where, f"no {side} single support: the reference PI cannot crop such a run")
    front, back = crop(phase)
    applied = front != 0
    keep = slice(front + 1, back + 1) if applied else slice(0, phase.size)
    kept = phase[keep]
    if kept.size < 2:
        raise SourceError(where, "fewer than 2 samples left after the reference's crop of the first and last "
                                 "half-steps: too few steps")
    flight = np.flatnonzero(kept == Phase.FLIGHT)
    if flight.size:
        at = t[keep][flight[0]]
        raise SourceError(where, f"no foot in contact at t = {at:.3f} s, inside the cropped gait (the reference PI "
                                 "stops on such a sample)")
    steps = {}
    for key, code in PHASE_KEYS.items():
        idx = np.flatnonzero(phase == code)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) != 1) + 1) if idx.size else []
        if applied:
            runs = [r - (front + 1) for r in runs if r.min() >= front and r.max() <= back]
        steps[key] = runs
    return GaitSplit(keep, kept, steps)
