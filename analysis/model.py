"""A robot's dynamics model for the analysis: Pinocchio free-flyer model + sole frames + sole polygons.

Loads URDF (Pinocchio's parser, free-flyer root) or an RBDL Lua model (`analysis.lua_model`), then adds one
sole frame per foot (`left_sole_link`, `right_sole_link`): origin at the sole centre, z along the sole normal
pointing into the foot (world-up when the foot is flat), x forward. A model with a frame of that name already
keeps it: the given sole reuses it when it is the same place, else is added as `left_sole_link_given`
(`RobotModel.sole_frames` says which). Downstream code only uses `RobotModel`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, SupportsFloat

import numpy as np
import pinocchio as pin

from analysis.lua_model import MAX_MODEL_BYTES, link_name, load_lua_model
from i3sa_errors import I3saError

if TYPE_CHECKING:
    from robot_config.loader import LoadedConfig
    from robot_config.schema import RobotConfig

SOLE_FRAME_NAMES = ("left_sole_link", "right_sole_link")
MAX_JOINTS = 1000


class ModelError(ValueError, I3saError):
    """A robot model or sole description that cannot be used; the message names the file/frame at fault."""


@dataclass(frozen=True)
class SoleSpec:
    """A sole to add to a model lacking one: its centre, corners and up/forward axes in the foot-link frame.

    REEM-C (eb_hum_bench robot.yaml): foot `leg_left_6_link`, point (0.12, 0, 0), up (-1, 0, 0) (the link x axis
    points down through the sole), forward (0, 0, 1).
    """

    foot_frame: str
    point: tuple[float, float, float]
    corners: tuple[tuple[float, float, float], ...]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    forward: tuple[float, float, float] = (1.0, 0.0, 0.0)

    def rotation(self) -> np.ndarray:
        """Rotation of the sole frame in the foot frame (columns: forward, left, up)."""
        z = np.asarray(self.up, dtype=float)
        x = np.asarray(self.forward, dtype=float)
        if np.linalg.norm(z) == 0 or np.linalg.norm(x) == 0:
            raise ModelError(f"sole of '{self.foot_frame}': up/forward axes must be non-zero")
        z = z / np.linalg.norm(z)
        x = x - (x @ z) * z
        if np.linalg.norm(x) < 1e-9:
            raise ModelError(f"sole of '{self.foot_frame}': forward axis is parallel to the up axis")
        x = x / np.linalg.norm(x)
        return np.column_stack([x, np.cross(z, x), z])


@dataclass(frozen=True)
class SoleFrame:
    """A sole frame the model already has (URDF convention: x forward, z up) and its polygon (k, 2) in that frame."""

    frame: str
    polygon: tuple[tuple[float, float], ...]


@dataclass(frozen=True, eq=False)
class RobotModel:
    """The analysis view of a robot: Pinocchio model with a free-flyer root, named frames and sole polygons.

    `joint_names` lists the actuated joints in q order (after the 7 free-flyer coordinates). Polygons are (k, 2)
    counter-clockwise corner coordinates in the sole frames' xy plane.
    """

    model: pin.Model
    joint_names: tuple[str, ...]
    left_foot: int
    right_foot: int
    left_sole: int
    right_sole: int
    mass: float
    left_polygon: np.ndarray
    right_polygon: np.ndarray
    source: str = ""

    def create_data(self) -> pin.Data:
        """A fresh Pinocchio data object (one per thread / worker)."""
        return self.model.createData()

    @property
    def sole_frames(self) -> tuple[int, int]:
        """(left, right) sole frame ids."""
        return self.left_sole, self.right_sole

    @property
    def polygons(self) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) sole polygons, (k, 2) counter-clockwise in their sole frames."""
        return self.left_polygon, self.right_polygon


def load_pinocchio_model(path: str | Path) -> pin.Model:
    """Load `path` (.urdf or .lua) as a Pinocchio model with a free-flyer root; a model that is not a physical
    body of bounded size is refused (`check_physical`)."""
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"{path}: model file not found")
    size = path.stat().st_size
    if size > MAX_MODEL_BYTES:
        raise ModelError(f"{path}: expected a model file of at most {MAX_MODEL_BYTES >> 20} MiB, got {size} bytes")
    suffix = path.suffix.lower()
    if suffix == ".urdf":
        _check_urdf_masses(path)
        try:
            model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        except (RuntimeError, ValueError) as exc:
            raise ModelError(f"{path}: cannot parse URDF ({exc})") from exc
    elif suffix == ".lua":
        model = load_lua_model(path)
        if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
            raise ModelError(f"{path}: the Lua model has no floating base (6-row emulated base or JointTypeFloatingBase)")
    else:
        raise ModelError(f"{path}: unknown model format '{suffix}' (expected .urdf or .lua)")
    check_physical(model, path)
    return model


