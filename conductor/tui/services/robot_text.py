"""The robot's messages for a reader: nanosecond stamps become times relative to the trial start.

A robot's answers carry its own clock (`walking from stamp 1797397150514640914: ...`, `stopping at stamp
1797397153934640914: 6 steps in all`); the operator reads `walking from +0.00 s`, `stopping at +3.42 s`.
The trial's zero is the stamp in the walk command's answer when there is one, else the wall clock at the start.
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
    """`+3.42 s` after `zero_ns`; the wall-clock time of day when there is no zero."""
    if zero_ns is None:
        return datetime.fromtimestamp(stamp_ns / 1e9).strftime("%H:%M:%S.%f")[:-4]
    return f"{(stamp_ns - zero_ns) / 1e9:+.2f} s"


def readable(text: str, zero_ns: int | None) -> str:
    """`text` with every nanosecond stamp written as a time relative to `zero_ns`."""
    return STAMP.sub(lambda m: relative_time(int(m.group(1)), zero_ns), text or "")
