"""Messages lost from a recorded stream, measured from the robot's own header stamps (pure, no I/O).

A robot publishes each sensor on a regular clock; its header stamps say when. `StreamTally` takes a topic's
stamps in arrival order, learns the stream's period (the median of its first intervals), and counts every
interval longer than `HOLE_FACTOR` periods as a hole of `round(interval / period) - 1` messages. Expected =
recorded + missing, over the span the recording saw: nothing is guessed from the receive times, so a
conductor that took the messages late loses nothing here, and a hole is a hole whoever caused it.
`LossReport` is the whole recording's account (per topic, JSON-ready) that the bag and the trial record carry.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, field
from itertools import pairwise
from typing import Any

HOLE_FACTOR = 1.5
"""An interval this many periods long (or longer) has lost messages in it."""

WARMUP = 64
"""Intervals the period is learned from."""

MAX_HOLES = 50
"""Holes kept by place per topic (all are counted)."""

REPORT_LOSS = 0.001
"""A stream that lost more than this fraction of its messages is reported to the operator (0.1 %)."""


@dataclass(frozen=True)
class Hole:
    """Messages missing between two received stamps: seconds from the stream's first stamp, and how many."""

    after_s: float
    before_s: float
    missing: int


@dataclass
class StreamTally:
    """One topic's received stamps, counted as they arrive (see the module docstring)."""

    recorded: int = 0
    first_ns: int | None = None
    last_ns: int | None = None
    period_ns: float | None = None
    missing: int = 0
    holes: list[Hole] = field(default_factory=list)
    hole_count: int = 0
    out_of_order: int = 0
    _warmup: list[int] = field(default_factory=list, repr=False)

    def add(self, stamp_ns: int) -> None:
        """One received message with header stamp `stamp_ns`."""
        self.recorded += 1
        last = self.last_ns
        if last is None:
            self.first_ns = self.last_ns = stamp_ns
            self._warmup.append(stamp_ns)
            return
        if stamp_ns <= last:
            self.out_of_order += 1
            return
        self.last_ns = stamp_ns
        if self.period_ns is None:
            self._warmup.append(stamp_ns)
            if len(self._warmup) > WARMUP:
                self._learn_period()
            return
        if stamp_ns - last >= HOLE_FACTOR * self.period_ns:
            self._hole(last, stamp_ns, self.period_ns)

    def _learn_period(self) -> None:
        stamps, self._warmup = self._warmup, []
        intervals = [b - a for a, b in pairwise(stamps)]
        self.period_ns = period = float(statistics.median(intervals))
        for a, b in pairwise(stamps):
            if b - a >= HOLE_FACTOR * period:
                self._hole(a, b, period)

    def _hole(self, after_ns: int, before_ns: int, period_ns: float) -> None:
        missing = max(1, round((before_ns - after_ns) / period_ns) - 1)
        self.missing += missing
        self.hole_count += 1
        if len(self.holes) < MAX_HOLES:
            first = after_ns if self.first_ns is None else self.first_ns
            self.holes.append(Hole(round((after_ns - first) / 1e9, 4), round((before_ns - first) / 1e9, 4), missing))

    def finish(self) -> None:
        """Judge a short stream (fewer stamps than the warm-up) with what it has."""
        if self.period_ns is None and len(self._warmup) >= 3:
            self._learn_period()

    @property
    def expected(self) -> int:
        """Messages the robot sent over the span recorded: those recorded plus those missing."""
        return self.recorded + self.missing

    @property
    def lost_fraction(self) -> float:
        """Missing over expected, 0 for an empty stream."""
        return self.missing / self.expected if self.expected else 0.0

    def summary(self) -> dict[str, Any]:
        """The topic's account as plain data (for JSON)."""
        span = (self.last_ns - self.first_ns) / 1e9 if self.first_ns is not None and self.last_ns is not None else 0.0
        return {"recorded": self.recorded, "expected": self.expected, "missing": self.missing,
                "holes": self.hole_count, "largest_holes": [asdict(h) for h in _largest(self.holes)],
                "span_s": round(span, 3),
                "rate_hz": round(1e9 / self.period_ns, 2) if self.period_ns else None,
                "out_of_order": self.out_of_order}


def _largest(holes: Iterable[Hole], n: int = 10) -> list[Hole]:
    return sorted(sorted(holes, key=lambda h: -h.missing)[:n], key=lambda h: h.after_s)


@dataclass(frozen=True)
class LossReport:
    """A recording's account per topic: {topic: StreamTally.summary()} for stamped topics, counts for the rest."""

    topics: Mapping[str, dict[str, Any]]

    @property
    def recorded(self) -> int:
        return sum(t["recorded"] for t in self.topics.values())

    @property
    def expected(self) -> int:
        return sum(t.get("expected", t["recorded"]) for t in self.topics.values())

    @property
    def missing(self) -> int:
        return sum(t.get("missing", 0) for t in self.topics.values())

    def lossy(self, threshold: float = REPORT_LOSS) -> dict[str, dict[str, Any]]:
        """The topics that lost more than `threshold` of their messages."""
        return {name: t for name, t in self.topics.items()
                if t.get("expected") and t.get("missing", 0) / t["expected"] > threshold}

    def describe(self, threshold: float = REPORT_LOSS) -> str:
        """One line for the operator: which streams lost what, or that every stream is whole."""
        lossy = self.lossy(threshold)
        if not lossy:
            if self.missing:
                return f"{self.missing} of {self.expected} messages missing (under {threshold:.1%} on every topic)"
            return f"all {self.expected} messages recorded"
        parts = [f"{name} {t['missing']} of {t['expected']} missing ({t['missing'] / t['expected']:.1%}, "
                 f"{t['holes']} holes)" for name, t in sorted(lossy.items())]
        return "messages lost: " + "; ".join(parts)

    def to_json(self) -> str:
        return json.dumps({"topics": dict(self.topics)}, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> LossReport:
        return cls(dict(json.loads(text).get("topics", {})))


def report_of(tallies: Mapping[str, StreamTally], unstamped: Mapping[str, int] | None = None,
              *, final: bool = False) -> LossReport:
    """The `LossReport` of per-topic tallies, plus plain counts of topics without header stamps.

    `final` (the stream has ended: no other thread adds to the tallies) first judges short streams too."""
    if final:
        for tally in tallies.values():
            tally.finish()
    topics = {name: tally.summary() for name, tally in tallies.items()}
    for name, count in (unstamped or {}).items():
        topics.setdefault(name, {"recorded": count})
    return LossReport(topics)
