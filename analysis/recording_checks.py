"""Checks that a recording's streams belong together before anything is averaged: spans, clocks, gaps, contact.

Stated tolerances (README "Damaged recordings"):
- every stream (CSV file, bag topic) starts and ends within `SPAN_TOLERANCE_S` (0.25 s) of the reference stream
  (pos.csv, the joint states); a time column in milliseconds shows as a span about 1000 times too long;
- in a bag, each topic's header stamps keep the same offset to its receive times as the joint states' do, within
  `CLOCK_TOLERANCE_S` (1 s), and advance at the same rate within `RATE_TOLERANCE` (20 %): a topic stamped by
  another clock, shifted, or in other units is out of step;
- a gap is a step between two samples longer than `GAP_PERIODS` (5) median sample periods and `GAP_MIN_S`
  (50 ms); gaps are reported as warnings and no gait cycle that overlaps one is used;
- a foot whose normal force never reaches the contact threshold never touched the ground: both feet so is
  refused (no contact ever), one foot is a warning; a total normal force negative most of the time (an inverted
  sensor axis) is refused.
Pure functions on arrays; the readers and `analysis.pipeline` raise or report what they return.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

SPAN_TOLERANCE_S = 0.25
CLOCK_TOLERANCE_S = 1.0
RATE_TOLERANCE = 0.2
GAP_PERIODS = 5
GAP_MIN_S = 0.05

Interval = tuple[float, float]


@dataclass(frozen=True)
class StreamTimes:
    """One stream's sample times in seconds (a shared origin), and for bags its receive times on that origin."""

    name: str
    t: np.ndarray
    received: np.ndarray | None = None


def span_problems(reference: StreamTimes, others: Sequence[StreamTimes]) -> list[str]:
    """Why each of `others` does not cover the reference's span (within `SPAN_TOLERANCE_S`); [] when all do."""
    problems = []
    r0, r1 = float(reference.t[0]), float(reference.t[-1])
    for s in others:
        s0, s1 = float(s.t[0]), float(s.t[-1])
        if abs(s0 - r0) <= SPAN_TOLERANCE_S and abs(s1 - r1) <= SPAN_TOLERANCE_S:
            continue
        ratio = (s1 - s0) / (r1 - r0) if r1 > r0 else float("inf")
        if 500 <= ratio <= 2000 or 1 / 2000 <= ratio <= 1 / 500:
            which = s.name if ratio > 1 else reference.name
            problems.append(f"{which}: its time spans {ratio if ratio > 1 else 1 / ratio:.0f} times the other "
                            f"streams' ({s.name} {s0:.3f}..{s1:.3f} vs {reference.name} {r0:.3f}..{r1:.3f}): "
                            "time in milliseconds instead of seconds?")
        else:
            problems.append(f"{s.name} covers {s0:.2f}..{s1:.2f} s but {reference.name} {r0:.2f}..{r1:.2f} s: the "
                            f"streams are out of step or of different lengths (tolerance {SPAN_TOLERANCE_S} s)")
    return problems


def clock_problems(reference: StreamTimes, others: Sequence[StreamTimes]) -> list[str]:
    """Bag topics whose stamps drift from their receive times unlike the reference's (see the module docstring)."""
    ref = _clock(reference)
    if ref is None:
        return []
    problems = []
    for s in others:
        clock = _clock(s)
        if clock is None:
            continue
        rate = clock[1] / ref[1]
        if abs(rate - 1) > RATE_TOLERANCE:
            hint = " (milliseconds instead of seconds?)" if 500 <= rate <= 2000 or 1 / 2000 <= rate <= 1 / 500 else ""
            problems.append(f"{s.name}: its header stamps advance {rate:.3g} times as fast as {reference.name}'s "
                            f"against the bag's receive times{hint}")
        elif abs(clock[0] - ref[0]) > CLOCK_TOLERANCE_S:
            problems.append(f"{s.name} is {clock[0] - ref[0]:+.2f} s out of step with {reference.name} (header stamps "
                            f"against receive times; tolerance {CLOCK_TOLERANCE_S} s)")
    return problems


def _clock(s: StreamTimes) -> tuple[float, float] | None:
    """(median receive delay, stamp span / receive span) of a stream, or None without usable receive times."""
    if s.received is None or s.received.size < 2 or s.received[-1] - s.received[0] < 1.0:
        return None
    return float(np.median(s.received - s.t)), float((s.t[-1] - s.t[0]) / (s.received[-1] - s.received[0]))


def find_gaps(t: np.ndarray) -> list[Interval]:
    """The (start, end) of every step of `t` longer than `GAP_PERIODS` median periods and `GAP_MIN_S`."""
    if t.size < 3:
        return []
    steps = np.diff(t)
    limit = max(GAP_PERIODS * float(np.median(steps)), GAP_MIN_S)
    return [(float(t[k]), float(t[k + 1])) for k in np.flatnonzero(steps > limit)]


def gap_warnings(gaps: dict[str, list[Interval]]) -> tuple[list[Interval], list[str]]:
    """(merged gap intervals, one warning per distinct gap naming the streams that have it)."""
    by_interval: dict[Interval, list[str]] = {}
    for name, intervals in gaps.items():
        for a, b in intervals:
            by_interval.setdefault((round(a, 2), round(b, 2)), []).append(name)
    warnings = [f"gap of {b - a:.2f} s at {a:.2f}..{b:.2f} s in {', '.join(names)} (interpolated over; no gait cycle "
                "overlapping it is used)" for (a, b), names in sorted(by_interval.items())]
    return merge(sorted(i for intervals in gaps.values() for i in intervals)), warnings


def merge(intervals: Sequence[Interval]) -> list[Interval]:
    """Sorted, overlapping intervals merged."""
    out: list[Interval] = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def overlaps(window: Interval, gaps: Sequence[Interval]) -> bool:
    """Whether the time window (start, stop) overlaps any gap."""
    return any(a < window[1] and b > window[0] for a, b in gaps)


def contact_problems(source: str, left_fz: np.ndarray, right_fz: np.ndarray,
                     threshold: float) -> tuple[str | None, list[str]]:
    """(refusal when neither foot ever reaches `threshold` N or the total force is mostly negative, warnings for a
    foot that never reaches it)."""
    never = []
    for side, fz in (("left", left_fz), ("right", right_fz)):
        peak = float(np.max(fz)) if fz.size else 0.0
        if peak < threshold:
            hint = ""
            if fz.size and float(np.min(fz)) <= -threshold:
                hint = "; its normal force is negative (sensor z axis inverted?)"
            never.append(f"{side} foot (normal force at most {peak:.1f} N, contact threshold {threshold:g} N{hint})")
    if len(never) == 2:
        return f"{source}: no contact ever: neither foot touched the ground: {'; '.join(never)}", []
    total = float(np.median(left_fz + right_fz)) if left_fz.size else 0.0
    if total < -threshold:
        return (f"{source}: the feet's total normal force is negative most of the time (median {total:.1f} N): "
                "the force sensors' z axes are inverted, or the wrench columns are swapped"), []
    return None, [f"no contact ever on the {never[0]}"] if never else []
