"""The streaming thread: the sim clock, which grid samples go out each cycle, and the achieved real-time factor.

Every TICK the thread publishes the samples due up to now, but never more than a bounded backlog; when it is
further behind (a busy CPU, a speed it cannot keep) the sim clock slips instead of trying to catch up, so
stamps stay continuous on the sensor grid and no burst starves anything. The lock guarding the segment is
held only to pick the next stretch of samples, never while they are built or sent, so commands get through.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim.intake import IntakeThrottle
from sim.params import SimParams
from sim.sensors import SensorPublishers
from sim.stream import SimClock, take
from sim.trajectory import Trial

TICK = 0.01
# The thread rests at least this long every cycle, even when behind, so that the executor thread serving the
# commands gets the GIL without a convoy (a busy Python thread otherwise hands it over only every switch interval).
MIN_REST = 0.002
BACKLOG = 0.1  # most sim seconds published in one cycle; further behind, the clock slips
# Most messages a second the sim sends, whatever the speed: about what a recording conductor on a small shared
# machine takes (its recorder and monitor share the CPU with the sim). Faster speeds slip to this.
MAX_MESSAGES_PER_S = 20_000.0
RTF_PERIOD = 1.0
SLOW = 0.9
WARN_EVERY = 10.0


@dataclass(frozen=True, eq=False)
class Segment:
    """The trial being streamed and the grid index of its first sample."""

    trial: Trial
    g0: int

    @property
    def end(self) -> int | None:
        """Grid index of its last sample; None for a one-sample trial held for ever."""
        return self.g0 + len(self.trial) - 1 if len(self.trial) > 1 else None


@dataclass(frozen=True)
class Barrier:
    """Do not stream `segment` at or past grid index `g` (a stop is being planned from there)."""

    segment: Segment
    g: int


@dataclass(frozen=True)
class Piece:
    """A stretch [first, last] of the grid to publish from one segment."""

    segment: Segment
    first: int
    last: int


@dataclass
class RealTime:
    """The achieved real-time factor over the last window, and whether it has been reported slow."""

    wall: float
    g: int
    achieved: float
    slow: bool = False
    warned: float = -1e9


class Streamer:
    """Publishes the current segment on the sensor grid from its own thread."""

    def __init__(self, sensors: SensorPublishers, params: SimParams, clock: SimClock, lock: threading.Lock,
                 first: Segment, finished: Callable[[Segment], Segment], after: Callable[[], None],
                 report: Callable[[float, float], None], log: Callable[[str], None], seed: int) -> None:
        """`finished(seg)` gives what follows a segment that has ended (called with `lock` held); `after()` runs
        after each batch with `lock` held; `report(achieved, requested)` about once a second; `log` warns."""
        self.sensors, self.params, self.clock, self.lock = sensors, params, clock, lock
        self.segment = first
        self.g_last = first.g0 - 1
        self.barrier: Barrier | None = None
        self._finished, self._after, self._report, self._log = finished, after, report, log
        self.rng = np.random.default_rng([seed, 0x5EED])
        self.max_backlog = max(1, int(round(BACKLOG * params.base_rate)))
        self.max_samples_per_s = MAX_MESSAGES_PER_S / messages_per_sample(params)
        self.throttle = IntakeThrottle(ceiling=self.max_samples_per_s, floor=params.base_rate)
        self._budget_wall: float | None = None
        self.slipped = 0
        self.rt = RealTime(time.monotonic(), self.g_last, clock.speed)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="sim-streamer", daemon=True)

    def start(self) -> None:
        """Start the streaming thread (the real-time window starts now)."""
        self.rt = RealTime(time.monotonic(), self.g_last, self.clock.speed)
        self._thread.start()

    def stop(self) -> None:
        """Stop streaming and wait for the thread: nothing is published after this returns."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)

    def next_index(self) -> int:
        """The grid index of the next sample not yet handed out (call with the lock held)."""
        return self.g_last + 1

    def _run(self) -> None:
        while not self._stop.is_set():
            t0 = time.monotonic()
            self.cycle()
            self._real_time(time.monotonic())
            self._stop.wait(max(MIN_REST, t0 + TICK - time.monotonic()))

    def cycle(self) -> None:
        """One streaming cycle: pick the due stretch (slipping the clock when behind), publish it."""
        budget = self._budget(time.monotonic())
        with self.lock:
            pieces = self._pick(self.clock.now_index(), budget)
        for p in pieces:
            self._publish(p)
        with self.lock:
            self._after()

    def _budget(self, now: float) -> int:
        """Grid samples this cycle may send under `MAX_MESSAGES_PER_S` (the time since the last cycle's)."""
        last, self._budget_wall = self._budget_wall, now
        dt = TICK if last is None else min(max(now - last, 0.0), BACKLOG)
        return max(1, int(dt * self.throttle.cap))

    def listener_lag(self, lag_s: float) -> None:
        """A listener's report of how late it takes the streams (sim.intake): slow down while it is behind."""
        change = self.throttle.observe(lag_s, time.monotonic(), self.rt.achieved * self.params.base_rate)
        if change:
            self._log(change)

    def _pick(self, g_now: int, budget: int | None = None) -> list[Piece]:
        """The stretches due up to `g_now`, at most `max_backlog` (and `budget`) samples; the clock slips past it."""
        limit = self.g_last + (self.max_backlog if budget is None else min(self.max_backlog, budget))
        if g_now > limit:
            self._slip(g_now - limit)
            g_now = limit
        pieces: list[Piece] = []
        while self.g_last < g_now:
            seg = self.segment
            upto = g_now if seg.end is None else min(g_now, seg.end)
            b = self.barrier
            if b is not None and b.segment is seg:
                upto = min(upto, b.g - 1)
            if upto <= self.g_last:
                self._slip(g_now - self.g_last)
                break
            pieces.append(Piece(seg, self.g_last + 1, upto))
            self.g_last = upto
            if seg.end is not None and self.g_last >= seg.end:
                self.segment = self._finished(seg)
        return pieces

    def _slip(self, samples: int) -> None:
        self.clock.slip(samples)
        self.slipped += samples

    def _publish(self, p: Piece) -> None:
        trial = p.segment.trial
        idx = np.arange(p.first, p.last + 1, dtype=np.int64)
        rows = np.minimum(idx - p.segment.g0, len(trial) - 1)
        samples = take(trial, rows, idx, self.params.noise, self.rng)
        self.sensors.publish(samples, self.clock.stamp_ns(idx))

    def _real_time(self, now: float) -> None:
        rt = self.rt
        if now - rt.wall < RTF_PERIOD:
            return
        rt.achieved = (self.g_last - rt.g) / self.params.base_rate / (now - rt.wall)
        rt.wall, rt.g = now, self.g_last
        requested = self.clock.speed
        self._report(rt.achieved, requested)
        slow = rt.achieved < SLOW * requested
        if slow and (not rt.slow or now - rt.warned >= WARN_EVERY):
            self._log(f"sim clock slipping: achieved {rt.achieved:.2f}x real time of the requested {requested:g}x"
                      " (CPU too busy); stamps stay continuous, sim time falls behind")
            rt.warned = now
        elif rt.slow and not slow:
            self._log(f"sim clock keeping up again: {rt.achieved:.2f}x real time (requested {requested:g}x)")
        rt.slow = slow


def messages_per_sample(params: SimParams) -> float:
    """Messages the sensors send per sample of the base grid (ground truth included when it is on)."""
    per_s = params.rate_joint_states + 2 * params.rate_wrench + params.rate_imu
    if params.ground_truth:
        per_s += 2 * params.rate_joint_states + params.rate_wrench
    return per_s / params.base_rate
