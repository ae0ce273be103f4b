"""A whole trial, precomputed when the command arrives: joint motion, base motion, sensor signals, ground truth.

Footsteps -> schedule and ZMP reference -> LIPM CoM -> swing feet -> whole-body IK at IK_RATE -> cubic
splines of base position and joints (so velocities and accelerations are consistent) evaluated on the sensor
grid -> centroidal dynamics -> foot wrenches, IMU, CoM and CoP. A falling trial switches to the rigid-body
tip-over of `sim.fall`. Every signal is noise-free here; `sim.noise` adds the sensor noise when streaming.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicSpline

from sim.dynamics import centroidal, foot_wrenches, ground_cop, imu_signals
from sim.fall import FallDecision, lying_angle, rotation, tip_over
from sim.footsteps import LEFT, Footstep, Stance
from sim.ik import WholeBodyIK, bent_knees
from sim.lipm import com_from_state
from sim.model import SimModel
from sim.params import SimParams
from sim.schedule import REST_BEFORE, GaitSchedule, schedule_walk
from sim.swing import foot_trajectories

IK_RATE = 100.0
STOP_LEAD = 0.05
STOP_BUMP = 0.3
START_BUMP = 0.5
LATE_SWING = 0.4


@dataclass(frozen=True, eq=False)
class WalkPlan:
    """What a walk was generated from, kept so that a stop can re-plan its remainder."""

    steps: tuple[Footstep, ...]
    step_time: float
    schedule: GaitSchedule
    knot_t: np.ndarray
    knot_q: np.ndarray
    knot_com: np.ndarray
    com_height: float
    fall: FallDecision | None


@dataclass(frozen=True, eq=False)
class Trial:
    """Signals on the sensor grid, time `t` (s) from the trial start; wrenches (2, n, 6) in the sensor frames.

    `q` is Pinocchio's configuration (base position, base quaternion x y z w, joints); base velocities and
    accelerations are in the world frame; IMU signals in the base frame; `cop` is NaN without foot contact.
    """

    t: np.ndarray
    q: np.ndarray
    joint_vel: np.ndarray
    base_vel: np.ndarray
    base_omega: np.ndarray
    imu_gyro: np.ndarray
    imu_acc: np.ndarray
    wrench: np.ndarray
    com: np.ndarray
    cop: np.ndarray
    final_stance: Stance
    final_status: str
    fall_start: float | None = None
    plan: WalkPlan | None = None

    @property
    def duration(self) -> float:
        """Time of the last sample, s."""
        return float(self.t[-1])

    def __len__(self) -> int:
        """Number of grid samples."""
        return len(self.t)

    def falling_by(self, t: float) -> bool:
        """Whether the robot is falling at `t` s into the trial (a fall that begins at or before it)."""
        return self.final_status == "fallen" and self.fall_start is not None and t >= self.fall_start


def base_height(sm: SimModel, max_gap: float) -> float:
    """A base height that keeps both knees bent with the feet `max_gap` apart in double support."""
    reach = 0.97 * (sm.thigh + sm.shank)
    horizontal = min(max_gap + 0.04 * sm.leg_length, 0.9 * reach)
    fit = math.sqrt(reach * reach - horizontal * horizontal) + sm.hip_drop + sm.ankle_height
    return min(0.93 * sm.leg_length, fit)


def _max_gap(stance: Stance, steps: tuple[Footstep, ...]) -> float:
    gap = abs(stance.left.x - stance.right.x)
    for s in steps:
        stance = stance.moved(s)
        gap = max(gap, abs(stance.left.x - stance.right.x))
    return gap


def _sensor_grid(params: SimParams, duration: float) -> np.ndarray:
    dt = 1.0 / params.base_rate
    return np.arange(int(math.floor(duration / dt + 1e-9)) + 1) * dt


def _rest_q(sm: SimModel, ik: WholeBodyIK, stance: Stance, height: float) -> tuple[np.ndarray, float]:
    """Standing configuration over `stance` with the base at `height`, and its CoM height."""
    q = bent_knees(sm, height)
    mid = stance.midpoint()
    q[0], q[1] = mid
    com_z = ik.com(q)[2]
    feet = np.array([[stance.left.x, stance.left.y, 0.0, stance.left.yaw],
                     [stance.right.x, stance.right.y, 0.0, stance.right.yaw]])
    return ik.solve(q, feet, np.array([mid[0], mid[1], com_z])), com_z


def _signals(sm: SimModel, params: SimParams, q: np.ndarray, v: np.ndarray, a: np.ndarray, rot: np.ndarray,
             base_vel: np.ndarray, base_omega: np.ndarray, base_acc: np.ndarray, base_alpha: np.ndarray,
             contact: np.ndarray, origins: np.ndarray) -> dict[str, np.ndarray]:
    cen = centroidal(sm, q, v, a, params.gravity)
    contact = contact & (cen.force[:, 2:3] > 0.0)
    cop, tau_z = ground_cop(cen.com, cen.force, cen.moment)
    wrench, cop_all = foot_wrenches(cop, cen.force, tau_z, origins, contact, cen.sensor_pos, cen.sensor_rot)
    gyro, spec = imu_signals(rot, base_omega, base_acc, params.gravity)
    return dict(wrench=wrench, com=cen.com, cop=cop_all, imu_gyro=gyro, imu_acc=spec)


def _pin_velocities(rot: np.ndarray, base_vel: np.ndarray, base_omega: np.ndarray, base_acc: np.ndarray,
                    base_alpha: np.ndarray, jvel: np.ndarray, jacc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World-frame base rates -> Pinocchio free-flyer v and a (base-local linear and angular parts)."""
    rt = np.transpose(rot, (0, 2, 1))
    vl = np.einsum("nij,nj->ni", rt, base_vel)
    va = np.einsum("nij,nj->ni", rt, base_omega)
    al = np.einsum("nij,nj->ni", rt, base_acc) - np.cross(va, vl)
    aa = np.einsum("nij,nj->ni", rt, base_alpha)
    return np.hstack([vl, va, jvel]), np.hstack([al, aa, jacc])


