"""How fast the recording side takes the streams: the sim slows its clock while a listener falls behind.

A conductor on a busy machine that cannot take what a fast sim sends falls seconds behind; its queues then
overflow and even the robot's answers to commands are lost until DDS repairs them. The conductor publishes
how late the messages it takes are (`LAG_TOPIC`, seconds). While that lag is high the sim sends fewer grid
samples a second (its clock slips, as when its own CPU is short); once the lag is gone it speeds up again.
It never slows below real time: a real robot would not, and at speed 1 the conductor must keep up.
"""

from __future__ import annotations

from dataclasses import dataclass

LAG_TOPIC = "/i3sa/intake_lag"
LAG_HIGH_S = 0.2  # a listener this far behind makes the sim slow down
LAG_LOW_S = 0.05  # below this it may speed up again
DECREASE = 0.7
INCREASE = 1.15
HOLD_S = 0.5  # wait this long after a change before the next, so that its effect shows in the lag


@dataclass
class IntakeThrottle:
    """The most grid samples a second the sim may send, between `floor` (real time) and `ceiling`."""

    ceiling: float
    floor: float
    cap: float = 0.0
    changed: float = -1e9

    def __post_init__(self) -> None:
        self.floor = min(self.floor, self.ceiling)
        self.cap = self.ceiling

    def observe(self, lag_s: float, now: float, sending: float) -> str | None:
        """Take a listener's lag report; `sending` is the samples a second sent lately. Returns a log line on a change."""
        if now - self.changed < HOLD_S:
            return None
        if lag_s > LAG_HIGH_S:
            cap = max(self.floor, min(self.cap, sending) * DECREASE)
            if cap < self.cap:
                self.cap, self.changed = cap, now
                return f"a listener is {lag_s:.2f} s behind: sending at most {cap:.0f} samples/s"
        elif lag_s < LAG_LOW_S and self.cap < self.ceiling:
            self.cap, self.changed = min(self.ceiling, self.cap * INCREASE), now
        return None
