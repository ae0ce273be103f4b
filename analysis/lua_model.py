"""RBDL Lua model (the `luamodel` table format of eb_hum_bench's `reemc.lua`) -> equivalent Pinocchio model.

The file is evaluated by a real Lua runtime (lupa) in a sandbox (`analysis.lua_sandbox`), so any valid Lua
(locals, arithmetic, helper functions) works, within bounds of time and size. Supported: `frames` with `name`,
`parent` ("ROOT" for the root), `body` {mass, com, inertia about the CoM}, `joint` as rows of spatial axes
(wx, wy, wz, vx, vy, vz) or an empty table (fixed), and `joint_frame` {r, E}. RBDL's E rotates parent coordinates into child coordinates, so Pinocchio's placement is SE3(Eᵀ, r).
A root joint of 6 rows TX, TY, TZ, RZ, RY, RX (RBDL's emulated floating base, eb_hum_bench's `base_link_tx..rx`)
or the string "JointTypeFloatingBase" becomes a Pinocchio free-flyer; other multi-row joints become a chain of
single-DoF joints with massless intermediate bodies, as in RBDL. Joint names are the body name with `_link`
replaced by `_joint` (the eb_hum_bench column convention); the free-flyer is `root_joint`. Every number must be
finite, every body physical (mass in [0, 1000] kg, inertia symmetric positive semi-definite).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from analysis.lua_sandbox import LuaSandboxError, evaluate
from i3sa_errors import I3saError

EMULATED_BASE_ROWS = np.array(
    [
        [0, 0, 0, 1, 0, 0],
        [0, 0, 0, 0, 1, 0],
        [0, 0, 0, 0, 0, 1],
        [0, 0, 1, 0, 0, 0],
        [0, 1, 0, 0, 0, 0],
        [1, 0, 0, 0, 0, 0],
    ],
    dtype=float,
)
FREE_FLYER_NAME = "root_joint"


class LuaModelError(ValueError, I3saError):
    """A Lua model file that cannot be turned into a Pinocchio model; the message names the file and the key."""


@dataclass(frozen=True)
class LuaFrame:
    """One entry of the Lua `frames` list, validated: body inertia at the CoM, joint rows, joint frame (E, r)."""

    name: str
    parent: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    rows: np.ndarray  # (k, 6) spatial axes (w, v); k = 0 for a fixed body
    free_flyer: bool
    E: np.ndarray
    r: np.ndarray


MAX_MODEL_BYTES = 8 << 20
MAX_FRAMES = 1000
MAX_DOFS = 600
MAX_BODY_MASS = 1000.0  # kg
NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.:/-]{0,127}")


def evaluate_lua_model(path: str | Path) -> dict[str, Any]:
    """Run the Lua file in `analysis.lua_sandbox` (a child process: no Python, files or modules; bounded
    instructions, memory, wall time and size) and return its model table (the returned value, or the global
    `model`) as Python data."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_MODEL_BYTES:
            raise LuaModelError(f"{path}: expected a Lua model of at most {MAX_MODEL_BYTES >> 20} MiB, got {size} bytes")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise LuaModelError(f"{path}: cannot read the Lua model ({exc})") from exc
    try:
        data = evaluate(text, f"@{path.name}")
    except LuaSandboxError as exc:
        raise LuaModelError(f"{path}: {exc}") from None
    if not isinstance(data, dict) or "frames" not in data:
        raise LuaModelError(f"{path}: the model table has no 'frames' list")
    return data


