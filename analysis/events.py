"""Contact detection from the feet's normal forces, and touch-down / toe-off events (indicators.md §2).

A foot is in contact while F_z >= 10 N (the I3SA paper's threshold). Debounce: contact and no-contact runs
shorter than `min_duration` (default 60 ms, never fewer than 2 samples) are merged into their neighbours, blips
first, then drop-outs. Why 60 ms: impact ringing and noise near the threshold flip the mask for a few ms to
tens of ms around a touch-down, and the REEM-C logs show 40 ms (2-sample) lift-off blips of a loaded foot
mid-stance (run 14/1, t = 8.5 s) that 40 ms would keep; the shortest genuine phases of walking (double support
at the largest steps, >= 0.1 s; swing, >= 0.3 s) are well above 60 ms. At the 50 Hz of the REEM-C data it is
the spec's 3-sample example. The first and last runs are kept whatever their length (they are cut by the
recording, not by the gait). Event times are refined to the linear 10 N crossing between the two samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.gait_events import GaitEvents

CONTACT_THRESHOLD = 10.0  # N
MIN_DURATION = 0.06  # s


@dataclass(frozen=True)
class FootEvents:
    """One foot's touch-downs and toe-offs: sample indices (first sample of the new state) and refined times."""

    td_index: np.ndarray
    to_index: np.ndarray
    td_time: np.ndarray
    to_time: np.ndarray


@dataclass(frozen=True)
class ContactEvents:
    """Both feet's debounced contact masks and events."""

    left: np.ndarray
    right: np.ndarray
    left_events: FootEvents
    right_events: FootEvents

    def gait_events(self, t: np.ndarray) -> GaitEvents:
        """EUROBENCH heel-strike/toe-off lists; a foot down at the first sample counts as a heel strike at t[0]."""

        def strikes(mask: np.ndarray, ev: FootEvents) -> tuple[float, ...]:
            times = ev.td_time.tolist()
            return tuple(([float(t[0])] if mask[0] else []) + times)

        return GaitEvents(strikes(self.left, self.left_events), tuple(self.left_events.to_time.tolist()),
                          strikes(self.right, self.right_events), tuple(self.right_events.to_time.tolist()))


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start indices and lengths of the constant runs of a boolean mask."""
    change = np.flatnonzero(mask[1:] != mask[:-1]) + 1
    starts = np.concatenate([[0], change])
    lengths = np.diff(np.concatenate([starts, [mask.size]]))
    return starts, lengths


def debounce(mask: np.ndarray, min_samples: int) -> np.ndarray:
    """Flip interior runs shorter than `min_samples`: first short contact blips, then short drop-outs."""
    out = np.asarray(mask, dtype=bool).copy()
    for value in (True, False):
        starts, lengths = _runs(out)
        for k, (s, n) in enumerate(zip(starts, lengths, strict=True)):
            if 0 < k < len(starts) - 1 and out[s] == value and n < min_samples:
                out[s: s + n] = not value
    return out


def _crossing_times(t: np.ndarray, fz: np.ndarray, index: np.ndarray, threshold: float) -> np.ndarray:
    """Sub-sample time where F_z crosses `threshold` between samples index-1 and index (sample time if flat)."""
    if index.size == 0:
        return np.zeros(0)
    f0, f1 = fz[index - 1], fz[index]
    denom = f1 - f0
    frac = np.where(np.abs(denom) > 1e-12, (threshold - f0) / np.where(denom == 0, 1, denom), 1.0)
    frac = np.clip(frac, 0.0, 1.0)
    times: np.ndarray = t[index - 1] + frac * (t[index] - t[index - 1])
    return times


def foot_events(t: np.ndarray, fz: np.ndarray, mask: np.ndarray, threshold: float = CONTACT_THRESHOLD) -> FootEvents:
    """Touch-downs (mask rises) and toe-offs (mask falls) of one foot."""
    td = np.flatnonzero(mask[1:] & ~mask[:-1]) + 1
    to = np.flatnonzero(~mask[1:] & mask[:-1]) + 1
    return FootEvents(td, to, _crossing_times(t, fz, td, threshold), _crossing_times(t, fz, to, threshold))


def detect_contacts(t: np.ndarray, fz_left: np.ndarray, fz_right: np.ndarray,
                    threshold: float = CONTACT_THRESHOLD, min_duration: float = MIN_DURATION) -> ContactEvents:
    """Debounced contact masks (F_z >= threshold) and TD/TO events of both feet."""
    t = np.asarray(t, dtype=float)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    min_samples = max(2, int(np.ceil(min_duration / dt - 1e-9)))
    masks = [debounce(np.asarray(f) >= threshold, min_samples) for f in (fz_left, fz_right)]
    return ContactEvents(masks[0], masks[1], foot_events(t, np.asarray(fz_left), masks[0], threshold),
                         foot_events(t, np.asarray(fz_right), masks[1], threshold))


def contacts_from_masks(t: np.ndarray, left: np.ndarray, right: np.ndarray) -> ContactEvents:
    """`ContactEvents` from given masks (e.g. a recording's gaitEvents.yaml), event times at the samples."""
    left, right = np.asarray(left, dtype=bool), np.asarray(right, dtype=bool)

    def events(mask: np.ndarray) -> FootEvents:
        td = np.flatnonzero(mask[1:] & ~mask[:-1]) + 1
        to = np.flatnonzero(~mask[1:] & mask[:-1]) + 1
        return FootEvents(td, to, t[td], t[to])

    return ContactEvents(left, right, events(left), events(right))
