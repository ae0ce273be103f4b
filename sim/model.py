"""The simulated biped's Pinocchio model: URDF with a free-flyer base, frame ids and leg geometry.

The sim needs the sole and ankle-sensor frames, which q/v entries drive each leg, and the leg's segment
lengths (to choose a CoM height that keeps the knees bent for a commanded step length).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

LEG_JOINTS = tuple(f"leg_{side}_{i}_joint" for side in ("left", "right") for i in range(1, 7))
SOLE_FRAMES = ("left_sole_link", "right_sole_link")
SENSOR_FRAMES = ("left_ankle_ft_link", "right_ankle_ft_link")


class SimModelError(ValueError):
    """A model file the sim cannot walk with; the message names the file and what is missing."""


@dataclass(frozen=True, eq=False)
class SimModel:
    """The biped model plus what the gait generator needs to know about it."""

    model: pin.Model
    path: str
    joint_names: tuple[str, ...]
    mass: float
    sole_ids: tuple[int, int]
    sensor_ids: tuple[int, int]
    leg_q: np.ndarray
    leg_v: np.ndarray
    thigh: float
    shank: float
    hip_drop: float
    ankle_height: float
    hip_width: float
    sensor_height: float

    @property
    def leg_length(self) -> float:
        """Sole to base link in the zero pose, m."""
        return self.hip_drop + self.thigh + self.shank + self.ankle_height

    def neutral(self) -> np.ndarray:
        """The zero configuration with the base at the origin."""
        return pin.neutral(self.model)


def _frame(model: pin.Model, name: str, path: Path) -> int:
    if not model.existFrame(name):
        raise SimModelError(f"{path}: frame '{name}' not in the model (the sim needs {', '.join(SOLE_FRAMES + SENSOR_FRAMES)})")
    return model.getFrameId(name)


def load_sim_model(path: str | Path) -> SimModel:
    """Load a biped URDF with REEM-C joint names, sole frames and ankle F/T sensor frames."""
    path = Path(path)
    if not path.is_file():
        raise SimModelError(f"{path}: model file not found")
    try:
        model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        raise SimModelError(f"{path}: cannot parse URDF ({exc})") from exc
    names = tuple(model.names[j] for j in range(2, model.njoints))
    missing = [j for j in LEG_JOINTS if j not in names]
    if missing:
        raise SimModelError(f"{path}: leg joints missing: {', '.join(missing)}")
    ids = [model.getJointId(j) for j in LEG_JOINTS]
    leg_q = np.array([model.idx_qs[j] for j in ids])
    leg_v = np.array([model.idx_vs[j] for j in ids])
    sole_ids = (_frame(model, SOLE_FRAMES[0], path), _frame(model, SOLE_FRAMES[1], path))
    sensor_ids = (_frame(model, SENSOR_FRAMES[0], path), _frame(model, SENSOR_FRAMES[1], path))
    data = model.createData()
    q0 = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q0)
    hip = data.oMi[model.getJointId("leg_left_3_joint")].translation
    knee = data.oMi[model.getJointId("leg_left_4_joint")].translation
    ankle = data.oMi[model.getJointId("leg_left_5_joint")].translation
    sole_l, sole_r = (data.oMf[i].translation for i in sole_ids)
    sensor = data.oMf[sensor_ids[0]].translation
    mass = float(sum(model.inertias[j].mass for j in range(model.njoints)))
    return SimModel(
        model=model,
        path=str(path),
        joint_names=names,
        mass=mass,
        sole_ids=sole_ids,
        sensor_ids=sensor_ids,
        leg_q=leg_q,
        leg_v=leg_v,
        thigh=float(np.linalg.norm(knee - hip)),
        shank=float(np.linalg.norm(ankle - knee)),
        hip_drop=float(-hip[2]),
        ankle_height=float(ankle[2] - sole_l[2]),
        hip_width=float(sole_l[1] - sole_r[1]),
        sensor_height=float(sensor[2] - sole_l[2]),
    )
