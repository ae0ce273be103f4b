"""Base of support (convex hull of the sole corners in contact) and signed distance to its edge (indicators.md §4).

Vectorised over samples without a per-sample hull: a directed edge (i, j) of the corner set lies on the hull
boundary iff every corner is on its left (or on it); the signed distance is the minimum distance to those edges,
positive when the point is left of all of them (inside, or on the edge), negative outside. Corners are projected
orthogonally on the ground plane (world xy), which equals the reference's stance-frame construction for flat feet.
"""

from __future__ import annotations

import numpy as np

_TOL = 1e-12


def signed_distance(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Signed distance (n, m) of points (n, m, 2) to the convex hull of vertices (n, k, 2), positive inside.

    NaN for samples whose points or vertices contain NaN.
    """
    points = np.asarray(points, dtype=float)
    vertices = np.asarray(vertices, dtype=float)
    n, k, _ = vertices.shape
    ii, jj = np.nonzero(~np.eye(k, dtype=bool))
    a, b = vertices[:, ii], vertices[:, jj]  # (n, e, 2) directed edges
    ab = b - a
    rel = vertices[:, None, :, :] - a[:, :, None, :]  # (n, e, k, 2)
    cross = ab[:, :, None, 0] * rel[..., 1] - ab[:, :, None, 1] * rel[..., 0]
    length2 = np.einsum("nei,nei->ne", ab, ab)
    scale = np.sqrt(length2)[:, :, None] * np.max(np.abs(vertices), axis=(1, 2))[:, None, None]
    on_hull = np.all(cross >= -1e-9 * np.maximum(scale, _TOL), axis=2) & (length2 > _TOL)  # (n, e)
    ap = points[:, None, :, :] - a[:, :, None, :]  # (n, e, m, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(np.einsum("nemi,nei->nem", ap, ab) / length2[:, :, None], 0.0, 1.0)
    foot = a[:, :, None, :] + t[..., None] * ab[:, :, None, :]
    dist = np.linalg.norm(points[:, None, :, :] - foot, axis=3)  # (n, e, m)
    dist = np.where(on_hull[:, :, None], dist, np.inf)
    side = ab[:, :, None, 0] * ap[..., 1] - ab[:, :, None, 1] * ap[..., 0]
    outside = np.any(on_hull[:, :, None] & (side < -_TOL * np.sqrt(length2)[:, :, None]), axis=1)
    d = dist.min(axis=1)
    d = np.where(outside, -d, d)
    bad = np.isnan(points).any(axis=2) | np.isnan(vertices).any(axis=(1, 2))[:, None] | ~np.isfinite(d)
    return np.where(bad, np.nan, d)


def signed_distance_hull(point: np.ndarray, vertices: np.ndarray) -> float:
    """Scalar reference implementation with `scipy.spatial.ConvexHull` (for tests and one-off use)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(np.asarray(vertices, dtype=float))
    ring = hull.points[hull.vertices]
    x = np.asarray(point, dtype=float)
    best = np.inf
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        t = np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(x - (a + t * (b - a)))))
    inside = np.all(hull.equations[:, :2] @ x + hull.equations[:, 2] <= 1e-12)
    return best if inside else -best
