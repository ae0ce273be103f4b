"""How far the trial screen is behind the robot, and whether the robot's status is older than the touch-downs.

The runner's live events say how late its monitor took the newest sample after its receipt (the intake's lag)
and when it made the event (`conductor.run.session_events.IntakeTimes`); the display adds how long after that
it shows the event. Past a second the header says so. A robot that pauses its sensors is not a lag: the lag is
measured on the samples that did arrive.
"""

from __future__ import annotations

LAG_BANNER_S = 1.0
"""Behind the robot by more than this, the trial screen's header says so."""
NOT_WALKING = ("idle", "planning")
"""Controller statuses that a touch-down counted after them contradicts: the status is late."""


def behind_s(intake_lag_s: float, taken_ns: int | None, now_ns: int) -> float:
    """Seconds the display is behind the robot: the intake's lag plus the event's age when shown."""
    shown_late = 0.0 if taken_ns is None else max(0.0, (now_ns - taken_ns) / 1e9)
    return intake_lag_s + shown_late


def seconds_text(seconds: float) -> str:
    """`2.4 s` under ten seconds, `12 s` above."""
    return f"{seconds:.1f} s" if seconds < 10 else f"{seconds:.0f} s"


def lag_text(behind: float, intake_lag_s: float) -> str | None:
    """`display 12 s behind the robot (intake 11 s)`: all of it, and the part of the runner's intake when that
    is past a second too; None within `LAG_BANNER_S`."""
    if behind <= LAG_BANNER_S:
        return None
    text = f"display {seconds_text(behind)} behind the robot"
    if intake_lag_s > LAG_BANNER_S:
        text += f" (intake {seconds_text(intake_lag_s)})"
    return text


def status_late(status: str | None, status_received_ns: int | None, touchdown_received_ns: int | None) -> bool:
    """Whether the robot's status says it does not walk although a touch-down arrived after that status."""
    if status not in NOT_WALKING or touchdown_received_ns is None:
        return False
    return status_received_ns is None or status_received_ns < touchdown_received_ns
