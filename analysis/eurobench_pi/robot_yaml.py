"""The reference PI's `robot.yaml` (eb_hum_bench `tests/reemc_conf/robot.yaml`): what its PIs take from it.

Keys used: `base_link` (the six free-flyer columns, whose generalized forces are the residual forces), `gravity`
(the capture point's |g_z|), `foot_l`/`foot_r` and `torso_link` (joint names standing for their links),
`leg_length` and `mass` (read and checked; the reference exports nothing normalised by them). The soles
(`sole_pos`, `sole_shape_l/r`) are read by `analysis.model.eb_hum_bench_soles`. `robotname`, `robotmodel` and
`modelformat` are ignored, as by the reference (the model is the file given on the command line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from analysis.lua_model import link_name
from analysis.sources.errors import SourceError


@dataclass(frozen=True)
class ReferenceRobot:
    """The robot.yaml facts the reference PIs use; link names already mapped from the file's joint names."""

    path: Path
    base_columns: tuple[str, ...]
    gravity: tuple[float, float, float]
    left_foot: str
    right_foot: str
    torso: str
    leg_length: float
    mass: float


def _number(path: Path, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise SourceError(path, f"'{key}' must be a positive number, got {value!r}")
    return float(value)


def _name(path: Path, key: str, value: object) -> str:
    if not isinstance(value, str) or not value:
        raise SourceError(path, f"'{key}' must be a joint name, got {value!r}")
    return value


def read_robot_yaml(path: str | Path) -> ReferenceRobot:
    """Read and check an eb_hum_bench robot.yaml; every problem names the file and the key."""
    path = Path(path)
    try:
        conf = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise SourceError(path, f"cannot read the robot file ({exc})") from exc
    if not isinstance(conf, dict):
        raise SourceError(path, "expected a mapping of keys (base_link, gravity, foot_l, ...)")
    for key in ("base_link", "gravity", "foot_l", "foot_r", "torso_link", "leg_length", "mass"):
        if key not in conf:
            raise SourceError(path, f"missing key '{key}'")
    base = conf["base_link"]
    if not isinstance(base, list) or len(base) != 6 or not all(isinstance(c, str) for c in base):
        raise SourceError(path, f"'base_link' must list the six free-flyer columns, got {base!r}")
    gravity = conf["gravity"]
    if (not isinstance(gravity, list) or len(gravity) != 3
            or not all(isinstance(g, (int, float)) and math.isfinite(g) for g in gravity) or gravity[2] == 0):
        raise SourceError(path, f"'gravity' must be [x, y, z] with z != 0, got {gravity!r}")
    return ReferenceRobot(
        path=path,
        base_columns=tuple(base),
        gravity=(float(gravity[0]), float(gravity[1]), float(gravity[2])),
        left_foot=link_name(_name(path, "foot_l", conf["foot_l"])),
        right_foot=link_name(_name(path, "foot_r", conf["foot_r"])),
        torso=link_name(_name(path, "torso_link", conf["torso_link"])),
        leg_length=_number(path, "leg_length", conf["leg_length"]),
        mass=_number(path, "mass", conf["mass"]),
    )
