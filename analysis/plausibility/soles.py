"""Where the soles are by the joint angles: both sole centres in the world over a trial, from the model's
forward kinematics (`analysis.preprocess.sole_offsets`) and the completed base pose."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from analysis.model import RobotModel
from analysis.preprocess import sole_offsets
from analysis.trial_data import TrialData


@dataclass(frozen=True)
class SoleTrack:
    """Sole centres over a trial: `left`/`right` (n, 3) in the world, and `relative` (n, 3) the left sole from the
    right one in world axes, which depends on the joint angles and the base orientation only (not on the base
    position a bag's analysis reconstructs from the contacts)."""

    t: np.ndarray
    left: np.ndarray
    right: np.ndarray
    relative: np.ndarray


def sole_track(model: RobotModel, full: TrialData) -> SoleTrack:
    """The `SoleTrack` of a preprocessed trial (finite base pose)."""
    offsets = sole_offsets(model, full.q)
    rotation = Rotation.from_quat(full.q[:, 3:7])
    left, right = rotation.apply(offsets[0]), rotation.apply(offsets[1])
    base = full.q[:, :3]
    return SoleTrack(full.t, base + left, base + right, left - right)


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs (stop exclusive) of the True runs of a boolean mask."""
    padded = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    change = np.flatnonzero(padded[1:] != padded[:-1])
    return [(int(a), int(b)) for a, b in zip(change[::2], change[1::2], strict=True)]
