"""Cheap per-sample stability figures for the live view: base tilt, foot CoP and its margin to the sole edge.

Live there is no kinematics, so the base of support is taken per foot: the margin is the signed distance
(positive inside) from the CoP of the more loaded foot to the edge of that foot's sole polygon, in its sole
frame. The offline analysis computes the real d_BP; this is only the operator's sparkline.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Point = tuple[float, float]


def tilt_deg(qx: float, qy: float, qz: float, qw: float) -> float:
    """Angle (degrees) between the body z axis of orientation quaternion (x, y, z, w) and the world vertical."""
    norm = qx * qx + qy * qy + qz * qz + qw * qw
    if norm <= 0:
        raise ValueError("a zero quaternion has no orientation")
    cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy) / norm
    return math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))


def foot_cop(force: Sequence[float], torque: Sequence[float], sole_offset: Sequence[float],
             min_fz: float = 10.0) -> Point | None:
    """CoP on the sole plane, in the sole frame, from a wrench measured at `sole_offset` (sensor above sole).

    None when the foot carries less than `min_fz` newtons (no contact).
    """
    fx, fy, fz = force
    tx, ty, _tz = torque
    ox, oy, d = sole_offset
    if fz < min_fz:
        return None
    return ox + (-ty - d * fx) / fz, oy + (tx - d * fy) / fz


def polygon_margin(point: Point, polygon: Sequence[Point]) -> float:
    """Signed distance from `point` to the edge of a convex polygon: positive inside, negative outside."""
    px, py = point
    n = len(polygon)
    area2 = sum(polygon[i][0] * polygon[(i + 1) % n][1] - polygon[(i + 1) % n][0] * polygon[i][1] for i in range(n))
    orientation = 1.0 if area2 > 0 else -1.0
    inside = True
    best = math.inf
    for i in range(n):
        (ax, ay), (bx, by) = polygon[i], polygon[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        length = math.hypot(ex, ey)
        cross = orientation * (ex * (py - ay) - ey * (px - ax)) / length
        if cross < 0:
            inside = False
        t = max(0.0, min(1.0, ((px - ax) * ex + (py - ay) * ey) / (length * length)))
        best = min(best, math.hypot(px - (ax + t * ex), py - (ay + t * ey)))
    return best if inside else -best


def support_margin(left: tuple[float, Point | None], right: tuple[float, Point | None],
                   left_sole: Sequence[Point], right_sole: Sequence[Point]) -> float | None:
    """Margin of the more loaded foot's CoP in its sole; `left`/`right` are (F_z, CoP or None)."""
    (fl, cl), (fr, cr) = left, right
    if cl is None and cr is None:
        return None
    if cr is None or (cl is not None and fl >= fr):
        return polygon_margin(cl, left_sole)
    return polygon_margin(cr, right_sole)
