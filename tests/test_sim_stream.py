"""Streaming a precomputed trial: sim clock and stamps, which samples are due, seeded sensor noise, Path commands."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.footsteps import LEFT, RIGHT, FootstepError, standing_stance
from sim.model import load_sim_model
from sim.params import NoiseStd, SimParams
from sim.stream import SimClock, due, quat_to_matrix, take
from sim.trajectory import standing
from testkit.sim_process import CONFIGS


def test_clock_runs_speed_times_faster_and_stamps_stay_on_the_grid():
    clock = SimClock(1000.0, 4.0, epoch_ns=1_000_000_000, wall=100.0)
    assert clock.index_at(100.0) == 0
    assert clock.index_at(101.0) == 4000
    assert clock.stamp_ns(np.array([0, 1, 4000])).tolist() == [1_000_000_000, 1_001_000_000, 5_000_000_000]
    with pytest.raises(ValueError, match="speed"):
        SimClock(1000.0, 0.0)


def test_due_indices_follow_each_sensor_decimation():
    assert due(0, 9, 2).tolist() == [0, 2, 4, 6, 8]
    assert due(3, 9, 2).tolist() == [4, 6, 8]
    assert due(5, 5, 2).tolist() == []
    assert due(7, 20, 1).tolist() == list(range(7, 21))


def test_noise_is_seeded_gaussian_and_ground_truth_stays_exact():
    sm = load_sim_model(CONFIGS / "models" / "sim_biped.urdf")
    params = SimParams()
    trial = standing(sm, params, standing_stance(0.0, params.step_width))
    rows = np.zeros(20000, dtype=int)
    noise = NoiseStd(force=0.5, torque=0.05, joint_position=1e-4)
    a = take(trial, rows, rows, noise, np.random.default_rng(1))
    b = take(trial, rows, rows, noise, np.random.default_rng(1))
    assert np.array_equal(a.wrench, b.wrench)
    err = a.wrench[0, :, 2] - trial.wrench[0, 0, 2]
    assert abs(err.mean()) < 0.02 and err.std() == pytest.approx(0.5, rel=0.03)
    assert (a.joint_pos - trial.q[0, 7:]).std() == pytest.approx(1e-4, rel=0.03)
    assert np.array_equal(a.com, np.repeat(trial.com, len(rows), axis=0))
    assert np.array_equal(a.base_pos, np.repeat(trial.q[:1, :3], len(rows), axis=0))
    quiet = take(trial, rows[:5], rows[:5], NoiseStd(0, 0, 0, 0, 0, 0), np.random.default_rng(1))
    assert np.array_equal(quiet.wrench[:, 0], trial.wrench[:, 0])


def test_quaternion_matrix_matches_a_known_rotation():
    half = math.pi / 4
    quat = np.array([[math.sin(half), 0.0, 0.0, math.cos(half)]])
    assert quat_to_matrix(quat)[0] == pytest.approx(np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]), abs=1e-12)


def test_footstep_path_messages():
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    from sim.node import max_gap, steps_from_path

    path = Path()
    for frame, x, y, yaw in (("left", 0.2, 0.075, 0.0), ("Right", 0.4, -0.075, 0.3)):
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.pose.position.x, pose.pose.position.y = x, y
        pose.pose.orientation.z, pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        path.poses.append(pose)
    steps = steps_from_path(path)
    assert [s.side for s in steps] == [LEFT, RIGHT]
    assert steps[1].target.yaw == pytest.approx(0.3)
    assert max_gap(standing_stance(0.0, 0.15), steps) == pytest.approx(0.2)
    path.poses[0].header.frame_id = "base"
    with pytest.raises(FootstepError, match="footstep 1.*'left' or 'right'"):
        steps_from_path(path)