def standing(sm: SimModel, params: SimParams, stance: Stance, step_length: float | None = None) -> Trial:
    """A one-sample trial: the robot standing still over `stance` (held while idle)."""
    ik = WholeBodyIK(sm)
    q, _ = _rest_q(sm, ik, stance, base_height(sm, step_length or abs(stance.left.x - stance.right.x)))
    return _static(sm, params, q[None], stance, "idle")


def _static(sm: SimModel, params: SimParams, q: np.ndarray, stance: Stance, status: str,
            contact: bool = True) -> Trial:
    n = q.shape[0]
    zeros3 = np.zeros((n, 3))
    nj = sm.model.nv - 6
    rot = np.stack([pin.Quaternion(np.asarray(qq[3:7])).toRotationMatrix() for qq in q])
    v, a = _pin_velocities(rot, zeros3, zeros3, zeros3, zeros3, np.zeros((n, nj)), np.zeros((n, nj)))
    origins = np.array([[[stance.left.x, stance.left.y]] * n, [[stance.right.x, stance.right.y]] * n])
    sig = _signals(sm, params, q, v, a, rot, zeros3, zeros3, zeros3, zeros3,
                   np.full((n, 2), contact), origins)
    return Trial(np.zeros(n), q, np.zeros((n, nj)), zeros3, zeros3, final_stance=stance, final_status=status, **sig)


def generate_walk(sm: SimModel, params: SimParams, stance: Stance, steps: tuple[Footstep, ...], step_time: float,
                  fall: FallDecision | None = None, start_q: np.ndarray | None = None) -> Trial:
    """The whole trial for `steps` from `stance` (feet on the ground, robot at rest in `start_q`).

    The robot first settles from `start_q` to the knee bend the step length needs (during the initial rest).
    """
    ik = WholeBodyIK(sm)
    if fall is not None and fall.falls:
        steps = steps[: fall.step + 1]
    height = base_height(sm, _max_gap(stance, steps))
    schedule = schedule_walk(stance, steps, step_time, params.double_support_ratio)
    tk = np.arange(int(math.ceil(schedule.duration * IK_RATE)) + 1) / IK_RATE
    q0, com_z = _rest_q(sm, ik, stance, height)
    z_start = com_z if start_q is None else float(ik.com(start_q)[2])
    omega2 = params.gravity / com_z
    zmp = schedule.zmp(tk)
    com_xy, _ = com_from_state(zmp, 1.0 / IK_RATE, omega2, zmp[0], np.zeros(2), START_BUMP)
    settle = np.clip((tk - 0.1) / (0.8 * REST_BEFORE), 0.0, 1.0)
    settle = settle ** 3 * (10 - 15 * settle + 6 * settle ** 2)
    com = np.column_stack([com_xy, z_start + (com_z - z_start) * settle])
    feet = foot_trajectories(schedule, tk, params.swing_height_ratio * sm.leg_length)
    knots = ik.solve_sequence(q0 if start_q is None else start_q, feet, com)
    plan = WalkPlan(steps, step_time, schedule, tk, knots, com, com_z, fall)
    return realise(sm, params, plan)


