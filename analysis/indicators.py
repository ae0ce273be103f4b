"""All per-sample I3SA stability indicators of one trial (indicators.md §3–§9), in one call.

`compute_indicators(robot, trial, contact_left, contact_right, config)` is the single entry point used by the
pipeline: it runs the Pinocchio quantities once per sample (CoM, centroidal momentum and inertia, foot poses
and velocities), then evaluates every indicator vectorised over the samples. Decisions (details in each module):
CoP from steps 1–4 with a configurable wrench frame (`cop`); BoS = hull of the sole corners of the feet in
contact, world xy (`support`); center of support r_S = stance sole centre in SS, midpoint of the sole centres in
DS, used by CP, FPE and orbital energy; CP V2 by default (`capture_point`); FPE by grid + bracketed refinement
(`fpe`); d/dt d_BF per support phase by a local-quadratic slope with a 6 Hz cut-off, NaN where its window
does not fit inside the phase (`smoothing.phase_slope`); stance foot in DS = the trailing foot (`phases`);
flight samples get NaN CoP, distances and stance-foot velocity. The model mass is used for all dynamics;
`norm_mass` (77.5 kg for REEM-C) only for the AM normalisation (indicators.md §1).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from analysis import capture_point as cpm
from analysis.angular_momentum import normalised_angular_momentum
from analysis.cop import combined_cop, foot_cop
from analysis.foot_velocity import stance_angular_velocity
from analysis.fpe import SOLVERS, foot_placement_estimator
from analysis.model import RobotModel
from analysis.orbital_energy import orbital_energy
from analysis.phases import Phase, phases_from_contacts, stance_foot
from analysis.smoothing import DD_BF_CUTOFF, halfwidth_for_cutoff, phase_slope, piecewise_derivative
from analysis.support import signed_distance
from analysis.trial_data import TrialData

DD_BF_METHODS = ("local_quadratic", "spline")


@dataclass(frozen=True)
class WrenchConvention:
    """Where a foot's measured wrench is expressed: about `frame` + `offset` (m, in that frame's axes).

    `world_aligned` True means the force/torque components are in world axes (the eb_hum_bench CSV convention of
    the reference code); False means they are in the axes of `frame`.
    """

    left_frame: str = "left_sole_link"
    right_frame: str = "right_sole_link"
    left_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    right_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    world_aligned: bool = False


@dataclass(frozen=True)
class IndicatorConfig:
    """Choices of the indicator computation; defaults are the project's decisions (see each module's docstring).

    `leg_length` (m) and `norm_mass` (kg, None = model mass) normalise the angular momentum (§8).
    `cp_variant` "V1" textbook ICP or "V2" I3SA's FPE-direction CP (§5). `fpe_solver` "bracketed" (grid scan +
    bracketed refinement), "brentq" (scipy per sample) or "pattern15" (RBDL's 15-step search, to reproduce I3SA).
    `dd_bf_method` "local_quadratic" (default: per-phase Savitzky–Golay slope, −3 dB at `dd_bf_cutoff` Hz,
    `smoothing.phase_slope`) or "spline" (I3SA's per-phase smoothing spline with λ = `smoothing_lam` in the
    data's time base, None = GCV, runs shorter than `min_phase_samples` NaN; kept to reproduce the reference).
    `cop_min_force` (N): a foot enters the combined CoP in a sample only if it reads at least this normal force.
    """

    leg_length: float
    norm_mass: float | None = None
    cp_variant: str = "V2"
    fpe_solver: str = "bracketed"
    omega_small: float = 1e-6
    wrench: WrenchConvention = field(default_factory=WrenchConvention)
    dd_bf_method: str = "local_quadratic"
    dd_bf_cutoff: float = DD_BF_CUTOFF
    smoothing_lam: float | None = None
    min_phase_samples: int = 5
    cop_min_force: float = 10.0


@dataclass(frozen=True)
class Indicators:
    """Per-sample indicator arrays of one trial (n samples, SI units, world frame, z up). NaN where undefined.

    phase: `analysis.phases.Phase` codes; stance: 0 left, 1 right, -1 none. Distances d_* are signed distances to
    the base-of-support edge, positive inside. am is H_C / (m_n l^2) (1/s). orbital_energy is (n, 2) for x, y (m²/s²).
    """

    t: np.ndarray
    phase: np.ndarray
    stance: np.ndarray
    com: np.ndarray
    vcom: np.ndarray
    cop: np.ndarray
    d_bp: np.ndarray
    cp: np.ndarray
    d_bc: np.ndarray
    fpe: np.ndarray
    d_bf: np.ndarray
    fpe_projection_error: np.ndarray
    dd_bf: np.ndarray
    am: np.ndarray
    foot_angular_velocity: np.ndarray
    orbital_energy: np.ndarray


@dataclass(frozen=True)
class KinematicSamples:
    """Pinocchio quantities per sample: CoM state, centroidal momentum/inertia, sole and wrench-frame poses, sole ω."""

    com: np.ndarray
    vcom: np.ndarray
    h_com: np.ndarray
    inertia_com: np.ndarray
    sole_rotation: np.ndarray  # (2, n, 3, 3) left, right
    sole_position: np.ndarray  # (2, n, 3)
    sole_angular_velocity: np.ndarray  # (2, n, 3) world axes
    wrench_rotation: np.ndarray  # (2, n, 3, 3)
    wrench_position: np.ndarray  # (2, n, 3)


def kinematic_samples(robot: RobotModel, q: np.ndarray, v: np.ndarray, wrench: WrenchConvention,
                      data: pin.Data | None = None) -> KinematicSamples:
    """Run Pinocchio once per sample (forward kinematics with v, frame placements/velocities, ccrba).

    `data` lets a caller that evaluates the model again reuse one Pinocchio data (creating one is not free).
    """
    model = robot.model
    data = robot.create_data() if data is None else data
    for name in (wrench.left_frame, wrench.right_frame):
        if not model.existFrame(name):
            raise ValueError(f"wrench frame '{name}' is not a frame of the model {robot.source}")
    soles = robot.sole_frames
    wframes = (model.getFrameId(wrench.left_frame), model.getFrameId(wrench.right_frame))
    frames = tuple(dict.fromkeys((*soles, *wframes)))
    n = q.shape[0]
    com, vcom, h_com = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    inertia = np.empty((n, 3, 3))
    rot = {f: np.empty((n, 3, 3)) for f in frames}
    pos = {f: np.empty((n, 3)) for f in frames}
    omega = {f: np.empty((n, 3)) for f in soles}
    lwa = pin.LOCAL_WORLD_ALIGNED
    for i in range(n):
        qi, vi = q[i], v[i]
        pin.forwardKinematics(model, data, qi, vi)
        for f in frames:
            oMf = pin.updateFramePlacement(model, data, f)
            rot[f][i] = oMf.rotation
            pos[f][i] = oMf.translation
        for f in soles:
            omega[f][i] = pin.getFrameVelocity(model, data, f, lwa).angular
        pin.ccrba(model, data, qi, vi)
        com[i] = data.com[0]
        h_com[i] = data.hg.angular
        vcom[i] = data.hg.linear
        inertia[i] = data.Ig.inertia
    vcom /= robot.mass
    offsets = (np.asarray(wrench.left_offset, dtype=float), np.asarray(wrench.right_offset, dtype=float))
    w_rot = np.stack([rot[f] if not wrench.world_aligned else np.broadcast_to(np.eye(3), (n, 3, 3)) for f in wframes])
    w_pos = np.stack([pos[f] + np.einsum("nij,j->ni", rot[f], off) for f, off in zip(wframes, offsets, strict=True)])
    return KinematicSamples(
        com, vcom, h_com, inertia,
        np.stack([rot[f] for f in soles]), np.stack([pos[f] for f in soles]),
        np.stack([omega[f] for f in soles]), w_rot, w_pos,
    )


def support_distances(
    robot: RobotModel, kin: KinematicSamples, phase: np.ndarray, points: np.ndarray
) -> np.ndarray:
    """(n, m) signed distances of points (n, m, 3) to the base of support of each sample's phase (NaN in flight)."""
    n = phase.shape[0]
    corners = []
    for foot, poly in enumerate(robot.polygons):
        local = np.column_stack([poly, np.zeros(len(poly))])
        corners.append(np.einsum("nij,kj->nki", kin.sole_rotation[foot], local)[..., :2] + kin.sole_position[foot][:, None, :2])
    out = np.full((n, points.shape[1]), np.nan)
    groups = (
        (phase == Phase.SS_L, corners[0]),
        (phase == Phase.SS_R, corners[1]),
        (np.isin(phase, (Phase.DS, Phase.DS_FL, Phase.DS_FR)), np.concatenate(corners, axis=1)),
    )
    for mask, verts in groups:
        if mask.any():
            out[mask] = signed_distance(points[mask][..., :2], verts[mask])
    return out


def compute_indicators(
    robot: RobotModel,
    trial: TrialData,
    contact_left: np.ndarray,
    contact_right: np.ndarray,
    config: IndicatorConfig,
) -> Indicators:
    """Compute every per-sample indicator of `trial` (q and v required) given per-sample contact masks."""
    if config.cp_variant not in ("V1", "V2"):
        raise ValueError(f"unknown capture-point variant '{config.cp_variant}' (expected V1 or V2)")
    if config.dd_bf_method not in DD_BF_METHODS:
        raise ValueError(f"unknown d/dt d_BF method '{config.dd_bf_method}' (expected one of {', '.join(DD_BF_METHODS)})")
    if config.fpe_solver not in SOLVERS:
        raise ValueError(f"unknown FPE solver '{config.fpe_solver}' (expected one of {', '.join(SOLVERS)})")
    if trial.v is None:
        raise ValueError(f"{trial.source}: no velocities (run preprocessing first)")
    if tuple(trial.joint_names) != robot.joint_names:
        raise ValueError(f"{trial.source}: joint order does not match the model {robot.source}")
    if not np.all(np.isfinite(trial.q)) or not np.all(np.isfinite(trial.v)):
        raise ValueError(f"{trial.source}: q/v contain NaN (base pose missing? run preprocessing first)")
    contact_left = np.asarray(contact_left, dtype=bool)
    contact_right = np.asarray(contact_right, dtype=bool)
    if contact_left.shape != (trial.n,) or contact_right.shape != (trial.n,):
        raise ValueError(f"{trial.source}: contact masks must have shape ({trial.n},)")
    g = float(np.linalg.norm(robot.model.gravity.linear))
    kin = kinematic_samples(robot, trial.q, trial.v, config.wrench)
    phase = phases_from_contacts(contact_left, contact_right)
    stance = stance_foot(phase)
    both = contact_left & contact_right
    r_s = cpm.support_point(stance, kin.sole_position[0], kin.sole_position[1], both)

    wrenches = (trial.left, trial.right)
    cops = np.stack([
        foot_cop(w.force, w.torque, kin.wrench_rotation[j], kin.wrench_position[j], kin.sole_rotation[j], kin.sole_position[j])
        for j, w in enumerate(wrenches)
    ])
    fz = np.stack([np.einsum("nij,nj->ni", kin.wrench_rotation[j], w.force)[:, 2] for j, w in enumerate(wrenches)])
    cop = combined_cop(cops, fz, np.stack([contact_left, contact_right]), config.cop_min_force)

    valid = np.isfinite(r_s).all(axis=1)
    fpe_pt = np.full((trial.n, 3), np.nan)
    u = np.full((trial.n, 3), np.nan)
    eps = np.full(trial.n, np.nan)
    if valid.any():
        res = foot_placement_estimator(
            robot.mass, kin.com[valid], kin.vcom[valid], kin.inertia_com[valid], kin.h_com[valid], r_s[valid],
            gravity=robot.model.gravity.linear, omega_small=config.omega_small, solver=config.fpe_solver,
        )
        fpe_pt[valid], u[valid], eps[valid] = res.r_f, res.u, res.projection_error
    if config.cp_variant == "V1":
        cp = cpm.capture_point_v1(kin.com, kin.vcom, r_s, g)
    else:
        cp = cpm.capture_point_v2(kin.com, kin.vcom, r_s, u, g)

    dist = support_distances(robot, kin, phase, np.stack([cop, cp, fpe_pt], axis=1))
    d_bf = dist[:, 2]
    if config.dd_bf_method == "spline":
        dd_bf = piecewise_derivative(trial.t, d_bf, phase, lam=config.smoothing_lam, min_samples=config.min_phase_samples)
    else:
        dd_bf = phase_slope(trial.t, d_bf, phase, halfwidth_for_cutoff(config.dd_bf_cutoff))
    norm_mass = robot.mass if config.norm_mass is None else config.norm_mass
    h = (kin.com - r_s)[:, 2]
    return Indicators(
        t=trial.t, phase=phase, stance=stance, com=kin.com, vcom=kin.vcom,
        cop=cop, d_bp=dist[:, 0], cp=cp, d_bc=dist[:, 1], fpe=fpe_pt, d_bf=d_bf, fpe_projection_error=eps,
        dd_bf=dd_bf, am=normalised_angular_momentum(kin.h_com, norm_mass, config.leg_length),
        foot_angular_velocity=stance_angular_velocity(kin.sole_angular_velocity[0], kin.sole_angular_velocity[1], stance),
        orbital_energy=orbital_energy(kin.com, kin.vcom, r_s, h, g),
    )
