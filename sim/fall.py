"""Falls: whether a trial falls (seeded, steeply more likely past the robot's capability) and how it tips over.

A falling trial loses balance in mid-swing of one of its first steps: the stance foot rolls onto its outer
edge and the body, frozen in its posture, tips over that edge as one rigid body under gravity (the CoP pinned
at the edge) until a part of it reaches the ground, where it stops and lies still.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FIRST_FALL_STEPS = 3
MIN_TIP_RATE = 0.4
KICK = 1.2
STOP_TIME = 0.06


def fall_probability(ratio: float, capability: float, steepness: float) -> float:
    """Probability that a walk at step-length `ratio` falls: a logistic centred on `capability`."""
    z = steepness * (ratio - capability)
    return 1.0 / (1.0 + math.exp(-z)) if z > -700 else 0.0


@dataclass(frozen=True)
class FallDecision:
    """Whether the trial falls, during which step (0-based) and with what probability it was drawn."""

    falls: bool
    step: int
    probability: float


def trial_rng(seed: int, trial: int) -> np.random.Generator:
    """The random generator of the `trial`-th command (1-based) of a sim started with `seed`."""
    return np.random.default_rng([seed, trial])


def decide_fall(ratio: float, capability: float, steepness: float, nsteps: int,
                rng: np.random.Generator) -> FallDecision:
    """Draw the outcome of one trial from `rng`; a fall happens in one of the first three steps."""
    p = fall_probability(ratio, capability, steepness)
    falls = bool(rng.random() < p)
    step = int(rng.integers(0, max(1, min(nsteps, FIRST_FALL_STEPS))))
    return FallDecision(falls, step if falls else -1, p)


def rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) by `angle` (n,) about the unit `axis` (Rodrigues)."""
    angle = np.atleast_1d(angle)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3)[None] + s * k[None] + (1 - c) * (k @ k)[None]


@dataclass(frozen=True)
class TipOver:
    """Rotation angle, rate and acceleration about `axis` through `pivot`, sampled every dt from the fall start."""

    angle: np.ndarray
    rate: np.ndarray
    acc: np.ndarray
    axis: np.ndarray
    pivot: np.ndarray
    t_impact: float


def lying_angle(points: np.ndarray, pivot: np.ndarray, axis: np.ndarray, clearance: float) -> float:
    """The rotation (rad, at most pi/2) at which the first of `points` (k, 3) comes down to `clearance`."""
    angles = np.linspace(0.0, math.pi / 2, 361)
    rel = points - pivot
    rotated = np.einsum("aij,kj->aki", rotation(axis, angles), rel)
    low = rotated[:, :, 2].min(axis=1) + pivot[2]
    hit = np.nonzero(low < clearance)[0]
    return float(angles[hit[0]]) if len(hit) and hit[0] > 0 else math.pi / 2


def tip_over(com: np.ndarray, com_vel: np.ndarray, inertia: np.ndarray, mass: float, pivot: np.ndarray,
             axis: np.ndarray, gravity: float, end_angle: float, dt: float) -> TipOver:
    """Integrate the rigid-body rotation about the edge (RK4) until `end_angle`, then stop it in STOP_TIME.

    The initial rate is the CoM velocity's rotation about the edge, raised to at least KICK times what carries
    the CoM over the edge (and MIN_TIP_RATE): losing balance means it does go over.
    """
    r0 = com - pivot
    r_perp = r0 - (r0 @ axis) * axis
    i_axis = float(axis @ inertia @ axis + mass * (r_perp @ r_perp))
    rate0 = float(axis @ np.cross(r_perp, com_vel)) / float(r_perp @ r_perp)
    gvec = np.array([0.0, 0.0, -gravity])
    up = np.array([0.0, 0.0, 1.0])
    horizontal = np.cross(axis, up)  # the direction the CoM falls
    lean = math.atan2(float(r_perp @ horizontal), float(r_perp @ up))
    barrier = mass * gravity * math.sqrt(float(r_perp @ r_perp)) * (1.0 - math.cos(min(lean, 0.0)))
    rate_min = math.sqrt(2.0 * barrier / i_axis)
    rate = max(rate0, KICK * rate_min, MIN_TIP_RATE)

    def accel(theta: float) -> float:
        """Angular acceleration from gravity's moment about the edge at rotation theta."""
        r = rotation(axis, np.array([theta]))[0] @ r_perp
        return float(axis @ np.cross(r, mass * gvec)) / i_axis

    angles, rates, accs = [0.0], [rate], [accel(0.0)]
    theta = 0.0
    while theta < end_angle and len(angles) < 100000:
        k1v, k1a = rate, accel(theta)
        k2v, k2a = rate + 0.5 * dt * k1a, accel(theta + 0.5 * dt * k1v)
        k3v, k3a = rate + 0.5 * dt * k2a, accel(theta + 0.5 * dt * k2v)
        k4v, k4a = rate + dt * k3a, accel(theta + dt * k3v)
        theta += dt * (k1v + 2 * k2v + 2 * k3v + k4v) / 6
        rate += dt * (k1a + 2 * k2a + 2 * k3a + k4a) / 6
        angles.append(theta)
        rates.append(rate)
        accs.append(accel(theta))
    t_impact = (len(angles) - 1) * dt
    n_stop = max(1, int(round(STOP_TIME / dt)))
    decel = rate / (n_stop * dt)
    for _ in range(n_stop):
        theta += dt * rate - 0.5 * dt * dt * decel
        rate -= dt * decel
        angles.append(theta)
        rates.append(max(rate, 0.0))
        accs.append(-decel)
    rates[-1], accs[-1] = 0.0, 0.0
    return TipOver(np.asarray(angles), np.asarray(rates), np.asarray(accs), axis, pivot, t_impact)
