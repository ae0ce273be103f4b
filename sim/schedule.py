"""The timing of a walk: when each foot lifts and lands, and the ZMP reference that goes with it.

Rest, a weight shift onto the first stance foot, then per step a single-support swing and a double-support
shift of the ZMP onto the next stance foot, and at the end a shift back to the middle of both feet and rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.footsteps import LEFT, RIGHT, Footstep, Stance

REST_BEFORE = 1.0
REST_AFTER = 1.5


@dataclass(frozen=True)
class Swing:
    """Foot `side` travels from `start` to `step.target` between `t_lift` and `t_land` (s)."""

    step: Footstep
    start: Stance
    t_lift: float
    t_land: float

    @property
    def side(self) -> int:
        """The swinging foot (LEFT/RIGHT)."""
        return self.step.side


@dataclass(frozen=True)
class GaitSchedule:
    """The swings of a walk, its ZMP reference knots (t, x, y) and its duration."""

    stance0: Stance
    swings: tuple[Swing, ...]
    zmp_knots: np.ndarray
    duration: float
    step_time: float

    def final_stance(self) -> Stance:
        """Where the feet are at the end."""
        stance = self.stance0
        for s in self.swings:
            stance = stance.moved(s.step)
        return stance

    def zmp(self, t: np.ndarray) -> np.ndarray:
        """The ZMP reference (n, 2) at times `t`."""
        k = self.zmp_knots
        return np.column_stack([np.interp(t, k[:, 0], k[:, 1]), np.interp(t, k[:, 0], k[:, 2])])

    def contact(self, t: np.ndarray) -> np.ndarray:
        """(n, 2) booleans: is each foot (left, right) on the ground at times `t`."""
        flags = np.ones((len(t), 2), dtype=bool)
        for s in self.swings:
            flags[(t > s.t_lift) & (t < s.t_land), s.side] = False
        return flags


def _origin(stance: Stance, side: int) -> tuple[float, float]:
    foot = stance.foot(side)
    return (foot.x, foot.y)


def schedule_walk(stance0: Stance, steps: tuple[Footstep, ...], step_time: float, ds_ratio: float,
                  t0: float = REST_BEFORE) -> GaitSchedule:
    """Timing and ZMP reference of `steps` from `stance0` with `step_time` per step, starting at `t0`."""
    if step_time <= 0:
        raise ValueError(f"step_time must be positive, got {step_time}")
    t_ds = ds_ratio * step_time
    t_ss = step_time - t_ds
    shift = max(0.4, 0.6 * step_time)
    knots = [(0.0, *stance0.midpoint()), (t0, *stance0.midpoint())]
    t = t0 + shift
    stance = stance0
    swings = []
    for i, step in enumerate(steps):
        support = RIGHT if step.side == LEFT else LEFT
        knots.append((t, *_origin(stance, support)))
        swings.append(Swing(step, stance, t, t + t_ss))
        t += t_ss
        knots.append((t, *_origin(stance, support)))
        stance = stance.moved(step)
        if i + 1 < len(steps):
            t += t_ds
    t += shift
    knots.append((t, *stance.midpoint()))
    t += REST_AFTER
    knots.append((t, *stance.midpoint()))
    return GaitSchedule(stance0, tuple(swings), np.asarray(knots, dtype=float), t, step_time)
