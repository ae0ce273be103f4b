"""Complete gait cycles TO_R(n)..TO_R(n+1), their time normalisation, and the fall trial's tipping time.

A cycle runs from a right toe-off to the next one: SS-L (right swing), DS after right touch-down, SS-R,
DS after left touch-down (indicators.md §11). Cropping (§2): the initial and final double support lie outside
every TO_R..TO_R window; the first half-step (from the first toe-off to that foot's touch-down) and the last
(from the last toe-off to the final touch-down) are excluded by keeping only cycles that start at or after the
first half-step's touch-down and end at or before the last toe-off. A cycle must contain, in order, exactly
TD_R, TO_L, TD_L (anything else - a pause, a flight, a stumble - drops it).

Tipping time of a fall [DECISION]: the first sample, after the robot starts walking, at which the base tilt
(angle between the base z axis and the vertical) exceeds `tilt_threshold` (default 10°), or at which the CoP has
stayed within `edge_margin` (5 mm) of the base-of-support edge or outside it for `edge_time` (0.1 s) while in
single support - whichever comes first. A walking robot keeps its base within a few degrees of upright and
its CoP off the sole edge except briefly at heel-strike/toe-off; both are the onset of rotation about the
foot edge. The fall "cycle" runs from the last TO_R before the tipping time to the tipping time, normalised by
the trial's median cycle duration (so it ends part-way along 0..1; later points are NaN).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.events import ContactEvents

SAMPLES = 101


@dataclass(frozen=True)
class Cycle:
    """One gait cycle as sample indices: start (TO_R), td_r, to_l, td_l, stop (next TO_R), all on the trial time base."""

    start: int
    td_r: int
    to_l: int
    td_l: int
    stop: int

    @property
    def table2_window(self) -> slice:
        """Right swing plus the double support after it: [TO_R, TO_L)."""
        return slice(self.start, self.to_l)


def gait_cycles(events: ContactEvents) -> list[Cycle]:
    """The complete, cropped gait cycles of a trial (module docstring)."""
    le, re = events.left_events, events.right_events
    toes = np.concatenate([le.to_index, re.to_index])
    if toes.size == 0:
        return []
    first_to = int(toes.min())
    first_foot = le if first_to in le.to_index else re
    later_td = first_foot.td_index[first_foot.td_index > first_to]
    if later_td.size == 0:
        return []
    first_half_end = int(later_td[0])
    last_to = int(toes.max())
    cycles = []
    for a, b in zip(re.to_index[:-1], re.to_index[1:]):
        if a < first_half_end or b > last_to:
            continue
        td_r = re.td_index[(re.td_index > a) & (re.td_index < b)]
        to_l = le.to_index[(le.to_index > a) & (le.to_index < b)]
        td_l = le.td_index[(le.td_index > a) & (le.td_index < b)]
        if td_r.size == 1 and to_l.size == 1 and td_l.size == 1 and td_r[0] < to_l[0] < td_l[0]:
            cycles.append(Cycle(int(a), int(td_r[0]), int(to_l[0]), int(td_l[0]), int(b)))
    return cycles


def normalise(t: np.ndarray, values: np.ndarray, start: int, stop: int, duration: float | None = None) -> np.ndarray:
    """Samples [start, stop] of `values` ((n,) or (n, k)) at s = (t - t_start)/duration on np.linspace(0, 1, 101).

    `duration` defaults to t[stop] - t[start]; a longer one (the fall cycle) leaves NaN past the data.
    Non-finite samples are skipped (interpolated across); a column with fewer than 2 finite samples is NaN.
    """
    t_seg = t[start: stop + 1]
    s = (t_seg - t_seg[0]) / (duration if duration is not None else t_seg[-1] - t_seg[0])
    grid = np.linspace(0.0, 1.0, SAMPLES)
    v = np.asarray(values)[start: stop + 1]
    flat = v.reshape(v.shape[0], -1)
    out = np.full((SAMPLES, flat.shape[1]), np.nan)
    inside = grid <= s[-1] + 1e-12
    for i in range(flat.shape[1]):
        ok = np.isfinite(flat[:, i])
        if ok.sum() >= 2:
            out[inside, i] = np.interp(grid[inside], s[ok], flat[ok, i])
    return out.reshape((SAMPLES, *v.shape[1:]))


def base_tilt(quat: np.ndarray) -> np.ndarray:
    """(n,) angle (rad) between the base z axis and the world vertical, from (n, 4) quaternions (x, y, z, w)."""
    x, y = quat[:, 0], quat[:, 1]
    n = np.linalg.norm(quat, axis=1)
    cos_tilt = 1.0 - 2.0 * (x * x + y * y) / (n * n)
    return np.arccos(np.clip(cos_tilt, -1.0, 1.0))


def tipping_index(t: np.ndarray, tilt: np.ndarray, d_bp: np.ndarray, single_support: np.ndarray, walk_start: int = 0,
                  tilt_threshold: float = np.radians(10.0), edge_margin: float = 0.005, edge_time: float = 0.1) -> int | None:
    """First sample of tipping after `walk_start` (module docstring), or None if the robot never tips."""
    candidates = []
    over = np.flatnonzero(tilt[walk_start:] > tilt_threshold)
    if over.size:
        candidates.append(walk_start + int(over[0]))
    at_edge = single_support & ~(np.nan_to_num(d_bp, nan=np.inf) > edge_margin)
    at_edge[:walk_start] = False
    k = walk_start
    n = t.size
    while k < n:
        if at_edge[k]:
            j = k
            while j + 1 < n and at_edge[j + 1]:
                j += 1
            if t[j] - t[k] >= edge_time:
                candidates.append(k)
                break
            k = j + 1
        else:
            k += 1
    return min(candidates) if candidates else None


def fall_cycle(events: ContactEvents, tip: int, cycles: list[Cycle]) -> tuple[int, int] | None:
    """(start, stop) of the last TO_R before the tipping sample and the tipping sample, or None."""
    before = events.right_events.to_index[events.right_events.to_index < tip]
    if before.size == 0:
        return None
    return int(before[-1]), int(tip)


def median_duration(t: np.ndarray, cycles: list[Cycle]) -> float | None:
    """Median cycle duration (s), None without cycles."""
    if not cycles:
        return None
    return float(np.median([t[c.stop] - t[c.start] for c in cycles]))
