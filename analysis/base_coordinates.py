"""RBDL's emulated 6-DoF base (tx, ty, tz, rz, ry, rx) to a Pinocchio free-flyer, and back for wrenches.

eb_hum_bench stores the floating base as three prismatic joints along world x, y, z followed by revolute
joints about z, the new y and the new x, so R = R_z(rz) R_y(ry) R_x(rx) (indicators.md §1). Pinocchio's
free-flyer wants q = [p, quat xyzw], v = [R^T p', R^T w] (body frame), a = dv/dt in the body frame.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

BASE_COLUMNS = ("base_link_tx", "base_link_ty", "base_link_tz", "base_link_rz", "base_link_ry", "base_link_rx")


def rotations(angles: np.ndarray) -> np.ndarray:
    """(n, 3) angles (rz, ry, rx) -> (n, 3, 3) rotation matrices R_z R_y R_x."""
    matrices: np.ndarray = Rotation.from_euler("ZYX", angles).as_matrix()
    return matrices


def continuous_quaternions(quat: np.ndarray) -> np.ndarray:
    """Flip quaternion signs so consecutive samples lie in the same hemisphere (for interpolation)."""
    quat = np.array(quat, dtype=float, copy=True)
    if quat.shape[0] > 1:
        dots = np.einsum("ij,ij->i", quat[1:], quat[:-1])
        flips = np.cumprod(np.where(dots < 0.0, -1.0, 1.0))
        quat[1:] *= flips[:, None]
    return quat


def _axis_matrix(angles: np.ndarray) -> np.ndarray:
    """(n, 3, 3) map E with w_world = E @ (rz', ry', rx'): columns e_z, R_z e_y, R_z R_y e_x."""
    rz, ry = angles[:, 0], angles[:, 1]
    cz, sz, cy, sy = np.cos(rz), np.sin(rz), np.cos(ry), np.sin(ry)
    e = np.zeros((angles.shape[0], 3, 3))
    e[:, 2, 0] = 1.0
    e[:, 0, 1], e[:, 1, 1] = -sz, cz
    e[:, 0, 2], e[:, 1, 2], e[:, 2, 2] = cz * cy, sz * cy, -sy
    return e


def _axis_matrix_rate(angles: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """Time derivative of `_axis_matrix` along the trajectory."""
    rz, ry = angles[:, 0], angles[:, 1]
    drz, dry = rates[:, 0], rates[:, 1]
    cz, sz, cy, sy = np.cos(rz), np.sin(rz), np.cos(ry), np.sin(ry)
    de = np.zeros((angles.shape[0], 3, 3))
    de[:, 0, 1], de[:, 1, 1] = -cz * drz, -sz * drz
    de[:, 0, 2] = -sz * cy * drz - cz * sy * dry
    de[:, 1, 2] = cz * cy * drz - sz * sy * dry
    de[:, 2, 2] = -cy * dry
    return de


def base_configuration(coords: np.ndarray) -> np.ndarray:
    """(n, 6) base coordinates -> (n, 7) free-flyer configuration [p, qx, qy, qz, qw]."""
    quat = continuous_quaternions(Rotation.from_euler("ZYX", coords[:, 3:6]).as_quat())
    return np.hstack([coords[:, :3], quat])


def base_velocity(coords: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """(n, 6) coordinates and their rates -> (n, 6) body-frame free-flyer velocity [v, w]."""
    r = rotations(coords[:, 3:6])
    w_world = np.einsum("nij,nj->ni", _axis_matrix(coords[:, 3:6]), rates[:, 3:6])
    return np.hstack([np.einsum("nji,nj->ni", r, rates[:, :3]), np.einsum("nji,nj->ni", r, w_world)])


def base_acceleration(coords: np.ndarray, rates: np.ndarray, accels: np.ndarray) -> np.ndarray:
    """(n, 6) coordinates, rates, second derivatives -> (n, 6) free-flyer acceleration d/dt [v, w] (body frame)."""
    angles = coords[:, 3:6]
    r = rotations(angles)
    e = _axis_matrix(angles)
    w_world = np.einsum("nij,nj->ni", e, rates[:, 3:6])
    dw_world = np.einsum("nij,nj->ni", e, accels[:, 3:6]) + np.einsum(
        "nij,nj->ni", _axis_matrix_rate(angles, rates[:, 3:6]), rates[:, 3:6]
    )
    w_body = np.einsum("nji,nj->ni", r, w_world)
    v_body = np.einsum("nji,nj->ni", r, rates[:, :3])
    a_lin = np.einsum("nji,nj->ni", r, accels[:, :3]) - np.cross(w_body, v_body)
    return np.hstack([a_lin, np.einsum("nji,nj->ni", r, dw_world)])


def base_generalized_force(coords: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """(n, 6) generalized forces of the emulated base joints -> (n, 6) free-flyer wrench (body frame, f then m).

    Power is invariant: with v_ff = J x', the coordinate forces are J^T tau_ff, so tau_ff = J^-T tau_coords.
    """
    angles = coords[:, 3:6]
    r = rotations(angles)
    jac = np.zeros((coords.shape[0], 6, 6))
    jac[:, :3, :3] = np.transpose(r, (0, 2, 1))
    jac[:, 3:, 3:] = np.einsum("nji,njk->nik", r, _axis_matrix(angles))
    return np.linalg.solve(np.transpose(jac, (0, 2, 1)), forces[:, :, None])[:, :, 0]
