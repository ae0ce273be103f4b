"""The robot side files of an export: EUROBENCH `robot_info.yaml` and the reference PI's `robot.yaml`.

`robot.yaml` follows eb_hum_bench's REEM-C file (eurobench.md §2): base coordinate names, leg length, mass,
gravity, the foot joints, and the sole corners and centre in the foot joint's frame (the reference has no sole
frames; it places the sole from these). `robot_info.yaml` is the EUROBENCH anthropometry: `key: value`, lengths
in metres, the keys naming the segment. `FRAME` and `UNITS` state the dataset's axes (z up, unlike EUROBENCH's
y-up global frame) and units; `index.yaml` carries them in full.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from analysis.base_coordinates import BASE_COLUMNS
from analysis.model import RobotModel

if TYPE_CHECKING:
    import pinocchio as pin

FRAME = {
    "name": "world",
    "up": "z",
    "axes": "right-handed: z up (against gravity), x the walking direction, y to the robot's left",
    "origin": "on the ground, midpoint of the two soles at the trial's first sample (base reconstructed from the "
              "IMU and the stance leg; a recorded base pose keeps its odometry frame)",
    "gravity": [0.0, 0.0, -9.81],
    "eurobench_global_frame": "differs: EUROBENCH's global frame (ISB) has y up; these files are z up, as the "
                              "reference PI eb_hum_bench expects",
    "wrench_files": "cond_Y_run_Z_wrench_*.csv: as measured, in the force sensor's frame about the sensor; "
                    "eb_hum_bench/*/ftl.csv, ftr.csv: world axes about the sole centre",
    "sole_polygons": "robot_info.yaml: each foot's sole frame (x forward, y left, z up), sole plane z = 0",
}
UNITS = {
    "time": "s", "length": "m", "angle": "rad", "linear_velocity": "m/s", "angular_velocity": "rad/s",
    "joint_acceleration": "rad/s^2", "force": "N", "torque": "N m", "angular_momentum": "J s (kg m^2/s)",
    "mass": "kg", "pi_distances": "m", "pi_rates": "m/s", "pi_normalised_angular_momentum": "1/s",
}


def _parent_joint(model: pin.Model, frame_id: int) -> int:
    frame = model.frames[frame_id]
    return int(frame.parentJoint if hasattr(frame, "parentJoint") else frame.parent)


def sole_in_foot_joint(robot: RobotModel, foot: int) -> tuple[str, np.ndarray, np.ndarray]:
    """(foot joint name, sole corners (k, 3), sole centre (3,)) in the frame of the joint carrying sole `foot`."""
    model = robot.model
    frame_id = robot.sole_frames[foot]
    placement = model.frames[frame_id].placement
    corners = np.array([placement.act(np.array([x, y, 0.0])) for x, y in robot.polygons[foot]])
    return model.names[_parent_joint(model, frame_id)], corners, np.asarray(placement.translation, dtype=float)


def _rounded(values: np.ndarray) -> list[object]:
    rounded: list[object] = np.round(np.asarray(values, dtype=float), 9).tolist()
    return rounded


def reference_robot_yaml(name: str, robot: RobotModel, leg_length: float, mass: float, model_file: str,
                         torso_joint: str | None = None) -> dict[str, object]:
    """The eb_hum_bench `robot.yaml` document of a robot (`model_file` beside it, Lua or URDF)."""
    foot_l, corners_l, centre_l = sole_in_foot_joint(robot, 0)
    foot_r, corners_r, _ = sole_in_foot_joint(robot, 1)
    joints = [n for n in robot.model.names[1:] if n != "root_joint"]
    return {
        "robotname": name,
        "robotmodel": model_file,
        "modelformat": "lua" if model_file.endswith(".lua") else "urdf",
        "base_link": list(BASE_COLUMNS),
        "leg_length": float(leg_length),
        "mass": float(mass),
        "gravity": _rounded(robot.model.gravity.linear),
        "foot_l": foot_l,
        "foot_r": foot_r,
        "torso_link": torso_joint or next((j for j in joints if j.startswith("torso")), joints[0]),
        "sole_shape_l": _rounded(corners_l),
        "sole_shape_r": _rounded(corners_r),
        "sole_pos": _rounded(centre_l),
    }


def robot_info_yaml(name: str, robot: RobotModel, leg_length: float, mass: float, model_file: str) -> dict[str, object]:
    """The EUROBENCH `robot_info.yaml` anthropometry (lengths in m, mass in kg, soles in their sole frames)."""
    info: dict[str, object] = {"robot_name": name, "robot_model": model_file, "leg_length": float(leg_length),
                  "body_mass": float(mass), "units": "lengths m, mass kg",
                  "frame": f"world {FRAME['axes']}; soles in their sole frames (see index.yaml)"}
    for side, poly in zip(("left", "right"), robot.polygons, strict=True):
        poly = np.asarray(poly, dtype=float)
        info[f"{side}_foot_sole_length"] = float(np.ptp(poly[:, 0]))
        info[f"{side}_foot_sole_width"] = float(np.ptp(poly[:, 1]))
        info[f"{side}_foot_sole_polygon"] = _rounded(poly)
    return info
