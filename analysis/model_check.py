"""A robot config checked against its model: the file parses, the frames exist, the leg length agrees.

`i3sa robots check` and `i3sa run` call `check_model` so that a malformed URDF, a file that is no model, a
missing base, sole, foot or IMU frame, or a leg length more than `LEG_LENGTH_TOLERANCE` (5 %) away from the
model's (sole to base link in the null pose, the config's definition of `leg_length`) is refused before any
robot walks or any analysis runs. Problems name the config's file, line and key, like the schema's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from analysis.lua_model import LuaModelError
from analysis.model import ModelError, RobotModel, load_pinocchio_model
from robot_config.loader import ConfigError, ConfigProblem, LoadedConfig

LEG_LENGTH_TOLERANCE = 0.05


@dataclass(frozen=True)
class ModelFacts:
    """What the check learnt about a config's model."""

    path: Path
    leg_length: float
    joints: int


def model_leg_length(robot: RobotModel, base_frame: str) -> float:
    """Height of `base_frame` above the mean of the two sole frames in the model's null pose, m."""
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    base = data.oMf[model.getFrameId(base_frame)].translation
    soles = np.mean([data.oMf[f].translation for f in robot.sole_frames], axis=0)
    return float(base[2] - soles[2])


def leg_length_problem(leg_length: float, robot: RobotModel, base_frame: str) -> str | None:
    """Why the config's `leg_length` does not fit the model's (more than `LEG_LENGTH_TOLERANCE` off), else None."""
    if not robot.model.existFrame(base_frame):
        return None
    measured = model_leg_length(robot, base_frame)
    if math.isfinite(measured) and measured > 0 and abs(leg_length - measured) <= LEG_LENGTH_TOLERANCE * measured:
        return None
    return (f"the config's leg_length {leg_length} m is not the model's {measured:.4f} m (sole to {base_frame} in "
            f"the null pose, tolerance {LEG_LENGTH_TOLERANCE:.0%}): another robot's model?")


def check_model(loaded: LoadedConfig, model_path: str | Path | None = None) -> ModelFacts:
    """Parse the config's model (or `model_path`) and check its frames and leg length; raises `ConfigError`."""
    from analysis.pipeline import load_model

    config = loaded.config
    path = Path(model_path) if model_path is not None else loaded.model_path

    def fail(key: tuple[str, ...], message: str) -> ConfigError:
        return ConfigError(loaded.path, [ConfigProblem(".".join(key), loaded.lines.get(key), message)])

    try:
        model = load_pinocchio_model(path)
    except (ModelError, LuaModelError, RuntimeError, ValueError) as exc:
        raise fail(("model", "file"), f"expected a URDF or RBDL Lua model, got: {exc}") from None
    missing = _missing_frames(loaded, model, path)
    if missing:
        key, frame = missing[0]
        raise fail(key, f"expected a frame of the model {path.name}, got {frame!r} (not in the model)")
    try:
        robot = load_model(loaded, path)
    except (ModelError, LuaModelError, RuntimeError, ValueError) as exc:
        raise fail(("model",), f"expected a model with usable sole frames: {exc}") from None
    measured = model_leg_length(robot, config.model.base_frame)
    if not math.isfinite(measured) or measured <= 0 or abs(config.leg_length - measured) > LEG_LENGTH_TOLERANCE * measured:
        raise fail(("leg_length",), f"expected the model's leg length {measured:.4f} m within "
                                    f"{LEG_LENGTH_TOLERANCE:.0%} (sole to {config.model.base_frame} in the null pose), "
                                    f"got {config.leg_length} m")
    return ModelFacts(path, measured, len(robot.joint_names))


def _missing_frames(loaded: LoadedConfig, model: pin.Model, path: Path) -> list[tuple[tuple[str, ...], str]]:
    """(config key, frame) of every frame the config names that the model lacks, in the order they matter.

    Missing sole frames are fine when `model.sole_mount` places them on foot links (which must exist) or when an
    eb_hum_bench `robot.yaml` beside the model does (as `analysis.pipeline.load_model` reads it)."""
    spec = loaded.config.model
    wanted: list[tuple[tuple[str, ...], str]] = [(("model", "base_frame"), spec.base_frame)]
    soles = [(("model", "left_sole_frame"), spec.left_sole_frame), (("model", "right_sole_frame"), spec.right_sole_frame)]
    if spec.sole_mount is not None and any(not model.existFrame(frame) for _, frame in soles):
        wanted += [(("model", "sole_mount", "left_foot"), spec.sole_mount.left_foot),
                   (("model", "sole_mount", "right_foot"), spec.sole_mount.right_foot)]
    elif spec.sole_mount is None and not (path.parent / "robot.yaml").is_file():
        wanted += soles
    imu = loaded.config.topics.imu
    if imu.frame != spec.base_frame:
        wanted.append((("topics", "imu", "frame"), imu.frame))
    return [(key, frame) for key, frame in wanted if not model.existFrame(frame)]