def _vec(path: Path, name: str, key: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise LuaModelError(f"{path}: frame '{name}': '{key}' is not numeric ({str(value)[:80]!r})") from exc
    if arr.shape != shape:
        raise LuaModelError(f"{path}: frame '{name}': '{key}' has shape {arr.shape}, expected {shape}")
    if not np.isfinite(arr).all():
        raise LuaModelError(f"{path}: frame '{name}': '{key}' is not finite ({arr.tolist()})")
    return arr


def _table(path: Path, name: str, key: str, value: Any) -> dict[str, Any]:
    """A sub-table of a frame (`body`, `joint_frame`): absent or empty is {}, anything but a table is refused."""
    if value is None or value == [] or value == {}:
        return {}
    if not isinstance(value, dict):
        raise LuaModelError(f"{path}: frame '{name}': '{key}' is not a table of named fields ({str(value)[:80]!r})")
    return value


def _name(path: Path, where: str, value: Any) -> str:
    if not isinstance(value, str) or not (value == "ROOT" or NAME.fullmatch(value)):
        raise LuaModelError(f"{path}: {where}: expected a name of letters, digits and _ . : / - (at most 128), "
                            f"got {str(value)[:80]!r}")
    return value


def _mass(path: Path, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not 0 <= value <= MAX_BODY_MASS:
        raise LuaModelError(f"{path}: frame '{name}': 'body.mass' must be a number of kg in [0, {MAX_BODY_MASS:g}], "
                            f"got {str(value)[:80]!r}")
    return float(value)


def _inertia(path: Path, name: str, value: Any) -> np.ndarray:
    """A body's inertia about its CoM: symmetric and positive semi-definite (a physical body)."""
    inertia = _vec(path, name, "body.inertia", value, (3, 3))
    scale = max(float(np.abs(inertia).max()), 1e-12)
    if not np.allclose(inertia, inertia.T, atol=1e-9 * scale) or np.linalg.eigvalsh(inertia).min() < -1e-9 * scale:
        raise LuaModelError(f"{path}: frame '{name}': 'body.inertia' is not symmetric positive semi-definite "
                            f"({inertia.tolist()})")
    return inertia


def _joint_rows(path: Path, name: str, joint: Any) -> tuple[np.ndarray, bool]:
    """(rows (k, 6), free flyer) of a frame's `joint`."""
    if isinstance(joint, str):
        if joint != "JointTypeFloatingBase":
            raise LuaModelError(f"{path}: frame '{name}': joint type {joint[:80]!r} is not supported")
        return np.zeros((0, 6)), True
    if joint is None or joint == {} or joint == []:
        return np.zeros((0, 6)), False
    if not isinstance(joint, list):
        raise LuaModelError(f"{path}: frame '{name}': 'joint' must be a list of rows or a joint type, "
                            f"got {str(joint)[:80]!r}")
    rows = _vec(path, name, "joint", joint, (len(joint), 6))
    return rows, rows.shape[0] == 6 and np.array_equal(rows, EMULATED_BASE_ROWS)


def model_gravity(path: str | Path, data: dict[str, Any]) -> np.ndarray | None:
    """The model's `gravity` (3 finite numbers, m/s²), None when it has none."""
    value = data.get("gravity")
    return None if value is None else _vec(Path(path), "model", "gravity", value, (3,))


def parse_frames(path: str | Path, data: dict[str, Any] | None = None) -> list[LuaFrame]:
    """Validate the `frames` list of a Lua model (evaluated from `path` unless `data` is given): names, parents
    in order, finite numbers, physical bodies, rotations, and at most `MAX_FRAMES` frames and `MAX_DOFS` joints."""
    path = Path(path)
    data = evaluate_lua_model(path) if data is None else data
    frames = data["frames"]
    if not isinstance(frames, list) or not frames:
        raise LuaModelError(f"{path}: 'frames' must be a non-empty list")
    if len(frames) > MAX_FRAMES:
        raise LuaModelError(f"{path}: expected at most {MAX_FRAMES} frames, got {len(frames)}")
    out: list[LuaFrame] = []
    known = {"ROOT"}
    dofs = 0
    for i, fr in enumerate(frames, start=1):
        if not isinstance(fr, dict) or "name" not in fr or "parent" not in fr:
            raise LuaModelError(f"{path}: frames[{i}] needs 'name' and 'parent'")
        name = _name(path, f"frames[{i}].name", fr["name"])
        parent = _name(path, f"frame '{name}': parent", fr["parent"])
        if parent not in known:
            raise LuaModelError(f"{path}: frame '{name}': parent '{parent}' is not defined before it")
        if name in known:
            raise LuaModelError(f"{path}: frame '{name}' is defined twice")
        known.add(name)
        body = _table(path, name, "body", fr.get("body"))
        mass = _mass(path, name, body.get("mass", 0.0))
        com = _vec(path, name, "body.com", body.get("com", [0.0, 0.0, 0.0]), (3,))
        inertia = _inertia(path, name, body.get("inertia", np.zeros((3, 3)).tolist()))
        rows, free_flyer = _joint_rows(path, name, fr.get("joint"))
        dofs += 6 if free_flyer else rows.shape[0]
        if dofs > MAX_DOFS:
            raise LuaModelError(f"{path}: expected at most {MAX_DOFS} joint degrees of freedom, got more by frame "
                                f"'{name}'")
        if free_flyer and parent != "ROOT":
            raise LuaModelError(f"{path}: frame '{name}': a floating base must have parent ROOT")
        jf = _table(path, name, "joint_frame", fr.get("joint_frame"))
        E = _vec(path, name, "joint_frame.E", jf.get("E", np.eye(3).tolist()), (3, 3))
        r = _vec(path, name, "joint_frame.r", jf.get("r", [0.0, 0.0, 0.0]), (3,))
        if not np.allclose(E @ E.T, np.eye(3), atol=1e-5) or np.linalg.det(E) < 0:
            raise LuaModelError(f"{path}: frame '{name}': joint_frame.E is not a rotation matrix")
        u, _, vt = np.linalg.svd(E)
        out.append(LuaFrame(name, parent, mass, com, inertia, rows, free_flyer, u @ vt, r))
    return out


def joint_name(body_name: str) -> str:
    """eb_hum_bench naming: `leg_left_1_link` -> `leg_left_1_joint`."""
    return body_name[: -len("_link")] + "_joint" if body_name.endswith("_link") else body_name + "_joint"


def link_name(joint: str) -> str:
    """The body a eb_hum_bench joint name stands for: `leg_left_6_joint` -> `leg_left_6_link` (others unchanged)."""
    return joint[: -len("_joint")] + "_link" if joint.endswith("_joint") else joint


def _joint_model(path: Path, name: str, row: np.ndarray) -> pin.JointModel:
    w, v = row[:3], row[3:]
    if np.linalg.norm(w) > 0 and np.linalg.norm(v) == 0:
        axis, kinds = w / np.linalg.norm(w), (pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)
        unaligned = pin.JointModelRevoluteUnaligned
    elif np.linalg.norm(w) == 0 and np.linalg.norm(v) > 0:
        axis, kinds = v / np.linalg.norm(v), (pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ)
        unaligned = pin.JointModelPrismaticUnaligned
    else:
        raise LuaModelError(f"{path}: frame '{name}': joint row {row.tolist()} is neither revolute nor prismatic")
    for k in range(3):
        if np.allclose(axis, np.eye(3)[k]):
            return kinds[k]()
    return unaligned(axis)


def build_pinocchio_model(path: str | Path, frames: list[LuaFrame] | None = None,
                          gravity: ArrayLike | None = None) -> pin.Model:
    """Build the Pinocchio model equivalent to the Lua model at `path` (bodies, joints, body frames, gravity)."""
    path = Path(path)
    if frames is None:
        data = evaluate_lua_model(path)
        frames = parse_frames(path, data)
        found = model_gravity(path, data)
        gravity = gravity if found is None else found
    model = pin.Model()
    model.name = path.stem
    if gravity is not None:
        model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
    # body name -> (joint id, placement of the body frame in that joint's frame, frame id)
    bodies: dict[str, tuple[int, pin.SE3, int]] = {"ROOT": (0, pin.SE3.Identity(), 0)}
    for fr in frames:
        pj, p_m, p_fid = bodies[fr.parent]
        placement = p_m * pin.SE3(fr.E.T, fr.r)
        inertia = pin.Inertia(fr.mass, fr.com, fr.inertia)
        if fr.free_flyer:
            chain = [(FREE_FLYER_NAME, pin.JointModelFreeFlyer())]
        elif fr.rows.shape[0] == 0:
            model.appendBodyToJoint(pj, inertia, placement)
            fid = model.addBodyFrame(fr.name, pj, placement, p_fid)
            bodies[fr.name] = (pj, placement, fid)
            continue
        else:
            jname = joint_name(fr.name)
            n = fr.rows.shape[0]
            chain = [
                (jname if n == 1 else f"{jname}_{k}", _joint_model(path, fr.name, row)) for k, row in enumerate(fr.rows)
            ]
        jid, fid = pj, p_fid
        for k, (jname, jmodel) in enumerate(chain):
            jid = model.addJoint(jid, jmodel, placement if k == 0 else pin.SE3.Identity(), jname)
            fid = model.addJointFrame(jid, fid)
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        fid = model.addBodyFrame(fr.name, jid, pin.SE3.Identity(), fid)
        bodies[fr.name] = (jid, pin.SE3.Identity(), fid)
    return model


def load_lua_model(path: str | Path) -> pin.Model:
    """Evaluate, validate and convert the Lua model file at `path` to a Pinocchio model."""
    return build_pinocchio_model(path)
