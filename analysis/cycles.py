"""Complete gait cycles TO_R(n)..TO_R(n+1), their time normalisation, and the fall cycle aligned to their phases.

A cycle runs from a right toe-off to the next one: SS-L (right swing), DS after right touch-down, SS-R,
DS after left touch-down (indicators.md §11). Cropping (§2): the initial and final double support lie outside
every TO_R..TO_R window; the first half-step (from the first toe-off to that foot's touch-down) and the last
(from the last toe-off to the final touch-down) are excluded by keeping only cycles that start at or after the
first half-step's touch-down and end at or before the last toe-off. A cycle must contain, in order, exactly
TD_R, TO_L, TD_L (anything else - a pause, a flight, a stumble - drops it).

The fall cycle [DECISION] (the paper's Fig. 4: the fall trial drawn up to its tipping point, in the same
normalised cycle as the successful trials): the fall trial's last, incomplete cycle runs from its last TO_R
before the tipping time (or, when it tipped before any TO_R, from its first toe-off) to the tipping time
(`analysis.fall_detection`). It is normalised piecewise, phase by phase: each gait event it reached (TD_R, TO_L,
TD_L, in cycle order) is put at the mean position of that event in the level's successful cycles
(`PhaseLayout`), times in between linearly; the phase it tipped in is stretched by that phase's mean duration,
so the curve ends at the tipping fraction (`FallCycle.tipping`), at most the next event's position. So the fall
lines up with the phases of the successful trials instead of being stretched to s = 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from analysis.events import ContactEvents

SAMPLES = 101
CYCLE_EVENTS = ("to_r", "td_r", "to_l", "td_l")  # the order of the gait events in a cycle
NOMINAL_DOUBLE_SUPPORT = 0.2  # share of a step in double support, for a fall with no cycle to align to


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
    for a, b in zip(re.to_index[:-1], re.to_index[1:], strict=True):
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


def phase_times(t: np.ndarray, cycle: Cycle) -> tuple[float, float, float, float, float]:
    """Times (s) of a cycle's TO_R, TD_R, TO_L, TD_L and next TO_R."""
    return (float(t[cycle.start]), float(t[cycle.td_r]), float(t[cycle.to_l]), float(t[cycle.td_l]),
            float(t[cycle.stop]))


@dataclass(frozen=True)
class PhaseLayout:
    """Where TO_R, TD_R, TO_L, TD_L sit in the normalised cycle (`fractions`, the first 0) and how long the phase
    each one starts lasts (`durations`, s): the frame a fall cycle is aligned to; `source` says whose cycles."""

    fractions: tuple[float, float, float, float]
    durations: tuple[float, float, float, float]
    source: str

    @property
    def double_support(self) -> tuple[tuple[float, float], ...]:
        """The two double-support windows of the normalised cycle: TD_R..TO_L and TD_L..1."""
        return (self.fractions[1], self.fractions[2]), (self.fractions[3], 1.0)

    def position(self, k: int) -> float:
        """s of the k-th event in cycle order (4 is the next TO_R, s = 1)."""
        return self.fractions[k] if k < 4 else 1.0


def layout_of(times: Sequence[Sequence[float]], source: str) -> PhaseLayout | None:
    """The mean layout of cycles given by their `phase_times`; None without cycles."""
    if not times:
        return None
    arr = np.asarray(times, dtype=float)
    durations = np.diff(arr, axis=1)
    fractions = (arr[:, :4] - arr[:, :1]) / (arr[:, 4:] - arr[:, :1])
    return PhaseLayout(_four(fractions.mean(axis=0)), _four(durations.mean(axis=0)), source)


def _four(values: np.ndarray) -> tuple[float, float, float, float]:
    """The four phase figures (one per event of a cycle) as floats."""
    a, b, c, d = (float(x) for x in values)
    return a, b, c, d


def nominal_layout(step_time: float, double_support: float = NOMINAL_DOUBLE_SUPPORT) -> PhaseLayout:
    """A symmetric cycle of two steps of `step_time`, each `double_support` of it in double support."""
    swing, ds = (1.0 - double_support) * step_time, double_support * step_time
    half = 0.5 * (1.0 - double_support)
    return PhaseLayout((0.0, half, 0.5, 0.5 + half), (swing, ds, swing, ds), f"nominal ({step_time:g} s steps)")


@dataclass(frozen=True)
class FallWindow:
    """The fall trial's last, incomplete cycle: the gait events it reached as (kind, time), in cycle order (the
    first is where the window starts), and the tipping time (s)."""

    events: tuple[tuple[str, float], ...]
    tipping_time: float

    @property
    def start(self) -> float:
        """Time the window starts (s)."""
        return self.events[0][1]


def fall_window(t: np.ndarray, events: ContactEvents, tipping_time: float) -> FallWindow | None:
    """The fall cycle up to `tipping_time` (module docstring); None when the robot never lifted a foot before it."""
    le, re = events.left_events, events.right_events
    timed = sorted((float(t[i]), kind) for kind, index in
                   (("to_r", re.to_index), ("td_r", re.td_index), ("to_l", le.to_index), ("td_l", le.td_index))
                   for i in index if t[i] < tipping_time)
    toes = [(time, kind) for time, kind in timed if kind in ("to_r", "to_l")]
    right_toes = [item for item in toes if item[1] == "to_r"]
    if not toes:
        return None
    first = right_toes[-1] if right_toes else toes[0]
    reached = [(first[1], first[0])]
    k = CYCLE_EVENTS.index(first[1])
    for time, kind in timed:
        if time <= first[0]:
            continue
        k += 1
        if k >= len(CYCLE_EVENTS) or kind != CYCLE_EVENTS[k]:
            break
        reached.append((kind, time))
    return FallWindow(tuple(reached), float(tipping_time))


def fall_knots(window: FallWindow, layout: PhaseLayout) -> tuple[np.ndarray, np.ndarray]:
    """(times, s) of the piecewise map of a fall window onto `layout`; the last pair is the tipping point."""
    times = [time for _, time in window.events]
    ks = [CYCLE_EVENTS.index(kind) for kind, _ in window.events]
    s = [layout.position(k) for k in ks]
    last, nxt = layout.position(ks[-1]), layout.position(ks[-1] + 1)
    spent = (window.tipping_time - times[-1]) / max(layout.durations[ks[-1]], 1e-9)
    tip = last + (nxt - last) * min(1.0, spent)
    if window.tipping_time > times[-1]:
        times.append(window.tipping_time)
        s.append(tip)
    return np.asarray(times), np.asarray(s)


def normalise_fall(t: np.ndarray, values: np.ndarray, window: FallWindow,
                   layout: PhaseLayout) -> tuple[np.ndarray, np.ndarray]:
    """(s, values) of a fall window aligned to `layout`: the 101-point grid's s within the window, then exactly
    the tipping fraction; `values` (n,) on the time base `t`, interpolated in time over its finite samples."""
    knot_t, knot_s = fall_knots(window, layout)
    grid = np.linspace(0.0, 1.0, SAMPLES)
    inside = grid[(grid >= knot_s[0] - 1e-12) & (grid < knot_s[-1] - 1e-12)]
    s = np.concatenate([inside, knot_s[-1:]])
    at = np.interp(s, knot_s, knot_t)
    v = np.asarray(values, dtype=float)
    keep = (t >= knot_t[0] - 1e-9) & (t <= knot_t[-1] + (t[1] - t[0] if t.size > 1 else 0.0)) & np.isfinite(v)
    out = np.interp(at, t[keep], v[keep]) if keep.sum() >= 2 else np.full(s.shape, np.nan)
    return s, out
