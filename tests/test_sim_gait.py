"""Walking of the simulated biped without ROS: footsteps, schedule, LIPM, swing feet, IK, stop."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from sim.footsteps import LEFT, RIGHT, FootstepError, check_footsteps, plan_walk_steps, standing_stance
from sim.ik import WholeBodyIK, bent_knees
from sim.lipm import com_from_state, solve_com, zmp_of
from sim.model import load_sim_model
from sim.params import SimParams
from sim.schedule import schedule_walk
from sim.swing import foot_trajectories
from sim.trajectory import generate_walk, stop_walk
from testkit.sim_process import CONFIGS


@pytest.fixture(scope="module")
def sm():
    return load_sim_model(CONFIGS / "models" / "sim_biped.urdf")


@pytest.fixture(scope="module")
def walk10(sm):
    params = SimParams()
    stance = standing_stance(0.0, params.step_width)
    steps = plan_walk_steps(stance, 10, 0.20)
    return params, stance, steps, generate_walk(sm, params, stance, steps, 1.0)


def test_walk_steps_alternate_and_keep_the_ankles_one_step_apart():
    stance = standing_stance(0.0, 0.15)
    steps = plan_walk_steps(stance, 5, 0.2)
    assert [s.side for s in steps] == [LEFT, RIGHT, LEFT, RIGHT, LEFT]
    assert [s.target.x for s in steps] == pytest.approx([0.2, 0.4, 0.6, 0.8, 1.0])
    assert [s.target.y for s in steps] == pytest.approx([0.075, -0.075] * 2 + [0.075])
    with pytest.raises(FootstepError, match="nsteps"):
        plan_walk_steps(stance, 0, 0.2)
    with pytest.raises(FootstepError, match="step_length"):
        plan_walk_steps(stance, 3, -0.1)
    with pytest.raises(FootstepError, match="footstep 1"):
        check_footsteps(stance, plan_walk_steps(stance, 2, 0.9), 0.8)


def test_schedule_times_and_zmp_reference():
    stance = standing_stance(0.0, 0.15)
    steps = plan_walk_steps(stance, 3, 0.2)
    sched = schedule_walk(stance, steps, 1.0, 0.25)
    lifts = [s.t_lift for s in sched.swings]
    assert np.diff(lifts) == pytest.approx([1.0, 1.0])
    assert all(s.t_land - s.t_lift == pytest.approx(0.75) for s in sched.swings)
    # In single support the ZMP reference sits on the stance sole origin.
    mid = np.array([(sched.swings[0].t_lift + sched.swings[0].t_land) / 2])
    assert sched.zmp(mid)[0] == pytest.approx([0.0, -0.075])
    assert sched.zmp(np.array([0.0, sched.duration])).tolist() == [[0.0, 0.0], [0.5, 0.0]]
    contact = sched.contact(mid)
    assert contact.tolist() == [[False, True]]


def test_lipm_realises_the_zmp_reference_exactly():
    dt, omega2 = 0.01, 9.81 / 0.8
    t = np.arange(0, 6, dt)
    zmp = np.column_stack([np.clip(t - 2, 0, 1) * 0.3, np.where((t > 2) & (t < 3), 0.05, 0.0)])
    com = solve_com(zmp, dt, omega2, zmp[0], zmp[-1])
    assert np.allclose(zmp_of(com, dt, omega2), zmp[1:-1], atol=1e-12)
    assert com[0] == pytest.approx(zmp[0]) and com[-1] == pytest.approx(zmp[-1])
    com2, realised = com_from_state(zmp, dt, omega2, np.array([0.0, 0.0]), np.array([0.1, -0.05]), 0.3)
    assert (com2[1] - com2[0]) / dt == pytest.approx([0.1, -0.05])
    assert np.allclose(zmp_of(com2, dt, omega2), realised[1:-1], atol=1e-12)
    assert np.allclose(realised[40:], zmp[40:])


def test_swing_lifts_and_lands_softly():
    stance = standing_stance(0.0, 0.15)
    steps = plan_walk_steps(stance, 1, 0.2)
    sched = schedule_walk(stance, steps, 1.0, 0.25)
    s = sched.swings[0]
    t = np.linspace(s.t_lift, s.t_land, 101)
    feet = foot_trajectories(sched, t, 0.06)
    assert feet[LEFT, 50, 2] == pytest.approx(0.06)
    assert feet[LEFT, 0, :3] == pytest.approx([0.0, 0.075, 0.0])
    assert feet[LEFT, -1, :3] == pytest.approx([0.2, 0.075, 0.0])
    assert np.all(feet[RIGHT, :, :3] == np.array([0.0, -0.075, 0.0]))
    assert np.abs(feet[LEFT, 1, :3] - feet[LEFT, 0, :3]).max() < 1e-4


def test_ik_reaches_feet_and_com(sm):
    ik = WholeBodyIK(sm)
    q0 = bent_knees(sm, 0.78)
    feet = np.array([[0.1, 0.08, 0.03, 0.1], [-0.05, -0.07, 0.0, 0.0]])
    com = np.array([0.02, -0.03, ik.com(q0)[2]])
    q = ik.solve(q0, feet, com)
    data = sm.model.createData()
    pin.framesForwardKinematics(sm.model, data, q)
    for side in (LEFT, RIGHT):
        m = data.oMf[sm.sole_ids[side]]
        assert m.translation == pytest.approx(feet[side, :3], abs=1e-8)
        assert np.arctan2(m.rotation[1, 0], m.rotation[0, 0]) == pytest.approx(feet[side, 3], abs=1e-8)
    assert pin.centerOfMass(sm.model, data, q) == pytest.approx(com, abs=1e-8)
    assert q[3:7] == pytest.approx([0, 0, 0, 1])


def test_walk_keeps_stance_feet_still_and_realises_the_plan(sm, walk10):
    params, stance, steps, trial = walk10
    data = sm.model.createData()
    sched = trial.plan.schedule
    contact = sched.contact(trial.t)
    for k in range(0, len(trial), 7):
        pin.framesForwardKinematics(sm.model, data, trial.q[k])
        for side in (LEFT, RIGHT):
            if contact[k, side]:
                z = data.oMf[sm.sole_ids[side]].translation[2]
                assert abs(z) < 5e-4
    pin.framesForwardKinematics(sm.model, data, trial.q[-1])
    final = sched.final_stance()
    assert data.oMf[sm.sole_ids[LEFT]].translation[:2] == pytest.approx([final.left.x, final.left.y], abs=1e-4)
    assert data.oMf[sm.sole_ids[RIGHT]].translation[:2] == pytest.approx([final.right.x, final.right.y], abs=1e-4)
    assert trial.final_status == "done"


def test_stop_finishes_the_current_step_or_takes_one_more_late_in_a_swing(sm, walk10):
    params, stance, steps, trial = walk10
    swing = trial.plan.schedule.swings[2]
    early = swing.t_lift + 0.1
    stopped = stop_walk(sm, params, trial, early)
    assert stopped is not None and len(stopped.plan.steps) == 3
    late = stop_walk(sm, params, trial, swing.t_land - 0.2)
    assert late is not None and len(late.plan.steps) == 4
    k = int(np.searchsorted(trial.t, early))
    assert np.abs(stopped.q[:k] - trial.q[:k]).max() < 1e-6
    fz = stopped.wrench[:, :, 2]
    tds = sum(int(np.sum((fz[j, 1:] >= 10) & (fz[j, :-1] < 10))) for j in (0, 1))
    assert tds == 3
    assert stop_walk(sm, params, trial, trial.duration - 0.5) is None
