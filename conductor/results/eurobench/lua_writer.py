"""An RBDL Lua model (eb_hum_bench's `luamodel` table format) written from a Pinocchio model.

The EUROBENCH reference PI loads only Lua models; a robot described by URDF gets this twin in its export. The
free-flyer becomes RBDL's emulated base (TX, TY, TZ, RZ, RY, RX rows), every revolute joint a body named like
the joint with `_joint` -> `_link` (the reference's naming, so `pos.csv` columns match), with its inertia at
the CoM and its `joint_frame` {r, E = Rᵀ}. Fixed links are already merged into their parent body by Pinocchio.
`analysis.lua_model` reads the file back into an equivalent model (tested).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from analysis.lua_model import EMULATED_BASE_ROWS
from analysis.model import RobotModel

if TYPE_CHECKING:
    import pinocchio as pin

AXIS_ROWS = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


def _num(x: float) -> str:
    return repr(float(x))


def _vec(v: ArrayLike) -> str:
    return "{" + ", ".join(_num(x) for x in np.ravel(v)) + "}"


def _mat(m: ArrayLike) -> str:
    return "{" + ", ".join(_vec(row) for row in np.asarray(m, dtype=float)) + "}"


def _axis(joint: pin.JointModel) -> tuple[float, float, float] | None:
    kind = joint.shortname()
    if kind in AXIS_ROWS:
        return AXIS_ROWS[kind]
    if kind == "JointModelRevoluteUnaligned":
        x, y, z = (float(c) for c in joint.extract().axis)
        return x, y, z
    return None


def body_name(joint_name: str) -> str | None:
    """`leg_left_1_joint` -> `leg_left_1_link`; None for a name the reference's naming cannot carry."""
    return joint_name[: -len("_joint")] + "_link" if joint_name.endswith("_joint") else None


def lua_model_text(robot: RobotModel, base_name: str = "base_link") -> str | None:
    """The Lua model text, or None when the model has joints the format (or the reference's naming) cannot hold."""
    model = robot.model
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
        return None
    names = {1: base_name}
    frames = []
    for i in range(1, model.njoints):
        inertia = model.inertias[i]
        body = (f"body = {{mass = {_num(inertia.mass)}, com = {_vec(inertia.lever)}, "
                f"inertia = {_mat(inertia.inertia)}}}")
        if i == 1:
            rows = ", ".join(_vec(r) for r in EMULATED_BASE_ROWS)
            frames.append(f'{{name = "{base_name}", parent = "ROOT",\n {body},\n joint = {{{rows}}}}}')
            continue
        axis = _axis(model.joints[i])
        name = body_name(model.names[i])
        if axis is None or name is None:
            return None
        names[i] = name
        placement = model.jointPlacements[i]
        frames.append(
            f'{{name = "{name}", parent = "{names[model.parents[i]]}",\n {body},\n'
            f" joint = {{{_vec((*axis, 0.0, 0.0, 0.0))}}},\n"
            f" joint_frame = {{r = {_vec(placement.translation)}, E = {_mat(placement.rotation.T)}}}}}"
        )
    gravity = _vec(model.gravity.linear)
    return (f"-- RBDL Lua model written by i3sa from {robot.source}\n"
            f"model = {{\ngravity = {gravity},\nframes = {{\n" + ",\n".join(frames) + "\n}\n}\nreturn model\n")
