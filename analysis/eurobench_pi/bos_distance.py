"""The files of a point's signed distance to the base of support: the layout shared by CoP, CP, FPE and ZMP.

`<pi>_<figure>_bos_dist_<phase>` for figure in `integrate`, `min_max`, `average` (and `percentage` for CP and FPE),
phase in the four step phases, and `all` over every kept sample (not for CP, as in the reference): `all` holds
the whole-run Simpson integral (one number, still typed 'vector'), [min, max], [mean, SD], [% ≥ 0, % < 0].

The distance is the reference's (`environment.Robot.distance_to_support_polygon`), positive inside, which is not
the distance in the ground plane: it means to express the point and the sole corners in world axes around the
stance foot (the left foot in double support), but `CalcBodyWorldOrientation` returns the world-to-link rotation
E = Rᵀ, so it takes the xy part of E·(link coordinates) — E² applied to the point's world offset from the foot
link, E to the foot's own corners, and E² to the other foot's corners (their world z set to 0). For a foot flat
on the floor and facing world x that is the sole plane seen mirrored, the right distance; the foot's yaw, pitch
and roll skew it (run 14/1: up to 3.8 mm for the CoP, 3.2 mm for the ZMP, with feet within 3.7° of that pose).
This mode matches it; the shapely polygon is the corners' convex hull (`analysis.support`).
"""

from __future__ import annotations

import numpy as np

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.documents import PiDocument, vector
from analysis.eurobench_pi.run_inputs import RunInputs
from analysis.phases import Phase
from analysis.support import signed_distance


def _in_stance_axes(rotation: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """xy of E·v for (n, 3, 3) link-to-world rotations R (E = Rᵀ) and (n, k, 3) vectors v."""
    xy: np.ndarray = np.einsum("nji,nkj->nki", rotation, vectors)[..., :2]
    return xy


def distances(run: RunInputs, points: np.ndarray) -> np.ndarray:
    """(n,) the reference's signed distance of (n, 3) points to each kept sample's base of support."""
    s = run.samples
    phase = run.split.phase
    n = phase.size
    foot = np.where(phase == Phase.SS_R, 1, 0)
    rows = np.arange(n)
    rot, origin = s.foot_rotation[foot, rows], s.foot_origin[foot, rows]
    point_link = np.einsum("nji,nj->ni", rot, points - origin)
    point = _in_stance_axes(rot, point_link[:, None, :])
    corners = np.stack([run.corners[0], run.corners[1]])[foot]
    own = _in_stance_axes(rot, corners)
    out = np.empty(n)
    single = np.isin(phase, (Phase.SS_L, Phase.SS_R))
    out[single] = signed_distance(point[single], own[single])[:, 0]
    double = ~single
    if double.any():
        right = np.einsum("nij,kj->nki", s.foot_rotation[1, double], run.corners[1]) + s.foot_origin[1, double][:, None]
        right[..., 2] = 0.0
        right_link = np.einsum("nji,nkj->nki", rot[double], right - origin[double][:, None])
        polygon = np.concatenate([own[double], _in_stance_axes(rot[double], right_link)], axis=1)
        out[double] = signed_distance(point[double], polygon)[:, 0]
    return out


def documents(pi: str, d: np.ndarray, run: RunInputs, with_all: bool = True,
              with_percentage: bool = False) -> dict[str, PiDocument]:
    """Every file of one point's BoS distance `d` (n kept samples)."""
    out: dict[str, PiDocument] = {}

    def put(figure: str, phase: str, value: object) -> None:
        out[f"{pi}_{figure}_bos_dist_{phase}"] = vector(value)

    if with_all:
        put("integrate", "all", st.simpson(d))
        put("min_max", "all", [float(d.min()), float(d.max())])
        put("average", "all", st.whole(d))
        if with_percentage:
            share = st.positive_share(d)
            put("percentage", "all", [share, 100.0 - share])
    for phase, steps in run.split.steps.items():
        put("integrate", phase, st.step_integral(d, steps))
        put("min_max", phase, st.step_min_max(d, steps))
        put("average", phase, st.step_mean(d, steps))
        if with_percentage:
            put("percentage", phase, st.step_percentage(d, steps))
    return out
