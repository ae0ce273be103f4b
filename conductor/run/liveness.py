"""Judging a robot's silence without blaming it for the conductor's own lag (pure, no ROS).

A topic is silent only for the time the conductor was actually watching it: the link drains every queued
message, then calls `SilenceClock.cycle`, and each cycle adds at most `credit_cap` seconds of silence, however
long the conductor itself was held up (a starved process, a busy interpreter). A robot that stops publishing
while the conductor runs is therefore silent at wall-clock rate, and a conductor that stalls for a second
accumulates at most one cycle's credit. For `RECOVERY_S` after such a stall (a cycle longer than `STALL_S`) no
topic accrues silence: what the robot sent meanwhile may still be on its way (a reliable reader that lost
samples while it was not reading delivers what its socket kept, then nothing until the writer's next heartbeat
has the rest re-sent). An outage that began during the stall is then caught within `RECOVERY_S` plus the
topic's max silence after the conductor runs again; one while the conductor runs, within the max silence.

When messages arrive after a long receive gap, `classify_gap` compares that gap with the robot's own clocks:
the middleware's source timestamps (when the publisher wrote each message) and the header stamps. A burst
whose source timestamps are continuous was sent on time and received late: `conductor_lag`, a warning, not a
fault. A gap in the source timestamps too means the robot itself went quiet: `robot_gap` — unless the conductor
was held up itself for most of the gap (`StallLog`, a heartbeat of its own): then what the robot sent meanwhile
did not reach it (a reader that does not read loses what the robot's history no longer keeps), and the gap is
the conductor's, `conductor_stall`. The first burst after a link loss says the same about the loss
(`link_loss_cause`): the operator learns whether it was real.
"""

from __future__ import annotations

import struct
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

CREDIT_CAP_S = 0.1
"""Silence one watch cycle can add at most: a conductor held up longer than this is not watching."""

STALL_S = 0.25
"""A watch cycle this much later than the previous one means the conductor itself was held up."""

RECOVERY_S = 3.0
"""After a stall, how long no topic accrues silence (Fast DDS's default heartbeat period)."""

GAP_S = 0.2
"""A receive gap at least this long is compared with the robot's stamps."""

CONTINUOUS_FRACTION = 0.5
"""Source timestamps that advanced less than this fraction of the receive gap count as continuous."""


HEARTBEAT_S = 0.02
"""How often the conductor's heartbeat ticks (`StallLog.tick`)."""

CONDUCTOR_KINDS = ("conductor_lag", "conductor_stall")
"""Gap kinds that are this machine's, not the robot's."""


class StallLog:
    """When the conductor itself was held up: gaps of more than `STALL_S` between the ticks of a heartbeat
    (a thread of its own; a process stopped or starved of CPU or of the interpreter skips its ticks too).

    Times are ns on the system clock, like the messages' receive times."""

    def __init__(self, keep: int = 100) -> None:
        self._last: int | None = None
        self._stalls: deque[tuple[int, int]] = deque(maxlen=keep)

    def tick(self, now_ns: int) -> None:
        """One heartbeat at `now_ns`."""
        last, self._last = self._last, now_ns
        if last is not None and now_ns - last > STALL_S * 1e9:
            self._stalls.append((last, now_ns))

    def held_up_s(self, start_ns: int, end_ns: int) -> float:
        """Seconds of [`start_ns`, `end_ns`] the conductor was held up, the stall still under way (no tick since
        longer than `STALL_S` before `end_ns`) included."""
        spans = list(self._stalls)
        if self._last is not None and end_ns - self._last > STALL_S * 1e9:
            spans.append((self._last, end_ns))
        return sum(max(0, min(b, end_ns) - max(a, start_ns)) for a, b in spans) / 1e9


class SilenceClock:
    """Per-topic silence, counted only over the watch cycles the conductor actually ran."""

    def __init__(self, topics: Iterable[str], credit_cap: float = CREDIT_CAP_S) -> None:
        self.credit_cap = credit_cap
        self._silence = {name: 0.0 for name in topics}
        self._heard = {name: False for name in self._silence}
        self._recovering_until = float("-inf")  # after a stall, no topic accrues silence before this time
        self._last_cycle: float | None = None
        self.longest_cycle_s = 0.0

    def cycle(self, now: float, arrived: Iterable[str]) -> None:
        """One watch cycle at monotonic time `now`, after draining: `arrived` are the topics heard since the last."""
        dt = 0.0 if self._last_cycle is None else max(0.0, now - self._last_cycle)
        self._last_cycle = now
        self.longest_cycle_s = max(self.longest_cycle_s, dt)
        if dt > STALL_S:
            self._recovering_until = now + RECOVERY_S
        credit = 0.0 if now < self._recovering_until else min(dt, self.credit_cap)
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

    held_up_s: float = 0.0  # how much of the receive gap the conductor itself was held up

    @property
    def is_conductor_lag(self) -> bool:
        """The robot sent on time, or the conductor was held up: the gap was on the conductor's side."""
        return self.kind in CONDUCTOR_KINDS


