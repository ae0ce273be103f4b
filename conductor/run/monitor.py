"""The trial monitor, pure: decides from decoded samples when a trial completed, fell or lost its link.

Fed with foot F_z, base orientation/rate, controller status and per-topic last-receive times, it counts
touch-downs (F_z rising through 10 N, with hysteresis) and emits each finding once as a `MonitorEvent`:
- `completed`: status `done` after `planning`, `walking` or a touch-down was seen, or, without a status, both feet loaded and no contact
  change for `rest_time` with a still base after at least the expected number of touch-downs;
- `fall`: status `fallen`, or base tilt past `tilt_threshold_deg`;
- `link_lost`: a required topic silent for longer than its `max_silence` while the conductor watched it, and
  every other required topic silent too; a topic silent alone while the others keep arriving is lost only
  after `LONE_SILENCE_S` (on a busy machine one topic's delivery can stall for a second while the robot sends);
- `plan_failed`: status `idle` after `planning` with no `walking` between: the controller could not plan the walk.
The first of these ends the trial (`finished`); the caller sends stop on `fall` and `link_lost`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from robot_config.schema import FallDetectionSpec

CONTACT_N = 10.0
HYSTERESIS_N = 2.0
STILL_RATE = 0.2
LONE_SILENCE_S = 3.0
"""How long one required topic may be silent while another keeps arriving: a busy machine's DDS can hold one
topic back for ~1 s (a lost sample waits for its repair, Fast DDS's heartbeat period is 3 s), and a robot
whose other topics arrive is still there; a sensor silent for longer than this is lost all the same."""
ALIVE_S = 0.2
"""A topic heard within this long counts as still arriving."""


@dataclass(frozen=True)
class MonitorEvent:
    """A finding: `touch_down`, `completed`, `fall`, `link_lost` or `plan_failed`, at time `t` (s), with details."""

    kind: str
    t: float
    detail: Mapping[str, object] = field(default_factory=dict)

    @property
    def terminal(self) -> bool:
        """Whether this finding ends the trial."""
        return self.kind in ("completed", "fall", "link_lost", "plan_failed")


def link_lost_message(detail: Mapping[str, object]) -> str:
    """What the operator reads about a `link_lost` finding: which topic, how long, and whether others arrived."""
    text = f"{detail.get('topic')} silent for {detail.get('silent_s')} s while the conductor was watching"
    if detail.get("arriving"):
        return f"{text}, though {detail['arriving']} kept arriving: that sensor's stream is lost"
    return f"{text}, and every other required topic with it"


class TrialMonitor:
    """Watches one trial (see the module docstring). Times are seconds on one clock per input kind."""

    def __init__(self, expected_touchdowns: int, fall: FallDetectionSpec, max_silence: Mapping[str, float],
                 *, use_status: bool = True, contact_n: float = CONTACT_N) -> None:
        self.expected = expected_touchdowns
        self.fall_spec = fall
        self.max_silence = dict(max_silence)
        self.use_status = use_status
        self.contact_n = contact_n
        self.in_contact = {"left": True, "right": True}
        self.force = {"left": 0.0, "right": 0.0}
        self.touchdowns = 0
        self.tilt = 0.0
        self.rate = 0.0
        self.status: str | None = None
        self.seen_walking = False
        self.seen_planning = False
        self.last_change: float | None = None
        self.finished: MonitorEvent | None = None

    def _finish(self, event: MonitorEvent) -> list[MonitorEvent]:
        if self.finished is not None:
            return []
        self.finished = event
        return [event]

    def wrench(self, side: str, t: float, fz: float) -> list[MonitorEvent]:
        """One foot's vertical force sample."""
        self.force[side] = fz
        events: list[MonitorEvent] = []
        if self.in_contact[side] and fz < self.contact_n - HYSTERESIS_N:
            self.in_contact[side] = False
            self.last_change = t
        elif not self.in_contact[side] and fz > self.contact_n + HYSTERESIS_N:
            self.in_contact[side] = True
            self.last_change = t
            self.touchdowns += 1
            events.append(MonitorEvent("touch_down", t, {"side": side, "count": self.touchdowns}))
        return events + self._check_rest(t)

    def imu(self, t: float, tilt_deg: float, rate: float) -> list[MonitorEvent]:
        """One base IMU sample: tilt from vertical (degrees) and angular rate norm (rad/s)."""
        self.tilt, self.rate = tilt_deg, rate
        if tilt_deg > self.fall_spec.tilt_threshold_deg:
            return self._finish(MonitorEvent("fall", t, {"by": "tilt", "tilt_deg": round(tilt_deg, 2)}))
        return self._check_rest(t)

    def controller_status(self, t: float, status: str) -> list[MonitorEvent]:
        """A controller status string (`idle`, `planning`, `walking`, `stopping`, `done`, `fallen`)."""
        self.status = status
        if not self.use_status:
            return []
        if status == "planning":
            self.seen_planning = True
        elif status == "walking":
            self.seen_walking = True
        elif status == "idle" and self.seen_planning and not self.seen_walking:
            return self._finish(MonitorEvent("plan_failed", t, {"by": "status"}))
        elif status == "fallen":
            return self._finish(MonitorEvent("fall", t, {"by": "status"}))
        elif status == "done" and (self.seen_walking or self.seen_planning or self._walked()):
            # a conductor that fell behind may never see `walking` (the status is latched, depth 1): `done` after
            # the walk was planned, or after a touch-down, is the walk's end all the same
            return self._finish(MonitorEvent("completed", t, {"by": "status", "touchdowns": self.touchdowns}))
        return []

    def check_link(self, now: float, silence: Mapping[str, float], watched_s: float) -> list[MonitorEvent]:
        """Link loss: a watched topic silent for longer than its max silence.

        `silence` is each topic's silence as the link measured it (after draining, counted only while the
        conductor was watching: `conductor.run.liveness`); `watched_s` is how long the watch has run (it begins when
        the walk command is acknowledged: a controller may stall its sensors while it answers), so silence
        before it does not count.
        """
        silent = {topic: min(silence.get(topic, watched_s), watched_s) for topic in self.max_silence}
        for topic, limit in self.max_silence.items():
            if silent[topic] <= limit:
                continue
            arriving = sorted(t for t, s in silent.items() if t != topic and s <= ALIVE_S)
            if arriving and silent[topic] <= max(limit, LONE_SILENCE_S):
                continue
            detail = {"topic": topic, "silent_s": round(silent[topic], 3)}
            if arriving:
                detail["arriving"] = ", ".join(arriving)
            return self._finish(MonitorEvent("link_lost", now, detail))
        return []

    def _walked(self) -> bool:
        """Touch-downs enough for the commanded walk (one may be missed), so a `done` is not a stale one."""
        return self.touchdowns >= max(1, self.expected - 1)

    def _check_rest(self, t: float) -> list[MonitorEvent]:
        if self.use_status:  # a `done` taken before the walk's samples (a lagging conductor) ends it once they come
            if self.status == "done" and self._walked():
                return self._finish(MonitorEvent("completed", t, {"by": "status", "touchdowns": self.touchdowns}))
            return []
        if self.touchdowns < self.expected or self.last_change is None:
            return []
        both_loaded = self.in_contact["left"] and self.in_contact["right"]
        if both_loaded and self.rate < STILL_RATE and t - self.last_change >= self.fall_spec.rest_time:
            return self._finish(MonitorEvent("completed", t, {"by": "rest", "touchdowns": self.touchdowns}))
        return []
