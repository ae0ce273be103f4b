"""Free space for a trial's bag: pre-flight refuses a trial when the disk holds less than twice its expected bag.

The expected bag is the topics' current rates times their last message sizes over the trial's expected
duration, uncompressed (compression only makes it smaller, so the estimate errs on the safe side).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterable
from pathlib import Path

MARGIN = 2.0  # free space needed, in expected bags
SETTLE_S = 10.0  # seconds of recording besides the walk itself: the start, the stop, the settling
FALLBACK_BYTES = 512  # a topic heard but not yet measured


def expected_bag_bytes(topics: Iterable[tuple[float, int]], duration_s: float) -> int:
    """Bytes a bag of `duration_s` seconds takes for topics given as (rate Hz, bytes per message)."""
    per_second = sum(rate * (size or FALLBACK_BYTES) for rate, size in topics)
    return int(per_second * (duration_s + SETTLE_S))


def free_bytes(path: Path) -> int:
    """Free bytes on the file system of `path` (or of its nearest existing parent)."""
    path = Path(path).resolve()
    while not path.exists() and path != path.parent:
        path = path.parent
    return shutil.disk_usage(path).free


def required_free(needed: int) -> int:
    """The free bytes pre-flight asks for a trial whose expected bag is `needed` bytes."""
    return int(MARGIN * needed)


def space_problem(free: int, needed: int, where: Path, what: str = "the next trial") -> str | None:
    """A pre-flight problem, with its figures, when `free` is below `MARGIN` times `needed`, else None."""
    if free >= required_free(needed):
        return None
    return (f"need {megabytes(required_free(needed))} free for {what} ({MARGIN:g} × the expected bag of "
            f"{megabytes(needed)}), {megabytes(free)} free on {where}")


def megabytes(n: int) -> str:
    """`58.3 MB` (one decimal: two figures rounded to whole megabytes could read the same)."""
    return f"{n / 1e6:.1f} MB"
