"""Footstep plans: where each foot lands, from a step length and count or from a commanded list of poses.

The step length is the distance between both ankles in double support (the I3SA definition): the rear foot
always moves to `step_length` ahead of the front foot, so N steps from feet side by side end with the feet
`step_length` apart and the base (N - 1/2) x step_length further on.
"""

from __future__ import annotations

from dataclasses import dataclass

LEFT, RIGHT = 0, 1
SIDE_NAMES = ("left", "right")


@dataclass(frozen=True)
class FootPose:
    """A sole pose on the ground: position (m) and yaw (rad) in the world."""

    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class Footstep:
    """One step: foot `side` (LEFT/RIGHT) moves to `target`."""

    side: int
    target: FootPose


@dataclass(frozen=True)
class Stance:
    """Both soles on the ground."""

    left: FootPose
    right: FootPose

    def foot(self, side: int) -> FootPose:
        """The pose of foot `side`."""
        return self.left if side == LEFT else self.right

    def moved(self, step: Footstep) -> Stance:
        """The stance after `step`."""
        return Stance(step.target, self.right) if step.side == LEFT else Stance(self.left, step.target)

    def midpoint(self) -> tuple[float, float]:
        """The point between both sole origins."""
        return ((self.left.x + self.right.x) / 2, (self.left.y + self.right.y) / 2)


class FootstepError(ValueError):
    """A step command that cannot be walked; the message says which value is wrong."""


def standing_stance(x: float, step_width: float) -> Stance:
    """Feet side by side at `x`, `step_width` apart, facing +x."""
    return Stance(FootPose(x, step_width / 2), FootPose(x, -step_width / 2))


def plan_walk_steps(stance: Stance, nsteps: int, step_length: float) -> tuple[Footstep, ...]:
    """`nsteps` alternating steps forward: the rear foot (left on a tie) lands `step_length` ahead of the front one."""
    if nsteps < 1:
        raise FootstepError(f"nsteps must be at least 1, got {nsteps}")
    if not 0 < step_length <= 2.0:
        raise FootstepError(f"step_length must be in (0, 2] m, got {step_length}")
    steps = []
    for _ in range(nsteps):
        side = RIGHT if stance.right.x < stance.left.x - 1e-9 else LEFT
        front = max(stance.left.x, stance.right.x)
        foot = stance.foot(side)
        step = Footstep(side, FootPose(front + step_length, foot.y, foot.yaw))
        steps.append(step)
        stance = stance.moved(step)
    return tuple(steps)


def check_footsteps(stance: Stance, steps: tuple[Footstep, ...], max_reach: float) -> None:
    """Refuse plans whose feet would be further apart than `max_reach` (m) in double support."""
    if not steps:
        raise FootstepError("the footstep plan is empty")
    for i, step in enumerate(steps):
        stance = stance.moved(step)
        gap = ((stance.left.x - stance.right.x) ** 2 + (stance.left.y - stance.right.y) ** 2) ** 0.5
        if gap > max_reach:
            raise FootstepError(
                f"footstep {i + 1} ({SIDE_NAMES[step.side]}) puts the feet {gap:.3f} m apart, more than the"
                f" {max_reach:.3f} m the legs reach"
            )
