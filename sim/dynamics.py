"""Sensor signals from the model's dynamics: contact wrenches of both feet and the base IMU.

The total ground reaction is the centroidal wrench (Pinocchio): force = d/dt(linear momentum) - m g and moment
about the CoM = d/dt(centroidal angular momentum). Its CoP on the ground (the ZMP) is shared between the
feet in contact by projecting it on the line between the sole origins; each foot's wrench is then expressed
as the ankle F/T sensor measures it: force and moment about the sensor origin, in the sensor frame.
Sign convention: the force the ground exerts on the foot (f_z > 0 in contact).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from sim.model import SimModel


@dataclass(frozen=True, eq=False)
class Centroidal:
    """Per-sample CoM (n, 3), total ground force (n, 3), moment about the CoM (n, 3), sensor poses."""

    com: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    sensor_pos: np.ndarray
    sensor_rot: np.ndarray


def centroidal(sm: SimModel, q: np.ndarray, v: np.ndarray, a: np.ndarray, gravity: float) -> Centroidal:
    """Centroidal wrench and ankle-sensor placements along (q, v, a) (Pinocchio's v/a conventions)."""
    model = sm.model
    data = model.createData()
    n = q.shape[0]
    com = np.empty((n, 3))
    dh = np.empty((n, 6))
    spos = np.empty((2, n, 3))
    srot = np.empty((2, n, 3, 3))
    s0, s1 = sm.sensor_ids
    for k in range(n):
        pin.computeCentroidalMomentumTimeVariation(model, data, q[k], v[k], a[k])
        com[k] = data.com[0]
        dh[k] = data.dhg.vector
        m0, m1 = pin.updateFramePlacement(model, data, s0), pin.updateFramePlacement(model, data, s1)
        spos[0, k], srot[0, k] = m0.translation, m0.rotation
        spos[1, k], srot[1, k] = m1.translation, m1.rotation
    force = dh[:, :3] + np.array([0.0, 0.0, sm.mass * gravity])
    return Centroidal(com, force, dh[:, 3:], spos, srot)


def ground_cop(com: np.ndarray, force: np.ndarray, moment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The point on the ground z = 0 where the wrench has no horizontal moment, and the free moment about z."""
    fz = force[:, 2]
    safe = np.where(np.abs(fz) > 1e-9, fz, np.nan)
    px = com[:, 0] - (moment[:, 1] + com[:, 2] * force[:, 0]) / safe
    py = com[:, 1] + (moment[:, 0] - com[:, 2] * force[:, 1]) / safe
    cop = np.column_stack([px, py, np.zeros_like(px)])
    rel = cop - com
    tau_z = moment[:, 2] - (rel[:, 0] * force[:, 1] - rel[:, 1] * force[:, 0])
    return cop, np.nan_to_num(tau_z)


def load_shares(cop: np.ndarray, origins: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """Fraction (n, 2) of the load on each foot: the CoP projected on the segment between the sole origins."""
    a = np.zeros((cop.shape[0], 2))
    both = contact[:, 0] & contact[:, 1]
    only_l = contact[:, 0] & ~contact[:, 1]
    only_r = contact[:, 1] & ~contact[:, 0]
    seg = origins[0] - origins[1]
    denom = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-12)
    s = np.clip(np.einsum("ij,ij->i", np.nan_to_num(cop[:, :2]) - origins[1], seg) / denom, 0.0, 1.0)
    a[both, 0] = s[both]
    a[both, 1] = 1.0 - s[both]
    a[only_l, 0] = 1.0
    a[only_r, 1] = 1.0
    return a


def foot_wrenches(cop: np.ndarray, force: np.ndarray, tau_z: np.ndarray, origins: np.ndarray,
                  contact: np.ndarray, sensor_pos: np.ndarray, sensor_rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sensor-frame wrenches (2, n, 6) [fx fy fz mx my mz] of both feet, and their combined CoP (n, 3).

    Each foot carries its share of the force and free moment at its own CoP; the feet CoPs are the sole origins
    shifted by the same offset, so that the load-weighted mean of the feet CoPs is the total CoP.
    """
    share = load_shares(cop, origins, contact)
    p2 = np.nan_to_num(cop[:, :2])
    mix = share[:, :1] * origins[0] + share[:, 1:] * origins[1]
    offset = np.where(contact.any(axis=1)[:, None], p2 - mix, 0.0)
    out = np.zeros((2, cop.shape[0], 6))
    for j in (0, 1):
        f = share[:, j:j + 1] * force
        p = np.column_stack([origins[j] + offset, np.zeros(cop.shape[0])])
        m = np.cross(p - sensor_pos[j], f)
        m[:, 2] += share[:, j] * tau_z
        rot_t = np.transpose(sensor_rot[j], (0, 2, 1))
        out[j, :, :3] = np.einsum("nij,nj->ni", rot_t, f)
        out[j, :, 3:] = np.einsum("nij,nj->ni", rot_t, m)
    return out, combined_cop(out, sensor_pos, sensor_rot)


def combined_cop(wrenches: np.ndarray, sensor_pos: np.ndarray, sensor_rot: np.ndarray) -> np.ndarray:
    """CoP on z = 0 of the feet's sensor-frame wrenches (2, n, 6); NaN where no vertical load."""
    f_tot = np.zeros((wrenches.shape[1], 3))
    m_tot = np.zeros((wrenches.shape[1], 3))
    for j in (0, 1):
        f = np.einsum("nij,nj->ni", sensor_rot[j], wrenches[j, :, :3])
        m = np.einsum("nij,nj->ni", sensor_rot[j], wrenches[j, :, 3:])
        f_tot += f
        m_tot += m + np.cross(sensor_pos[j], f)
    fz = np.where(f_tot[:, 2] > 1e-6, f_tot[:, 2], np.nan)
    return np.column_stack([-m_tot[:, 1] / fz, m_tot[:, 0] / fz, np.where(np.isnan(fz), np.nan, 0.0)])


def imu_signals(rot: np.ndarray, omega: np.ndarray, acc: np.ndarray, gravity: float) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame angular velocity and specific force (n, 3) of a base with world rotation/rates/acceleration."""
    rot_t = np.transpose(rot, (0, 2, 1))
    gyro = np.einsum("nij,nj->ni", rot_t, omega)
    spec = np.einsum("nij,nj->ni", rot_t, acc + np.array([0.0, 0.0, gravity]))
    return gyro, spec