def check_physical(model: pin.Model, path: str | Path) -> None:
    """Refuse a model with more than `MAX_JOINTS` joints, a non-finite placement or inertia, a negative mass, or
    no mass at all (every number downstream would be NaN or meaningless)."""
    if model.njoints > MAX_JOINTS:
        raise ModelError(f"{path}: expected at most {MAX_JOINTS} joints, got {model.njoints}")
    for j in range(model.njoints):
        placement, inertia = model.jointPlacements[j], model.inertias[j]
        if not (np.isfinite(placement.homogeneous).all() and np.isfinite(inertia.toDynamicParameters()).all()):
            raise ModelError(f"{path}: joint '{model.names[j]}' has a non-finite placement or inertia")
        if inertia.mass < 0:
            raise ModelError(f"{path}: joint '{model.names[j]}' carries a negative mass ({inertia.mass} kg)")
    for frame in model.frames:
        if not np.isfinite(frame.placement.homogeneous).all():
            raise ModelError(f"{path}: frame '{frame.name}' has a non-finite placement")
    if not sum(inertia.mass for inertia in model.inertias) > 0:
        raise ModelError(f"{path}: the model has no mass")


def _check_urdf_masses(path: Path) -> None:
    """Every `<mass value>` of a URDF a finite number >= 0 (Pinocchio merges fixed links, hiding one), and every
    number of an `<inertia>` or `<origin>` finite: urdfdom only prints a warning for `nan` or `inf` there and
    goes on with a zero, so the model would load with a silently wrong body."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{path}: cannot parse URDF ({exc})") from exc
    for link in root.iter("link"):
        for mass in link.iter("mass"):
            text = mass.get("value", "")
            value = _number(text)
            if not np.isfinite(value) or value < 0:
                raise ModelError(f"{path}: link '{link.get('name')}': expected a mass of kg >= 0, got {text[:40]!r}")
    for element in root:
        for tag, keys in (("inertia", ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")), ("origin", ("xyz", "rpy"))):
            for node in element.iter(tag):
                for key in keys:
                    numbers = node.get(key)
                    if numbers is not None and not all(np.isfinite(_number(x)) for x in numbers.split()):
                        raise ModelError(f"{path}: {element.tag} '{element.get('name')}': <{tag} {key}> must be "
                                         f"finite numbers, got {numbers[:40]!r}")


def _number(text: str) -> float:
    """`text` as a float; NaN when it is not a number."""
    try:
        return float(text)
    except ValueError:
        return float("nan")


def _polygon(spec: SoleSpec, rot: np.ndarray) -> np.ndarray:
    """Sole corners in the sole frame's xy plane, counter-clockwise; checks they lie on the sole plane."""
    corners = np.asarray(spec.corners, dtype=float)
    if corners.ndim != 2 or corners.shape[1] != 3 or corners.shape[0] < 3:
        raise ModelError(f"sole of '{spec.foot_frame}': need >= 3 corners of 3 coordinates, got {corners.shape}")
    local = (corners - np.asarray(spec.point, dtype=float)) @ rot
    if np.max(np.abs(local[:, 2])) > 1e-6:
        raise ModelError(f"sole of '{spec.foot_frame}': corners are not in the sole plane through the sole point")
    return _ccw(local[:, :2])


def _ccw(xy: np.ndarray) -> np.ndarray:
    centre = xy.mean(axis=0)
    return xy[np.argsort(np.arctan2(xy[:, 1] - centre[1], xy[:, 0] - centre[0]))]


def _existing_sole(model: pin.Model, spec: SoleFrame, path: Path) -> tuple[int, int, np.ndarray]:
    if not model.existFrame(spec.frame):
        raise ModelError(f"{path}: sole frame '{spec.frame}' not in the model")
    sole = model.getFrameId(spec.frame)
    poly = np.asarray(spec.polygon, dtype=float)
    if poly.ndim != 2 or poly.shape[1] != 2 or poly.shape[0] < 3:
        raise ModelError(f"{path}: polygon of '{spec.frame}' must be >= 3 (x, y) corners, got shape {poly.shape}")
    foot = int(model.frames[sole].parentFrame)
    while foot > 0 and model.frames[foot].type != pin.FrameType.BODY:
        foot = int(model.frames[foot].parentFrame)
    return foot, sole, _ccw(poly)


