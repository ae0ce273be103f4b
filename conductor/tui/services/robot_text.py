"""The robot's messages for a reader: nanosecond stamps become times from the trial's start.

A robot's answers carry its own clock (`walking from stamp 1797397150514640914: ...`, `stopping at stamp
1797397153934640914: 6 steps in all`); the operator reads `walking from +0.00 s`, `stopping at +3.42 s`.
The trial's zero is on the same clock: the header stamp of the trial's first sensor sample (a simulator's
clock slips behind the wall clock and runs at its speed factor, so no wall time can stand in for it). Without
a zero the stamp is said as what it is, a time of day on the robot's clock; a stamp before the zero says so
rather than reading as a negative time.
"""

from __future__ import annotations

import re
from datetime import datetime

STAMP = re.compile(r"(?:\bstamp\s+)?\b(\d{18,20})\b")
"""A nanosecond stamp (18-20 digits, optionally after the word `stamp`)."""


def first_stamp(text: str) -> int | None:
    """The first nanosecond stamp in `text`, None without one."""
    found = STAMP.search(text or "")
    return int(found.group(1)) if found else None


def relative_time(stamp_ns: int, zero_ns: int | None) -> str:
    """`+3.42 s` after `zero_ns`; `0.35 s before the trial's first sample` before it; without a zero the time of
    day on the robot's clock (`robot clock 14:03:05.12`)."""
    if zero_ns is None:
        return "robot clock " + datetime.fromtimestamp(stamp_ns / 1e9).strftime("%H:%M:%S.%f")[:-4]
    seconds = (stamp_ns - zero_ns) / 1e9
    if seconds <= -0.005:
        return f"{-seconds:.2f} s before the trial's first sample"
    return f"+{max(seconds, 0.0):.2f} s"


def readable(text: str, zero_ns: int | None) -> str:
    """`text` with every nanosecond stamp written as a time from `zero_ns`."""
    return STAMP.sub(lambda m: relative_time(int(m.group(1)), zero_ns), text or "")
