"""Falls of the simulated biped without ROS: the seeded decision around the capability and the tip-over motion."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from sim.fall import decide_fall, fall_probability, lying_angle, rotation, tip_over, trial_rng
from sim.footsteps import plan_walk_steps, standing_stance
from sim.model import load_sim_model
from sim.params import SimParams
from sim.trajectory import generate_walk, held
from testkit.sim_process import CONFIGS

CAPABILITY = 0.38
STEEPNESS = SimParams().fall_steepness


@pytest.fixture(scope="module")
def sm():
    return load_sim_model(CONFIGS / "models" / "sim_biped.urdf")


def test_probability_rises_steeply_around_capability():
    assert fall_probability(CAPABILITY, CAPABILITY, STEEPNESS) == pytest.approx(0.5)
    assert fall_probability(0.30, CAPABILITY, STEEPNESS) < 0.01
    assert fall_probability(0.45, CAPABILITY, STEEPNESS) > 0.98
    ratios = np.linspace(0.1, 0.7, 61)
    assert np.all(np.diff([fall_probability(r, CAPABILITY, STEEPNESS) for r in ratios]) >= 0)


def test_twenty_seeds_succeed_at_030_and_fall_at_045():
    ok = sum(not decide_fall(0.30, CAPABILITY, STEEPNESS, 14, trial_rng(seed, 1)).falls for seed in range(20))
    falls = sum(decide_fall(0.45, CAPABILITY, STEEPNESS, 10, trial_rng(seed, 1)).falls for seed in range(20))
    assert ok >= 19
    assert falls >= 19


def test_decision_is_reproducible_and_falls_early():
    a = [decide_fall(0.40, CAPABILITY, STEEPNESS, 12, trial_rng(7, t)) for t in range(1, 30)]
    b = [decide_fall(0.40, CAPABILITY, STEEPNESS, 12, trial_rng(7, t)) for t in range(1, 30)]
    assert a == b
    assert all(0 <= d.step < 3 for d in a if d.falls)
    assert all(d.step == -1 for d in a if not d.falls)


def test_rodrigues_rotation_matches_pinocchio():
    axis = np.array([0.6, -0.8, 0.0])
    r = rotation(axis, np.array([0.7]))[0]
    assert np.allclose(r, pin.exp3(0.7 * axis))


def test_point_mass_tips_over_like_an_inverted_pendulum():
    # A point mass 1 m above the edge, leaning 0.1 rad past it, released at rest: energy is conserved and
    # the rotation is about the edge (axis -x, falling towards +y).
    axis = np.array([-1.0, 0.0, 0.0])
    pivot = np.zeros(3)
    com = np.array([0.0, math.sin(0.1), math.cos(0.1)])
    tip = tip_over(com, np.zeros(3), np.zeros((3, 3)), 10.0, pivot, axis, 9.81, math.pi / 2 - 0.2, 1e-3)
    n = int(round(tip.t_impact / 1e-3))
    lean = 0.1 + tip.angle[:n]
    energy = 0.5 * 10.0 * tip.rate[:n] ** 2 + 10.0 * 9.81 * np.cos(lean)
    assert np.ptp(energy) < 1e-3 * energy[0] + 10.0 * 0.5 * 0.4 ** 2
    assert np.allclose(tip.acc[1:n], 9.81 * np.sin(lean[1:]), atol=1e-6)
    assert tip.rate[-1] == 0.0 and tip.acc[-1] == 0.0


def test_lying_angle_finds_the_first_point_to_reach_the_ground():
    points = np.array([[0.0, 0.0, 1.0], [0.0, 0.5, 1.0]])
    angle = lying_angle(points, np.zeros(3), np.array([-1.0, 0.0, 0.0]), 0.0)
    assert angle == pytest.approx(math.atan2(1.0, 0.5), abs=0.01)


def test_fall_trial_tips_over_the_stance_edge_within_two_seconds(sm):
    params = SimParams()
    stance = standing_stance(0.0, params.step_width)
    steps = plan_walk_steps(stance, 10, 0.45 * params.leg_length)
    decision = decide_fall(0.45, CAPABILITY, STEEPNESS, 10, trial_rng(0, 1))
    assert decision.falls
    trial = generate_walk(sm, params, stance, steps, 1.2, decision)
    assert trial.final_status == "fallen"
    rot = np.array([pin.Quaternion(q[3:7]).toRotationMatrix() for q in trial.q])
    tilt = np.degrees(np.arccos(np.clip(rot[:, 2, 2], -1, 1)))
    i0 = int(np.searchsorted(trial.t, trial.fall_start))
    assert tilt[i0 - 1] < 1.0
    i45 = int(np.argmax(tilt > 45.0))
    assert tilt[i45] > 45.0 and trial.t[i45] - trial.fall_start < 2.0
    # CoP pinned on the outer edge of the stance foot while the foot still carries the body.
    stance_side = 1 - steps[decision.step].side
    loaded = ~np.isnan(trial.cop[i0:, 0])
    cop = trial.cop[i0:][loaded]
    assert len(cop) > 100
    poly = params.polygon(stance_side)
    edge = poly[:, 1].max() if stance_side == 0 else poly[:, 1].min()
    ys = [s.target.y for s in steps[: decision.step] if s.side == stance_side]
    foot_y = ys[-1] if ys else (stance.left.y if stance_side == 0 else stance.right.y)
    assert np.allclose(cop[:, 1], foot_y + edge, atol=1e-6)
    # Rigid body: joints frozen, then lying still.
    assert np.all(trial.joint_vel[i0:] == 0.0)
    rest = held(sm, params, trial)
    assert rest.final_status == "fallen" and np.all(rest.wrench == 0.0)
    assert np.allclose(rest.q[0], trial.q[-1])
