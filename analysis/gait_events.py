"""EUROBENCH `gaitEvents.yaml`: heel-strike / toe-off times per foot, and their per-sample contact masks.

The file holds `l_heel_strike`, `l_toe_off`, `r_heel_strike`, `r_toe_off` as lists of seconds on the
trial's time base. Conversion to per-sample contact follows eb_hum_bench `gaitevents_to_framelist`:
an event time maps to frame `np.searchsorted(t, time)` (the first sample at or after it), and a foot is
in contact from a heel strike up to, but excluding, the next toe-off. The file is read as a source, by
`analysis.sources.gait_events_file`; this module imports no reader.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from analysis.number_format import tidy

KEYS = ("l_heel_strike", "l_toe_off", "r_heel_strike", "r_toe_off")


@dataclass(frozen=True)
class GaitEvents:
    """Touch-down (heel strike) and toe-off times in seconds, per foot, each sorted ascending."""

    l_heel_strike: tuple[float, ...]
    l_toe_off: tuple[float, ...]
    r_heel_strike: tuple[float, ...]
    r_toe_off: tuple[float, ...]

    def as_dict(self) -> dict[str, list[float]]:
        """The EUROBENCH key -> list-of-seconds mapping."""
        return {key: [float(x) for x in getattr(self, key)] for key in KEYS}


def write_gait_events(events: GaitEvents, path: str | Path) -> None:
    """Write the four keys as YAML block lists (the layout of the EUROBENCH examples), times at 9 digits."""
    Path(path).write_text(yaml.safe_dump(tidy(events.as_dict()), default_flow_style=False, sort_keys=False))


def contact_mask(t: np.ndarray, heel_strikes: tuple[float, ...], toe_offs: tuple[float, ...]) -> np.ndarray:
    """Per-sample contact of one foot: from each heel strike's frame up to, excluding, the next toe-off's frame.

    A toe-off before any heel strike means the foot was already down at the start; a last heel strike
    without a later toe-off keeps the foot down to the end.
    """
    n = t.shape[0]
    mask = np.zeros(n, dtype=bool)
    hs = np.searchsorted(t, np.asarray(heel_strikes, dtype=float))
    to = np.searchsorted(t, np.asarray(toe_offs, dtype=float))
    marks = sorted([(int(i), 1) for i in hs] + [(int(i), 0) for i in to])
    down_from = 0 if (marks and marks[0][1] == 0) else None
    for index, is_strike in marks:
        if is_strike and down_from is None:
            down_from = index
        elif not is_strike and down_from is not None:
            mask[down_from:index] = True
            down_from = None
    if down_from is not None:
        mask[down_from:] = True
    return mask


def events_to_contacts(events: GaitEvents, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(left, right) per-sample contact masks on the time base `t`."""
    return (
        contact_mask(t, events.l_heel_strike, events.l_toe_off),
        contact_mask(t, events.r_heel_strike, events.r_toe_off),
    )


def contacts_to_events(t: np.ndarray, left: np.ndarray, right: np.ndarray) -> GaitEvents:
    """Inverse of `events_to_contacts`: a heel strike where contact starts (sample 0 counts), a toe-off where it ends."""

    def edges(mask: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
        m = np.asarray(mask, dtype=bool)
        rise = np.flatnonzero(m[1:] & ~m[:-1]) + 1
        fall = np.flatnonzero(~m[1:] & m[:-1]) + 1
        if m.size and m[0]:
            rise = np.concatenate([[0], rise])
        return tuple(float(x) for x in t[rise]), tuple(float(x) for x in t[fall])

    lhs, lto = edges(left)
    rhs, rto = edges(right)
    return GaitEvents(lhs, lto, rhs, rto)