def stop_walk(sm: SimModel, params: SimParams, trial: Trial, t_now: float) -> Trial | None:
    """The trial re-planned to stop within one step: the step under way is finished and, in double support
    or late in a swing (the CoM already heading for the next stance foot), the next step is still taken.

    Returns None when there is nothing to change (not walking any more, or already on the last step).
    """
    plan = trial.plan
    if plan is None or trial.falling_by(t_now):
        return None
    i_s = int(np.searchsorted(plan.knot_t, t_now + STOP_LEAD))
    if i_s >= len(plan.knot_t) - 2:
        return None
    t_s = plan.knot_t[i_s]
    swings = plan.schedule.swings
    started = sum(1 for s in swings if s.t_lift < t_s)
    in_swing = any(s.t_lift < t_s < s.t_land - LATE_SWING * plan.step_time for s in swings)
    n_keep = started if in_swing or t_s <= REST_BEFORE / 2 else started + 1
    kept = tuple(s.step for s in swings[:n_keep])
    if len(kept) == len(plan.steps):
        return None
    stance = plan.schedule.stance0
    ik = WholeBodyIK(sm)
    omega2 = params.gravity / plan.com_height
    if kept:
        schedule = schedule_walk(stance, kept, plan.step_time, params.double_support_ratio)
    else:
        schedule = schedule_walk(stance, (), plan.step_time, params.double_support_ratio)
    tk = np.arange(int(math.ceil(max(schedule.duration, t_s + 1.5) * IK_RATE)) + 1) / IK_RATE
    dt = 1.0 / IK_RATE
    zmp = schedule.zmp(tk)
    x0 = plan.knot_com[i_s, :2]
    v0 = (plan.knot_com[i_s + 1, :2] - plan.knot_com[i_s, :2]) / dt
    tail, _ = com_from_state(zmp[i_s:], dt, omega2, x0, v0, STOP_BUMP)
    com_xy = np.vstack([plan.knot_com[:i_s, :2], tail])
    com_z = np.full(len(tk), plan.com_height)
    m = min(len(tk), len(plan.knot_t))
    com_z[:m] = plan.knot_com[:m, 2]
    com = np.column_stack([com_xy, com_z])
    feet = foot_trajectories(schedule, tk, params.swing_height_ratio * sm.leg_length)
    knots = np.vstack([plan.knot_q[:i_s], ik.solve_sequence(plan.knot_q[i_s - 1] if i_s else plan.knot_q[0],
                                                             feet[:, i_s:], com[i_s:])])
    fall = plan.fall if plan.fall is not None and plan.fall.falls and plan.fall.step < len(kept) else None
    new_plan = WalkPlan(kept, plan.step_time, schedule, tk, knots, com, plan.com_height, fall)
    return realise(sm, params, new_plan)


def realise(sm: SimModel, params: SimParams, plan: WalkPlan) -> Trial:
    """Sensor-grid signals of a planned walk (with its fall, if it falls)."""
    schedule = plan.schedule
    tk, knots = plan.knot_t, plan.knot_q
    cols = np.r_[0:3, 7:sm.model.nq]
    spline = CubicSpline(tk, knots[:, cols], axis=0, bc_type="clamped")
    t = _sensor_grid(params, tk[-1])
    y, yd, ydd = spline(t), spline(t, 1), spline(t, 2)
    n = len(t)
    q = np.empty((n, sm.model.nq))
    q[:, 0:3] = y[:, :3]
    q[:, 3:7] = knots[0, 3:7]
    q[:, 7:] = y[:, 3:]
    base_vel, base_acc = yd[:, :3], ydd[:, :3]
    base_omega = np.zeros((n, 3))
    base_alpha = np.zeros((n, 3))
    jvel, jacc = yd[:, 3:], ydd[:, 3:]
    rot = np.repeat(pin.Quaternion(knots[0, 3:7]).toRotationMatrix()[None], n, axis=0)
    contact = schedule.contact(t)
    origins = foot_trajectories(schedule, t, 0.0)[:, :, :2]
    status = "done"
    fall_start = None
    final_stance = schedule.final_stance()
    if plan.fall is not None and plan.fall.falls:
        swing = schedule.swings[plan.fall.step]
        fall_start = swing.t_lift + 0.5 * (swing.t_land - swing.t_lift)
        i_f = int(np.searchsorted(t, fall_start))
        fall_start = float(t[i_f])
        fallen = _tip_over(sm, params, q[i_f], base_vel[i_f], jvel[i_f], swing, t[i_f])
        q = np.vstack([q[:i_f], fallen["q"]])
        rot = np.concatenate([rot[:i_f], fallen["rot"]])
        base_vel = np.vstack([base_vel[:i_f], fallen["vel"]])
        base_acc = np.vstack([base_acc[:i_f], fallen["acc"]])
        base_omega = np.vstack([base_omega[:i_f], fallen["omega"]])
        base_alpha = np.vstack([base_alpha[:i_f], fallen["alpha"]])
        m = fallen["q"].shape[0]
        jvel = np.vstack([jvel[:i_f], np.zeros((m, jvel.shape[1]))])
        jacc = np.vstack([jacc[:i_f], np.zeros((m, jacc.shape[1]))])
        contact = np.vstack([contact[:i_f], fallen["contact"]])
        origins = np.concatenate([origins[:, :i_f], np.repeat(origins[:, i_f - 1:i_f], m, axis=1)], axis=1)
        t = np.arange(len(q)) / params.base_rate
        status = "fallen"
        final_stance = swing.start
    v, a = _pin_velocities(rot, base_vel, base_omega, base_acc, base_alpha, jvel, jacc)
    sig = _signals(sm, params, q, v, a, rot, base_vel, base_omega, base_acc, base_alpha, contact, origins)
    return Trial(t, q, jvel, base_vel, base_omega, final_stance=final_stance, final_status=status,
                 fall_start=fall_start, plan=plan, **sig)