def _add_sole_frame(model: pin.Model, name: str, spec: SoleSpec | SoleFrame, path: Path) -> tuple[int, int, np.ndarray]:
    if isinstance(spec, SoleFrame):
        return _existing_sole(model, spec, path)
    if not model.existFrame(spec.foot_frame):
        raise ModelError(f"{path}: foot frame '{spec.foot_frame}' not in the model")
    foot = model.getFrameId(spec.foot_frame)
    rot = spec.rotation()
    foot_frame = model.frames[foot]
    placement = foot_frame.placement * pin.SE3(rot, np.asarray(spec.point, dtype=float))
    if model.existFrame(name):
        same = _same_frame(model, model.getFrameId(name), foot_frame.parentJoint, placement)
        if same is not None:
            return foot, same, _polygon(spec, rot)
        name = _free_name(model, f"{name}_given")  # the model's own sole differs from the one given: keep both
    sole = model.addFrame(pin.Frame(name, foot_frame.parentJoint, foot, placement, pin.FrameType.OP_FRAME))
    return foot, sole, _polygon(spec, rot)


def _free_name(model: pin.Model, name: str) -> str:
    """`name`, or `name_2`, `name_3`, ... : the first that is not a frame of `model` yet."""
    candidate, k = name, 1
    while model.existFrame(candidate):
        k += 1
        candidate = f"{name}_{k}"
    return candidate


SAME_PLACEMENT = 1e-6
"""m (and rad, roughly): a sole given to 9 significant digits (an export's robot.yaml) is the model's own frame."""


def _same_frame(model: pin.Model, frame: int, joint: int, placement: pin.SE3) -> int | None:
    """`frame` when it sits on `joint` at `placement` (within `SAME_PLACEMENT`), else None."""
    existing = model.frames[frame]
    if existing.parentJoint != joint:
        return None
    gap = existing.placement.actInv(placement)
    return frame if np.abs(pin.log6(gap).vector).max() <= SAME_PLACEMENT else None


def load_robot_model(path: str | Path, left: SoleSpec | SoleFrame, right: SoleSpec | SoleFrame) -> RobotModel:
    """Load a URDF or RBDL Lua model; use its sole frames (`SoleFrame`) or add them (`SoleSpec`); see `RobotModel`."""
    path = Path(path)
    model = load_pinocchio_model(path)
    if isinstance(left, SoleFrame) != isinstance(right, SoleFrame):
        raise ModelError(f"{path}: give both soles as existing frames or both as sole specs")
    lf, ls, lpoly = _add_sole_frame(model, SOLE_FRAME_NAMES[0], left, path)
    rf, rs, rpoly = _add_sole_frame(model, SOLE_FRAME_NAMES[1], right, path)
    names = tuple(model.names[j] for j in range(2, model.njoints))
    if any(model.joints[j].nq != 1 for j in range(2, model.njoints)):
        raise ModelError(f"{path}: only single-DoF joints are supported below the free-flyer")
    mass = float(sum(model.inertias[j].mass for j in range(model.njoints)))
    return RobotModel(model, names, lf, rf, ls, rs, mass, lpoly, rpoly, str(path))


def sole_axes(point: tuple[float, ...], corners: tuple[tuple[float, ...], ...]) -> tuple[tuple[float, float, float],
                                                                                        tuple[float, float, float]]:
    """(up, forward) of a sole given in its foot link's frame: up along the link axis the corners do not spread
    on, pointing from the sole towards the link's origin (the ankle is above the sole); forward along the axis
    they spread most on (a sole is longer than wide), positive. REEM-C (`leg_*_6_link`: x down through the sole,
    z forward) gives up (-1, 0, 0), forward (0, 0, 1); a z-up foot link gives (0, 0, 1), (1, 0, 0)."""
    spread = np.ptp(np.asarray(corners, dtype=float), axis=0)
    normal = int(np.argmin(spread))
    if spread[normal] > 1e-6 or len(corners) < 3:
        raise ModelError("sole corners must lie in a plane of the foot link's axes (one coordinate the same for "
                         f"all), got spreads {np.round(spread, 4).tolist()} m")
    up = np.zeros(3)
    up[normal] = -1.0 if point[normal] > 0 else 1.0
    forward = np.zeros(3)
    forward[int(np.argmax(np.where(np.arange(3) == normal, -1.0, spread)))] = 1.0
    return (float(up[0]), float(up[1]), float(up[2])), (float(forward[0]), float(forward[1]), float(forward[2]))


