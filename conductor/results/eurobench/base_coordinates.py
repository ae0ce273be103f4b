"""Pinocchio free-flyer -> RBDL's emulated base (tx, ty, tz, rz, ry, rx): the inverse of `analysis.base_coordinates`.

The reference PI's `pos/vel/acc/trq.csv` hold the base as three prismatic joints along world x, y, z followed by
revolutes about z, the new y and the new x (R = R_z R_y R_x). These functions invert `base_configuration`,
`base_velocity`, `base_acceleration` and `base_generalized_force`, so that reading an export gives back the
free-flyer arrays to rounding (the export round trip).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from analysis.base_coordinates import _axis_matrix, _axis_matrix_rate, rotations


def coordinates(q_base: np.ndarray) -> np.ndarray:
    """(n, 7) free-flyer [p, quat xyzw] -> (n, 6) [tx, ty, tz, rz, ry, rx], angles unwrapped over time."""
    angles = Rotation.from_quat(q_base[:, 3:7]).as_euler("ZYX")
    return np.hstack([q_base[:, :3], np.unwrap(angles, axis=0)])


def rates(coords: np.ndarray, v_base: np.ndarray) -> np.ndarray:
    """(n, 6) coordinates and body-frame velocity [v, w] -> (n, 6) coordinate rates."""
    r = rotations(coords[:, 3:6])
    p_dot = np.einsum("nij,nj->ni", r, v_base[:, :3])
    w_world = np.einsum("nij,nj->ni", r, v_base[:, 3:6])
    angle_rates = np.linalg.solve(_axis_matrix(coords[:, 3:6]), w_world[:, :, None])[:, :, 0]
    return np.hstack([p_dot, angle_rates])


def accelerations(coords: np.ndarray, coord_rates: np.ndarray, v_base: np.ndarray, a_base: np.ndarray) -> np.ndarray:
    """(n, 6) coordinates, their rates, body velocity and body acceleration -> (n, 6) coordinate accelerations."""
    angles = coords[:, 3:6]
    r = rotations(angles)
    p_ddot = np.einsum("nij,nj->ni", r, a_base[:, :3] + np.cross(v_base[:, 3:6], v_base[:, :3]))
    dw_world = np.einsum("nij,nj->ni", r, a_base[:, 3:6])
    rhs = dw_world - np.einsum("nij,nj->ni", _axis_matrix_rate(angles, coord_rates[:, 3:6]), coord_rates[:, 3:6])
    angle_acc = np.linalg.solve(_axis_matrix(angles), rhs[:, :, None])[:, :, 0]
    return np.hstack([p_ddot, angle_acc])


def generalized_forces(coords: np.ndarray, tau_base: np.ndarray) -> np.ndarray:
    """(n, 6) coordinates and body-frame free-flyer wrench -> (n, 6) forces of the emulated base joints (J^T tau)."""
    angles = coords[:, 3:6]
    r = rotations(angles)
    jac = np.zeros((coords.shape[0], 6, 6))
    jac[:, :3, :3] = np.transpose(r, (0, 2, 1))
    jac[:, 3:, 3:] = np.einsum("nji,njk->nik", r, _axis_matrix(angles))
    forces: np.ndarray = np.einsum("nji,nj->ni", jac, tau_base)
    return forces
