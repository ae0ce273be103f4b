"""Per-sample model quantities of the kept samples: what RBDL gives the reference, computed with Pinocchio.

- `analysis.indicators.kinematic_samples`: CoM, its velocity, H_C and J_C, the sole points and frames, the sole
  angular velocities (world axes; the reference's `CalcPointVelocity6D` at the foot CoM has the same ω);
- the center of support (the reference's `cos`): the stance sole point, the midpoint of both in double support;
- the FPE (`analysis.fpe`, RBDL's 15-step search, ω_s = 1e-6, the model's gravity) from the center of support;
- with accelerations: the CoM acceleration and the ZMP of RBDL's `CalcZeroMomentPoint` (normal z): with the
  ground wrench f = ḣ_lin − m g and its moment n about the world origin, (−n_y/f_z, n_x/f_z, 0);
- the torso orientation and the foot links' poses (`CalcBodyWorldOrientation`, `CalcBodyToBaseCoordinates`).
Without velocities the model is evaluated at rest, for the positions only; no velocity-based PI is written then.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from analysis import capture_point as cpm
from analysis.fpe import FpeResult, foot_placement_estimator
from analysis.indicators import KinematicSamples, WrenchConvention, kinematic_samples
from analysis.model import ModelError, RobotModel
from analysis.phases import Phase

OMEGA_SMALL = 1e-6


@dataclass(frozen=True)
class ModelSamples:
    """Model quantities of n kept samples (world frame, z up); `fpe`, `com_acceleration`, `zmp` None without v/a."""

    kin: KinematicSamples
    support: np.ndarray  # (n, 3) center of support
    foot_origin: np.ndarray  # (2, n, 3) left, right foot-link origins
    foot_rotation: np.ndarray  # (2, n, 3, 3) left, right foot-link orientations (link to world)
    torso_rotation: np.ndarray  # (n, 3, 3)
    fpe: FpeResult | None
    com_acceleration: np.ndarray | None
    zmp: np.ndarray | None


def support_centre(phase: np.ndarray, sole_position: np.ndarray) -> np.ndarray:
    """(n, 3) the reference's center of support from the phase codes and the (2, n, 3) sole points."""
    stance = np.where(phase == Phase.SS_L, 0, 1)
    both = np.isin(phase, (Phase.DS, Phase.DS_FL, Phase.DS_FR))
    return cpm.support_point(stance, sole_position[0], sole_position[1], both)


def _frames_and_momentum_rate(robot: RobotModel, data: pin.Data, torso: int, q: np.ndarray, v: np.ndarray | None,
                              a: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Torso rotations, foot-link poses, and (with v and a) the centroidal momentum rate [ḣ_lin, ḣ_ang] per sample."""
    model = robot.model
    n = q.shape[0]
    torso_rot = np.empty((n, 3, 3))
    feet = np.empty((2, n, 3))
    feet_rot = np.empty((2, n, 3, 3))
    rate = np.empty((n, 6)) if v is not None and a is not None else None
    for i in range(n):
        if rate is not None and v is not None and a is not None:
            dh = pin.computeCentroidalMomentumTimeVariation(model, data, q[i], v[i], a[i])
            rate[i, :3], rate[i, 3:] = dh.linear, dh.angular
        else:
            pin.forwardKinematics(model, data, q[i])
        torso_rot[i] = pin.updateFramePlacement(model, data, torso).rotation
        for k, foot in enumerate((robot.left_foot, robot.right_foot)):
            placement = pin.updateFramePlacement(model, data, foot)
            feet[k, i], feet_rot[k, i] = placement.translation, placement.rotation
    return torso_rot, feet, feet_rot, rate


def zero_moment_point(com: np.ndarray, rate: np.ndarray, mass: float, gravity: np.ndarray) -> np.ndarray:
    """(n, 3) ZMP on z = 0 from the CoM and the centroidal momentum rate [ḣ_lin, ḣ_ang] (about the CoM)."""
    force = rate[:, :3] - mass * gravity
    moment = rate[:, 3:] + np.cross(com, force)
    return np.column_stack([-moment[:, 1] / force[:, 2], moment[:, 0] / force[:, 2], np.zeros(len(com))])


def model_samples(robot: RobotModel, torso_frame: str, q: np.ndarray, v: np.ndarray | None, a: np.ndarray | None,
                  phase: np.ndarray) -> ModelSamples:
    """Evaluate the model on the kept samples (q, v, a in Pinocchio order; v and a may be None)."""
    if not robot.model.existFrame(torso_frame):
        raise ModelError(f"torso link '{torso_frame}' is not a body of the model {robot.source}")
    rates = v if v is not None else np.zeros((q.shape[0], robot.model.nv))
    data = robot.create_data()
    soles = WrenchConvention(*(robot.model.frames[f].name for f in robot.sole_frames))
    kin = kinematic_samples(robot, q, rates, soles, data)
    torso_rot, feet, feet_rot, rate = _frames_and_momentum_rate(robot, data, robot.model.getFrameId(torso_frame), q,
                                                                v, a if v is not None else None)
    support = support_centre(phase, kin.sole_position)
    gravity = np.asarray(robot.model.gravity.linear, dtype=float)
    fpe = None
    if v is not None:
        fpe = foot_placement_estimator(robot.mass, kin.com, kin.vcom, kin.inertia_com, kin.h_com, support,
                                       gravity=gravity, omega_small=OMEGA_SMALL, solver="pattern15")
    acc = zmp = None
    if rate is not None:
        acc = rate[:, :3] / robot.mass
        zmp = zero_moment_point(kin.com, rate, robot.mass, gravity)
    return ModelSamples(kin, support, feet, feet_rot, torso_rot, fpe, acc, zmp)