def eb_hum_bench_soles(robot_yaml: str | Path) -> tuple[SoleSpec, SoleSpec]:
    """The sole specs of an eb_hum_bench `robot.yaml` (`foot_l/r`, `sole_pos`, `sole_shape_l/r`), their axes as
    `sole_axes` reads them from the corners (the reference has no sole frames, only these points)."""
    import yaml

    path = Path(robot_yaml)
    try:
        conf = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ModelError(f"{path}: cannot read ({exc})") from exc
    specs = []
    for side in ("l", "r"):
        for key in (f"foot_{side}", f"sole_shape_{side}", "sole_pos"):
            if key not in conf:
                raise ModelError(f"{path}: missing key '{key}'")
        foot = link_name(str(conf[f"foot_{side}"]))
        corners = tuple(_xyz(c, f"{path}: a corner of 'sole_shape_{side}'") for c in conf[f"sole_shape_{side}"])
        point = _xyz(conf["sole_pos"], f"{path}: 'sole_pos'")
        try:
            up, forward = sole_axes(point, corners)
        except ModelError as exc:
            raise ModelError(f"{path}: sole_shape_{side}: {exc}") from None
        specs.append(SoleSpec(foot, point, corners, up=up, forward=forward))
    return specs[0], specs[1]


def _xyz(values: Iterable[SupportsFloat], what: str) -> tuple[float, float, float]:
    """Three numbers (a point in a foot frame) as floats; anything else is a `ModelError` naming `what`."""
    xyz = tuple(float(v) for v in values)
    if len(xyz) != 3:
        raise ModelError(f"{what}: expected 3 numbers (x, y, z), got {len(xyz)}")
    return xyz[0], xyz[1], xyz[2]


def robot_model_from_config(
    loaded: LoadedConfig, model_path: str | Path | None = None, soles: tuple[SoleSpec, SoleSpec] | None = None
) -> RobotModel:
    """`RobotModel` of a `robot_config.LoadedConfig`: its model file (or `model_path`), sole frames and polygons.

    If the model lacks the configured sole frames (e.g. an RBDL Lua model), `soles` must say where to add them.
    """
    config = loaded.config
    path = Path(model_path) if model_path is not None else Path(loaded.model_path)
    names = (config.model.left_sole_frame, config.model.right_sole_frame)
    if soles is not None:
        return load_robot_model(path, *soles)
    model = load_pinocchio_model(path)
    missing = [n for n in names if not model.existFrame(n)]
    if missing and config.model.sole_mount is not None:
        return load_robot_model(path, *mounted_soles(config))
    if missing:
        raise ModelError(
            f"{path}: no sole frame '{missing[0]}' in the model; add `model.sole_mount` to the robot config "
            "(foot links, sole point, up/forward axes) or pass SoleSpecs (e.g. eb_hum_bench_soles())"
        )
    polys = (config.sole.left, config.sole.right)
    return load_robot_model(path, *(SoleFrame(n, tuple(p)) for n, p in zip(names, polys, strict=True)))


def mounted_soles(config: RobotConfig) -> tuple[SoleSpec, SoleSpec]:
    """Sole specs from a robot config's `model.sole_mount` and its sole polygons (sole-frame xy corners)."""
    mount = config.model.sole_mount
    if mount is None:
        raise ModelError(f"robot config '{config.name}' has no `model.sole_mount` to place the soles with")
    specs = []
    for foot, polygon in ((mount.left_foot, config.sole.left), (mount.right_foot, config.sole.right)):
        probe = SoleSpec(foot, mount.point, (), up=mount.up, forward=mount.forward)
        rot, origin = probe.rotation(), np.asarray(mount.point, dtype=float)
        corners = tuple(_xyz(origin + rot @ np.array([x, y, 0.0]), "sole mount") for x, y in polygon)
        specs.append(SoleSpec(foot, mount.point, corners, up=mount.up, forward=mount.forward))
    return specs[0], specs[1]
