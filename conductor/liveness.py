"""Judging a robot's silence without blaming it for the conductor's own lag (pure, no ROS).

A topic is silent only for the time the conductor was actually watching it: the link drains every queued
message, then calls `SilenceClock.cycle`, and each cycle adds at most `credit_cap` seconds of silence, however
long the conductor itself was held up (a starved process, a busy interpreter). A robot that stops publishing
while the conductor runs is therefore silent at wall-clock rate, and a conductor that stalls for a second
accumulates at most one cycle's credit.

When messages arrive after a long receive gap, `classify_gap` compares that gap with the robot's own clocks:
the middleware's source timestamps (when the publisher wrote each message) and the header stamps. A burst
whose source timestamps are continuous was sent on time and received late: `conductor_lag`, a warning, not a
fault. A gap in the source timestamps too means the robot itself went quiet: `robot_gap`.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from dataclasses import dataclass

CREDIT_CAP_S = 0.1
"""Silence one watch cycle can add at most: a conductor held up longer than this is not watching."""

GAP_S = 0.2
"""A receive gap at least this long is compared with the robot's stamps."""

CONTINUOUS_FRACTION = 0.5
"""Source timestamps that advanced less than this fraction of the receive gap count as continuous."""


class SilenceClock:
    """Per-topic silence, counted only over the watch cycles the conductor actually ran."""

    def __init__(self, topics: Iterable[str], credit_cap: float = CREDIT_CAP_S) -> None:
        self.credit_cap = credit_cap
        self._silence = {name: 0.0 for name in topics}
        self._heard = {name: False for name in self._silence}
        self._last_cycle: float | None = None
        self.longest_cycle_s = 0.0

    def cycle(self, now: float, arrived: Iterable[str]) -> None:
        """One watch cycle at monotonic time `now`, after draining: `arrived` are the topics heard since the last."""
        dt = 0.0 if self._last_cycle is None else max(0.0, now - self._last_cycle)
        self._last_cycle = now
        self.longest_cycle_s = max(self.longest_cycle_s, dt)
        credit = min(dt, self.credit_cap)
        fresh = set(arrived)
        for name in self._silence:
            if name in fresh:
                self._silence[name] = 0.0
                self._heard[name] = True
            else:
                self._silence[name] += credit

    def silence(self) -> dict[str, float]:
        """Seconds each topic has been silent while watched (since its last message, or since the start)."""
        return dict(self._silence)

    def heard(self, name: str) -> bool:
        """Whether the topic has delivered anything yet."""
        return self._heard.get(name, False)


@dataclass(frozen=True)
class Gap:
    """A topic's messages arrived after a long receive gap; what the robot's clocks say about it."""

    topic: str
    receive_gap_s: float
    source_gap_s: float | None
    stamp_gap_s: float | None
    kind: str

    @property
    def is_conductor_lag(self) -> bool:
        """The robot sent on time; the delay was on the conductor's side."""
        return self.kind == "conductor_lag"

    def describe(self) -> str:
        """One line for the operator."""
        if self.is_conductor_lag:
            return (f"{self.topic}: {self.receive_gap_s:.2f} s between arrivals, but the robot sent without a gap"
                    f" ({_fmt(self.source_gap_s)}): the conductor was slowed by this machine; no data lost")
        return (f"{self.topic}: the robot sent nothing for {_fmt(self.source_gap_s)}"
                f" (stamps advanced {_fmt(self.stamp_gap_s)})")


def _fmt(value: float | None) -> str:
    return "unknown" if value is None else f"{value:.2f} s"


def classify_gap(topic: str, receive_gap_s: float, source_gap_s: float | None,
                 stamp_gap_s: float | None) -> Gap:
    """Whether a receive gap was the conductor's lag (continuous source stamps) or the robot's silence.

    Without source timestamps (a middleware that gives none) the header stamps decide; without either the
    gap is the robot's, the cautious reading.
    """
    evidence = source_gap_s if source_gap_s is not None else stamp_gap_s
    continuous = evidence is not None and evidence < CONTINUOUS_FRACTION * receive_gap_s
    return Gap(topic, receive_gap_s, source_gap_s, stamp_gap_s, "conductor_lag" if continuous else "robot_gap")


_STAMP = struct.Struct("<iI")
_STAMP_BE = struct.Struct(">iI")


def header_stamp_ns(raw: bytes) -> int | None:
    """The header stamp (ns) of a raw CDR message that starts with a std_msgs/Header, None if too short.

    The CDR encapsulation header is 4 bytes (byte 1 odd: little endian); `stamp.sec` (int32) and
    `stamp.nanosec` (uint32) follow at once.
    """
    if len(raw) < 12:
        return None
    sec, nsec = (_STAMP if raw[1] & 1 else _STAMP_BE).unpack_from(raw, 4)
    return sec * 1_000_000_000 + nsec

