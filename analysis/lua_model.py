"""RBDL Lua model (the `luamodel` table format of eb_hum_bench's `reemc.lua`) -> equivalent Pinocchio model.

The file is evaluated by a real Lua runtime (lupa), so any valid Lua (locals, arithmetic, helper functions)
works. Supported: `frames` with `name`, `parent` ("ROOT" for the root), `body` {mass, com, inertia about the
CoM}, `joint` as rows of spatial axes (wx, wy, wz, vx, vy, vz) or an empty table (fixed), and `joint_frame`
{r, E}. RBDL's E rotates parent coordinates into child coordinates, so Pinocchio's placement is SE3(Eᵀ, r).
A root joint of 6 rows TX, TY, TZ, RZ, RY, RX (RBDL's emulated floating base, eb_hum_bench's `base_link_tx..rx`)
or the string "JointTypeFloatingBase" becomes a Pinocchio free-flyer; other multi-row joints become a chain of
single-DoF joints with massless intermediate bodies, as in RBDL. Joint names are the body name with `_link`
replaced by `_joint` (the eb_hum_bench column convention); the free-flyer is `root_joint`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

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


def _to_python(value: Any) -> Any:
    """Lua tables -> lists (keys 1..n) or dicts, recursively."""
    if hasattr(value, "items") and not isinstance(value, dict):
        items = dict(value.items())
        keys = list(items)
        if keys and all(isinstance(k, int) for k in keys) and sorted(keys) == list(range(1, len(keys) + 1)):
            return [_to_python(items[k]) for k in range(1, len(keys) + 1)]
        return {k: _to_python(v) for k, v in items.items()}
    return value


LUA_MAX_MEMORY = 256 << 20
LUA_MAX_INSTRUCTIONS = 200_000_000
# A model file is data: it gets no files, processes, modules or debug access, and bounded memory and time.
LUA_SANDBOX = f"""
debug.sethook(function() error("the model ran more than {LUA_MAX_INSTRUCTIONS} Lua instructions") end, "",
              {LUA_MAX_INSTRUCTIONS})
os, io, package, require, dofile, loadfile, debug = nil, nil, nil, nil, nil, nil, nil
"""


def evaluate_lua_model(path: str | Path) -> dict:
    """Run the Lua file (sandboxed: no os/io/modules, bounded memory and instructions) and return its model table
    (the returned value, or the global `model`) as Python data."""
    import lupa

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise LuaModelError(f"{path}: cannot read the Lua model ({exc})") from exc
    lua = lupa.LuaRuntime(unpack_returned_tuples=True, max_memory=LUA_MAX_MEMORY)
    try:
        lua.execute(LUA_SANDBOX)
        result = lua.execute(text)
    except lupa.LuaError as exc:
        raise LuaModelError(f"{path}: Lua error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from exc
    if result is None:
        result = lua.globals().model
    data = _to_python(result)
    if not isinstance(data, dict) or "frames" not in data:
        raise LuaModelError(f"{path}: the model table has no 'frames' list")
    return data


def _vec(path: Path, name: str, key: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise LuaModelError(f"{path}: frame '{name}': '{key}' is not numeric ({value!r})") from exc
    if arr.shape != shape:
        raise LuaModelError(f"{path}: frame '{name}': '{key}' has shape {arr.shape}, expected {shape}")
    return arr


def parse_frames(path: str | Path, data: dict | None = None) -> list[LuaFrame]:
    """Validate the `frames` list of a Lua model (evaluated from `path` unless `data` is given)."""
    path = Path(path)
    data = evaluate_lua_model(path) if data is None else data
    frames = data["frames"]
    if isinstance(frames, dict) or not frames:
        raise LuaModelError(f"{path}: 'frames' must be a non-empty list")
    out: list[LuaFrame] = []
    known = {"ROOT"}
    for i, fr in enumerate(frames, start=1):
        if not isinstance(fr, dict) or "name" not in fr or "parent" not in fr:
            raise LuaModelError(f"{path}: frames[{i}] needs 'name' and 'parent'")
        name, parent = str(fr["name"]), str(fr["parent"])
        if parent not in known:
            raise LuaModelError(f"{path}: frame '{name}': parent '{parent}' is not defined before it")
        if name in known:
            raise LuaModelError(f"{path}: frame '{name}' is defined twice")
        known.add(name)
        body = fr.get("body") or {}
        mass = float(body.get("mass", 0.0))
        com = _vec(path, name, "body.com", body.get("com", [0.0, 0.0, 0.0]), (3,))
        inertia = _vec(path, name, "body.inertia", body.get("inertia", np.zeros((3, 3)).tolist()), (3, 3))
        joint = fr.get("joint", [])
        free_flyer = False
        if isinstance(joint, str):
            if joint != "JointTypeFloatingBase":
                raise LuaModelError(f"{path}: frame '{name}': joint type '{joint}' is not supported")
            rows, free_flyer = np.zeros((0, 6)), True
        else:
            joint = joint if isinstance(joint, list) else []
            rows = _vec(path, name, "joint", joint, (len(joint), 6)) if joint else np.zeros((0, 6))
            if rows.shape[0] == 6 and np.array_equal(rows, EMULATED_BASE_ROWS):
                free_flyer = True
        if free_flyer and parent != "ROOT":
            raise LuaModelError(f"{path}: frame '{name}': a floating base must have parent ROOT")
        jf = fr.get("joint_frame") or {}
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


def build_pinocchio_model(path: str | Path, frames: list[LuaFrame] | None = None, gravity=None) -> pin.Model:
    """Build the Pinocchio model equivalent to the Lua model at `path` (bodies, joints, body frames, gravity)."""
    path = Path(path)
    if frames is None:
        data = evaluate_lua_model(path)
        frames = parse_frames(path, data)
        gravity = data.get("gravity", gravity)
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
