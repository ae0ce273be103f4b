"""Authors the simulated biped's URDF: one REEM-C-like design, scaled in size and mass for each robot.

`python -m sim.urdf_writer` rewrites `configs/robots/models/sim_biped.urdf` (leg 0.86 m, 77.5 kg) and
`sim_biped_small.urdf` (leg 0.55 m, 30 kg). Links carry the inertia of solid boxes, cylinders and spheres.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent.parent / "configs" / "robots" / "models"

# Reference design (scale 1): leg length 0.86 m = hip drop 0.16 + thigh 0.30 + shank 0.30 + ankle height 0.10.
REF_LEG_LENGTH = 0.86
REF_MASS = 77.5
HIP_Y = 0.075
HIP_YAW_Z = -0.085
HIP_ROLL_Z = -0.075
THIGH = 0.30
SHANK = 0.30
ANKLE_HEIGHT = 0.10
SOLE_X = (-0.09, 0.12)
SOLE_Y_LEFT = (-0.06, 0.08)


@dataclass(frozen=True)
class BipedDesign:
    """Size and mass scale of one robot, and the height of its ankle force/torque sensors above the sole."""

    name: str
    length_scale: float
    mass_scale: float
    wrench_sensor_height: float


REEMC_SIZED = BipedDesign("sim_biped", 1.0, 1.0, 0.04)
SMALL = BipedDesign("sim_biped_small", 0.55 / REF_LEG_LENGTH, 30.0 / REF_MASS, 0.03)


def _f(x: float) -> str:
    return f"{x:.9g}"


def _vec(v: tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in v)


class _Writer:
    """Accumulates links and joints of one design, applying its length and mass scales."""

    def __init__(self, design: BipedDesign) -> None:
        self.d = design
        self.lines: list[str] = []

    def s(self, x: float) -> float:
        """A length scaled to this design."""
        return x * self.d.length_scale

    def sv(self, v: tuple[float, float, float]) -> tuple[float, float, float]:
        """A position scaled to this design."""
        return (self.s(v[0]), self.s(v[1]), self.s(v[2]))

    def link(self, name: str, mass: float, shape: tuple, com: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        """A link with a solid shape: ("box", x, y, z), ("cyl", radius, length) along z, or ("sphere", r)."""
        m = mass * self.d.mass_scale
        dims = tuple(self.s(x) for x in shape[1:])
        if shape[0] == "box":
            x, y, z = dims
            ixx, iyy, izz = m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12
            geom = f'<box size="{_vec(dims)}"/>'
        elif shape[0] == "cyl":
            r, length = dims
            ixx = iyy = m * (3 * r * r + length * length) / 12
            izz = m * r * r / 2
            geom = f'<cylinder radius="{_f(r)}" length="{_f(length)}"/>'
        else:
            (r,) = dims
            ixx = iyy = izz = 2 * m * r * r / 5
            geom = f'<sphere radius="{_f(r)}"/>'
        c = _vec(self.sv(com))
        self.lines += [
            f'  <link name="{name}">',
            "    <inertial>",
            f'      <origin xyz="{c}" rpy="0 0 0"/>',
            f'      <mass value="{_f(m)}"/>',
            f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>',
            "    </inertial>",
            f'    <visual><origin xyz="{c}" rpy="0 0 0"/><geometry>{geom}</geometry></visual>',
            "  </link>",
        ]

    def frame_link(self, name: str) -> None:
        """A massless link that only names a frame (soles, sensors)."""
        self.lines.append(f'  <link name="{name}"/>')

    def joint(self, name: str, kind: str, parent: str, child: str, xyz: tuple[float, float, float],
              axis: tuple[float, float, float] | None = None, limit: tuple[float, float] = (-2.0, 2.0),
              scaled: bool = True) -> None:
        """A joint; revolute ones get an axis and limits, `xyz` is scaled unless `scaled` is False."""
        origin = self.sv(xyz) if scaled else xyz
        self.lines += [
            f'  <joint name="{name}" type="{kind}">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>',
            f'    <origin xyz="{_vec(origin)}" rpy="0 0 0"/>',
        ]
        if axis is not None:
            effort = 200.0 * self.d.mass_scale * self.d.length_scale
            self.lines += [
                f'    <axis xyz="{_vec(axis)}"/>',
                f'    <limit lower="{_f(limit[0])}" upper="{_f(limit[1])}" effort="{_f(effort)}" velocity="6"/>',
            ]
        self.lines.append("  </joint>")

    def leg(self, side: str, sign: float) -> None:
        """One 6-joint leg (hip yaw/roll/pitch, knee, ankle pitch/roll) with its sole and F/T frames."""
        p = f"leg_{side}"
        y_lo, y_hi = SOLE_Y_LEFT if sign > 0 else (-SOLE_Y_LEFT[1], -SOLE_Y_LEFT[0])
        foot_centre = ((SOLE_X[0] + SOLE_X[1]) / 2, (y_lo + y_hi) / 2, -ANKLE_HEIGHT + 0.025)
        foot_size = (SOLE_X[1] - SOLE_X[0], y_hi - y_lo, 0.05)
        self.joint(f"{p}_1_joint", "revolute", "base_link", f"{p}_1_link", (0.0, sign * HIP_Y, HIP_YAW_Z), (0, 0, 1),
                   (-0.8, 0.8))
        self.link(f"{p}_1_link", 1.5, ("cyl", 0.05, 0.06))
        self.joint(f"{p}_2_joint", "revolute", f"{p}_1_link", f"{p}_2_link", (0.0, 0.0, HIP_ROLL_Z), (1, 0, 0),
                   (-0.6, 0.6))
        self.link(f"{p}_2_link", 1.5, ("box", 0.10, 0.08, 0.08))
        self.joint(f"{p}_3_joint", "revolute", f"{p}_2_link", f"{p}_3_link", (0.0, 0.0, 0.0), (0, 1, 0), (-2.2, 1.0))
        self.link(f"{p}_3_link", 5.5, ("cyl", 0.06, THIGH), (0.0, 0.0, -THIGH / 2))
        self.joint(f"{p}_4_joint", "revolute", f"{p}_3_link", f"{p}_4_link", (0.0, 0.0, -THIGH), (0, 1, 0),
                   (0.0, 2.6))
        self.link(f"{p}_4_link", 4.0, ("cyl", 0.05, SHANK), (0.0, 0.0, -SHANK / 2))
        self.joint(f"{p}_5_joint", "revolute", f"{p}_4_link", f"{p}_5_link", (0.0, 0.0, -SHANK), (0, 1, 0),
                   (-1.3, 0.8))
        self.link(f"{p}_5_link", 0.75, ("box", 0.06, 0.06, 0.06))
        self.joint(f"{p}_6_joint", "revolute", f"{p}_5_link", f"{p}_6_link", (0.0, 0.0, 0.0), (1, 0, 0), (-0.6, 0.6))
        self.link(f"{p}_6_link", 1.0, ("box",) + foot_size, foot_centre)
        self.joint(f"{side}_sole_joint", "fixed", f"{p}_6_link", f"{side}_sole_link", (0.0, 0.0, -ANKLE_HEIGHT))
        self.frame_link(f"{side}_sole_link")
        sensor = (0.0, 0.0, self.s(-ANKLE_HEIGHT) + self.d.wrench_sensor_height)
        self.joint(f"{side}_ankle_ft_joint", "fixed", f"{p}_6_link", f"{side}_ankle_ft_link", sensor, scaled=False)
        self.frame_link(f"{side}_ankle_ft_link")

    def arm(self, side: str, sign: float) -> None:
        """One 3-joint arm (shoulder pitch/roll, elbow)."""
        p = f"arm_{side}"
        self.joint(f"{p}_1_joint", "revolute", "torso_2_link", f"{p}_1_link", (0.0, sign * 0.22, 0.40), (0, 1, 0),
                   (-3.0, 1.5))
        self.link(f"{p}_1_link", 0.5, ("sphere", 0.05))
        self.joint(f"{p}_2_joint", "revolute", f"{p}_1_link", f"{p}_2_link", (0.0, 0.0, 0.0), (1, 0, 0),
                   (-1.5, 1.5))
        self.link(f"{p}_2_link", 2.5, ("cyl", 0.045, 0.28), (0.0, 0.0, -0.14))
        self.joint(f"{p}_3_joint", "revolute", f"{p}_2_link", f"{p}_3_link", (0.0, 0.0, -0.28), (0, 1, 0),
                   (-2.4, 0.0))
        self.link(f"{p}_3_link", 2.5, ("cyl", 0.04, 0.26), (0.0, 0.0, -0.13))

    def build(self) -> str:
        """The whole URDF text."""
        d = self.d
        self.lines += [
            '<?xml version="1.0"?>',
            f"<!-- {d.name}: the i3sa simulated biped, written by sim/urdf_writer.py (do not edit by hand).",
            f"     Leg length {_f(self.s(REF_LEG_LENGTH))} m (sole to base_link, zero pose),"
            f" mass {_f(REF_MASS * d.mass_scale)} kg,"
            f" ankle F/T sensors {_f(d.wrench_sensor_height)} m above the soles. -->",
            f'<robot name="{d.name}">',
        ]
        self.link("base_link", 12.0, ("box", 0.20, 0.30, 0.15))
        self.leg("left", 1.0)
        self.leg("right", -1.0)
        self.joint("torso_1_joint", "revolute", "base_link", "torso_1_link", (0.0, 0.0, 0.075), (0, 0, 1), (-1.2, 1.2))
        self.link("torso_1_link", 2.0, ("cyl", 0.08, 0.05))
        self.joint("torso_2_joint", "revolute", "torso_1_link", "torso_2_link", (0.0, 0.0, 0.0), (0, 1, 0),
                   (-0.3, 0.8))
        self.link("torso_2_link", 20.0, ("box", 0.22, 0.34, 0.45), (0.0, 0.0, 0.25))
        self.joint("head_1_joint", "revolute", "torso_2_link", "head_1_link", (0.0, 0.0, 0.50), (0, 0, 1), (-1.2, 1.2))
        self.link("head_1_link", 1.0, ("cyl", 0.03, 0.05))
        self.joint("head_2_joint", "revolute", "head_1_link", "head_2_link", (0.0, 0.0, 0.0), (0, 1, 0), (-0.3, 0.8))
        self.link("head_2_link", 3.0, ("sphere", 0.10), (0.0, 0.0, 0.12))
        self.arm("left", 1.0)
        self.arm("right", -1.0)
        self.lines.append("</robot>")
        return "\n".join(self.lines) + "\n"


def urdf_text(design: BipedDesign) -> str:
    """The URDF of `design` as text."""
    return _Writer(design).build()


def main(argv: list[str] | None = None) -> int:
    """Write both shipped models (or the one directory given) and say where."""
    out = Path(argv[0]) if argv else MODELS_DIR
    out.mkdir(parents=True, exist_ok=True)
    for design in (REEMC_SIZED, SMALL):
        path = out / f"{design.name}.urdf"
        path.write_text(urdf_text(design))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