@dataclass(frozen=True)
class GapSummary:
    """The gaps of one kind noticed together (one burst usually spans every topic)."""

    kind: str
    gaps: tuple[Gap, ...]

    def describe(self) -> str:
        """One line for the operator."""
        receive = max(g.receive_gap_s for g in self.gaps)
        sources = [g.source_gap_s for g in self.gaps if g.source_gap_s is not None]
        topics = f"{len(self.gaps)} topic{'s' if len(self.gaps) > 1 else ''}" if len(self.gaps) > 1 \
            else self.gaps[0].topic
        if self.kind == "conductor_lag":
            sent = f" (no gap over {max(sources):.2f} s in what it sent)" if sources else ""
            return (f"{topics} arrived up to {receive:.2f} s late in a burst, but the robot sent on time{sent}:"
                    " this machine slowed the conductor's monitor (the recorder takes the streams on its own;"
                    " what the bag lost, if anything, is counted when it closes)")
        if self.kind == "conductor_stall":
            held = max(g.held_up_s for g in self.gaps)
            return (f"the conductor itself was held up for {held:.2f} s (this machine, not the robot): {topics} lost"
                    f" up to {receive:.2f} s of what the robot sent to its monitor meanwhile (the recorder takes the"
                    " streams in its own process; what the bag lost, if anything, is counted when it closes)")
        silent = f"{max(sources):.2f} s" if sources else f"{receive:.2f} s"
        return f"the robot paused sending on {topics} for up to {silent}"

    def payload(self) -> dict:
        """The record of these gaps (an event of the trial)."""
        return {"topics": {g.topic: {"receive_gap_s": round(g.receive_gap_s, 3),
                                     "source_gap_s": None if g.source_gap_s is None else round(g.source_gap_s, 3),
                                     "stamp_gap_s": None if g.stamp_gap_s is None else round(g.stamp_gap_s, 3),
                                     **({"held_up_s": round(g.held_up_s, 3)} if g.held_up_s else {})}
                           for g in self.gaps}}


def summarize_gaps(gaps: Sequence[Gap]) -> list[GapSummary]:
    """The gaps grouped by kind, the conductor's first (lag, then stall)."""
    order = (*CONDUCTOR_KINDS, "robot_gap")
    kinds = sorted({g.kind for g in gaps}, key=lambda k: order.index(k) if k in order else len(order))
    return [GapSummary(k, tuple(g for g in gaps if g.kind == k)) for k in kinds]


def link_loss_cause(summaries: Sequence[GapSummary]) -> tuple[str, str]:
    """What the first burst after a link loss says about it: (`robot_gap`, `conductor_lag` or `conductor_stall`,
    a line for the operator). Any gap in what the robot sent while the conductor ran makes the loss the robot's
    own, the cautious reading."""
    robot = [s for s in summaries if s.kind == "robot_gap"]
    if robot:
        return "robot_gap", (f"the link came back: {robot[0].describe()}, so the link loss was real;"
                             " the trial stays aborted")
    lag = summaries[0].describe()
    return summaries[0].kind, (f"the link came back: {lag}. That link loss was this machine's delay, not the"
                               " robot's; the trial stays aborted (the robot was stopped): run it again")


def classify_gap(topic: str, receive_gap_s: float, source_gap_s: float | None,
                 stamp_gap_s: float | None, held_up_s: float = 0.0) -> Gap:
    """Whether a receive gap was the conductor's lag (continuous source stamps), the conductor's stall (it was held
    up itself for most of the gap: `held_up_s`) or the robot's silence.

    Without source timestamps (a middleware that gives none) the header stamps decide; without either, and with
    the conductor running, the gap is the robot's, the cautious reading.
    """
    evidence = source_gap_s if source_gap_s is not None else stamp_gap_s
    continuous = evidence is not None and evidence < CONTINUOUS_FRACTION * receive_gap_s
    if continuous:
        kind = "conductor_lag"
    elif held_up_s >= CONTINUOUS_FRACTION * receive_gap_s:
        kind = "conductor_stall"
    else:
        kind = "robot_gap"
    return Gap(topic, receive_gap_s, source_gap_s, stamp_gap_s, kind, held_up_s)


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

