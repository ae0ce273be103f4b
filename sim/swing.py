"""Sole trajectories of both feet over a walk: still on the ground, or swinging from lift-off to touch-down.

A swing follows a quintic in time (zero velocity and acceleration at both ends) horizontally and in yaw, and
lifts by `height` with the profile 64 s^3 (1 - s)^3, which also starts and ends with zero velocity and
acceleration, so the foot touches down softly and flat.
"""

from __future__ import annotations

import numpy as np

from sim.footsteps import FootPose
from sim.schedule import GaitSchedule


def _quintic(s: np.ndarray) -> np.ndarray:
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def _pose_array(p: FootPose) -> np.ndarray:
    return np.array([p.x, p.y, 0.0, p.yaw])


def foot_trajectories(schedule: GaitSchedule, t: np.ndarray, height: float) -> np.ndarray:
    """Sole poses (2, n, 4) as (x, y, z, yaw) of the left and right foot at times `t`."""
    out = np.empty((2, len(t), 4))
    for side in (0, 1):
        out[side] = _pose_array(schedule.stance0.foot(side))
    for s in schedule.swings:
        a = _pose_array(s.start.foot(s.side))
        b = _pose_array(s.step.target)
        during = (t > s.t_lift) & (t < s.t_land)
        after = t >= s.t_land
        u = np.clip((t[during] - s.t_lift) / (s.t_land - s.t_lift), 0.0, 1.0)
        e = _quintic(u)[:, None]
        seg = a + (b - a) * e
        seg[:, 2] = height * 64.0 * u ** 3 * (1.0 - u) ** 3
        out[s.side, during] = seg
        out[s.side, after] = b
    return out
