"""Checks that a recording's streams belong together before anything is averaged: spans, clocks, gaps, contact.

Stated tolerances (README "Damaged recordings"):
- every CSV file starts and ends within `SPAN_TOLERANCE_S` (0.25 s) of pos.csv; a time column in milliseconds
  shows as a span about 1000 times too long;
- a bag is judged on its header stamps (the robot's clock), never on the receive times the conductor wrote beside
  them: how late the conductor took a stream is its lag, a note with its size (`lag_notes`, above `LAG_NOTE_S`),
  not damage. Its topics are analysed over the span all of them cover (`bag_span`): a topic that starts late
  or ends early by more than `SPAN_TOLERANCE_S` trims the others to it with a warning naming it and by how much,
  up to `TRIM_LIMIT_S` (3 s, more than a busy conductor lags); beyond that, or offset by the same amount at both
  ends (another clock, shifted), or not overlapping at all, or in milliseconds, the bag is refused naming the topic;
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
TRIM_LIMIT_S = 3.0
LAG_NOTE_S = 0.5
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
        problems.append(_milliseconds(reference, s) or _different_spans(reference, s, SPAN_TOLERANCE_S))
    return problems


def _milliseconds(reference: StreamTimes, s: StreamTimes) -> str | None:
    """Why `s` or the reference looks timed in milliseconds (its span ~1000 times the other's), else None."""
    r0, r1, s0, s1 = float(reference.t[0]), float(reference.t[-1]), float(s.t[0]), float(s.t[-1])
    ratio = (s1 - s0) / (r1 - r0) if r1 > r0 else float("inf")
    if not (500 <= ratio <= 2000 or 1 / 2000 <= ratio <= 1 / 500):
        return None
    which = s.name if ratio > 1 else reference.name
    return (f"{which}: its time spans {ratio if ratio > 1 else 1 / ratio:.0f} times the other streams' ({s.name} "
            f"{s0:.3f}..{s1:.3f} vs {reference.name} {r0:.3f}..{r1:.3f}): time in milliseconds instead of seconds?")


def _different_spans(reference: StreamTimes, s: StreamTimes, tolerance: float) -> str:
    r0, r1, s0, s1 = float(reference.t[0]), float(reference.t[-1]), float(s.t[0]), float(s.t[-1])
    return (f"{s.name} covers {s0:.2f}..{s1:.2f} s but {reference.name} {r0:.2f}..{r1:.2f} s: the streams are out "
            f"of step or of different lengths (tolerance {tolerance} s)")


@dataclass(frozen=True)
class BagSpan:
    """The span of a bag to analyse (s, the streams' origin) and a warning per topic trimmed to it; or `problem`,
    why the header stamps say the topics do not belong together (then `span` is None)."""

    span: Interval | None
    warnings: tuple[str, ...] = ()
    problem: str | None = None


def bag_span(reference: StreamTimes, others: Sequence[StreamTimes], optional: Sequence[str] = ()) -> BagSpan:
    """The span every topic's header stamps cover, judged against the reference's (module docstring).

    Topics named in `optional` (an IMU, an odometry) narrow the span only where they fall short of the others by
    more than `SPAN_TOLERANCE_S` (within it they are held at their ends), so an undamaged bag keeps the span of
    its required topics exactly.
    """
    for s in others:
        problem = _header_problem(reference, s)
        if problem:
            return BagSpan(None, problem=problem)
    streams = [reference, *others]
    required = [s for s in streams if s.name not in optional]
    start = max(float(s.t[0]) for s in required)
    stop = min(float(s.t[-1]) for s in required)
    for s in streams:
        if s.name in optional:
            start = max(start, float(s.t[0])) if float(s.t[0]) > start + SPAN_TOLERANCE_S else start
            stop = min(stop, float(s.t[-1])) if float(s.t[-1]) < stop - SPAN_TOLERANCE_S else stop
    first = min(streams, key=lambda s: float(s.t[0]))
    last = max(streams, key=lambda s: float(s.t[-1]))
    warnings = []
    for s in streams:
        late, early = float(s.t[0]) - float(first.t[0]), float(last.t[-1]) - float(s.t[-1])
        if late > SPAN_TOLERANCE_S:
            warnings.append(f"{s.name} starts {late:.2f} s after {first.name} (at {float(s.t[0]):.2f} s): "
                            f"trimmed to the span all topics cover, {start:.2f}..{stop:.2f} s")
        if early > SPAN_TOLERANCE_S:
            warnings.append(f"{s.name} ends {early:.2f} s before {last.name} (at {float(s.t[-1]):.2f} s, "
                            f"{last.name} at {float(last.t[-1]):.2f} s): trimmed to the span all topics cover, "
                            f"{start:.2f}..{stop:.2f} s")
    return BagSpan((start, stop), tuple(warnings))


def _header_problem(reference: StreamTimes, s: StreamTimes) -> str | None:
    """Why the header stamps of `s` and the reference cannot be one recording's, else None."""
    r0, r1, s0, s1 = float(reference.t[0]), float(reference.t[-1]), float(s.t[0]), float(s.t[-1])
    ms = _milliseconds(reference, s)
    if ms:
        return ms
    if s0 >= r1 or r0 >= s1:
        return (f"{s.name} covers {s0:.2f}..{s1:.2f} s but {reference.name} {r0:.2f}..{r1:.2f} s: their header "
                "stamps do not overlap, the streams are out of step (stamped by different clocks?)")
    d0, d1 = s0 - r0, s1 - r1
    if d0 * d1 > 0 and min(abs(d0), abs(d1)) > SPAN_TOLERANCE_S and abs(d0 - d1) <= SPAN_TOLERANCE_S:
        return (f"{s.name} is {(d0 + d1) / 2:+.2f} s out of step with {reference.name} (header stamps {s0:.2f}..{s1:.2f}"
                f" s against {r0:.2f}..{r1:.2f} s, offset alike at both ends: stamped by another clock?)")
    if max(abs(d0), abs(d1)) > TRIM_LIMIT_S:
        return _different_spans(reference, s, TRIM_LIMIT_S)
    return None


def lag_notes(streams: Sequence[StreamTimes]) -> list[str]:
    """A note of how late the conductor received the streams, when one lagged its header stamps by more than
    `LAG_NOTE_S` beyond the quickest delivery seen in the bag (which holds any offset between the two clocks)."""
    lags = {s.name: s.received - s.t for s in streams if s.received is not None and s.received.size}
    if not lags:
        return []
    quickest = min(float(np.min(lag)) for lag in lags.values())
    worst = {name: float(np.max(lag)) - quickest for name, lag in lags.items()}
    late = sorted((name for name, lag in worst.items() if lag > LAG_NOTE_S), key=lambda n: -worst[n])
    if not late:
        return []
    each = ", ".join(f"{name} {worst[name]:.2f} s (median {float(np.median(lags[name])) - quickest:.2f} s)"
                     for name in late)
    return [f"conductor lag: up to {worst[late[0]]:.2f} s ({each}): the bag's receive times trail the robot's "
            "header stamps; the analysis uses the header stamps"]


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