def _tip_over(sm: SimModel, params: SimParams, q: np.ndarray, base_vel: np.ndarray, jvel: np.ndarray,
              swing, t0: float) -> dict[str, np.ndarray]:
    """The rigid-body fall over the outer edge of the stance foot of `swing`, from configuration q."""
    model = sm.model
    data = model.createData()
    support = 1 - swing.side
    foot = swing.start.foot(support)
    poly = params.polygon(support)
    edge_y = poly[:, 1].max() if support == LEFT else poly[:, 1].min()
    c, s = math.cos(foot.yaw), math.sin(foot.yaw)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    pivot = np.array([foot.x, foot.y, 0.0]) + rz @ np.array([poly[:, 0].mean(), edge_y, 0.0])
    axis = rz @ np.array([-1.0 if support == LEFT else 1.0, 0.0, 0.0])
    v = np.zeros(model.nv)
    v[:3] = base_vel
    v[6:] = jvel
    pin.ccrba(model, data, q, v)
    com = pin.centerOfMass(model, data, q, v).copy()
    vcom = data.vcom[0].copy()
    inertia = data.Ig.inertia.copy()
    pin.forwardKinematics(model, data, q)
    points = np.array([data.oMi[j].translation for j in range(1, model.njoints)])
    points = points[points[:, 2] > 0.2 * sm.leg_length]
    end = lying_angle(points, pivot, axis, 0.06 * sm.leg_length)
    tip = tip_over(com, vcom, inertia, sm.mass, pivot, axis, params.gravity, end, 1.0 / params.base_rate)
    hold = int(round(0.5 * params.base_rate))
    angle = np.concatenate([tip.angle, np.full(hold, tip.angle[-1])])
    rate = np.concatenate([tip.rate, np.zeros(hold)])
    acc = np.concatenate([tip.acc, np.zeros(hold)])
    m = len(angle)
    r_rot = rotation(axis, angle)
    rel0 = q[:3] - pivot
    rel = np.einsum("nij,j->ni", r_rot, rel0)
    omega = rate[:, None] * axis
    alpha = acc[:, None] * axis
    pos = pivot + rel
    vel = np.cross(omega, rel)
    accel = np.cross(alpha, rel) + np.cross(omega, np.cross(omega, rel))
    r0 = pin.Quaternion(q[3:7]).toRotationMatrix()
    rot = r_rot @ r0
    qs = np.repeat(q[None], m, axis=0)
    qs[:, :3] = pos
    qs[:, 3:7] = np.array([pin.Quaternion(r).coeffs() for r in rot])
    contact = np.zeros((m, 2), dtype=bool)
    contact[: int(round(tip.t_impact * params.base_rate)), support] = True
    return dict(q=qs, rot=rot, vel=vel, acc=accel, omega=omega, alpha=alpha, contact=contact)


def held(sm: SimModel, params: SimParams, trial: Trial) -> Trial:
    """The robot kept still in the last pose of `trial`: standing, or lying on the ground after a fall."""
    fallen = trial.final_status == "fallen"
    status = "fallen" if fallen else "done"
    return _static(sm, params, trial.q[-1:], trial.final_stance, status, contact=not fallen)
