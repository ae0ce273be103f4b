"""Center of pressure from 6-axis foot force/torque sensors (indicators.md §3, steps 1–4).

Per foot: rotate the measured wrench to world axes, move its moment to the sole origin, and solve for the point
of the sole plane about which the tangential moment vanishes (step 3; equals Kajita's step 2 for a flat foot).
Combined CoP: F_z-weighted mean of the feet in contact (step 4), which equals the CoP of the total wrench.
[DECISION] Frame of the REEM-C CSV wrench: the CSV does not say; the reference code treats it as world-aligned
and acting at the sole centre (d = 0). We keep sensor rotation, origin and offset configurable (see
`analysis.indicators.WrenchConvention`) and default to the sole frame; `docs/reemc-table2.md` records which
convention the REEM-C data supports. The reference's double-support y bug (§13.1) is not replicated.
"""

from __future__ import annotations

import numpy as np


def foot_cop(
    force: np.ndarray,
    torque: np.ndarray,
    sensor_rotation: np.ndarray,
    sensor_position: np.ndarray,
    sole_rotation: np.ndarray,
    sole_position: np.ndarray,
) -> np.ndarray:
    """(n, 3) CoP of one foot in world coordinates, on its sole plane.

    force/torque (n, 3) are measured in the sensor axes about the sensor origin; sensor_rotation/sole_rotation
    (n, 3, 3) and sensor_position/sole_position (n, 3) are world poses. NaN where the normal force is zero.
    """
    f = np.einsum("nij,nj->ni", sensor_rotation, force)
    m = np.einsum("nij,nj->ni", sensor_rotation, torque)
    m_o = m + np.cross(sensor_position - sole_position, f)
    f_l = np.einsum("nji,nj->ni", sole_rotation, f)
    m_l = np.einsum("nji,nj->ni", sole_rotation, m_o)
    with np.errstate(divide="ignore", invalid="ignore"):
        fz = np.where(f_l[:, 2] != 0.0, f_l[:, 2], np.nan)
        p_sole = np.column_stack([-m_l[:, 1] / fz, m_l[:, 0] / fz, np.zeros(len(fz))])
    cop: np.ndarray = sole_position + np.einsum("nij,nj->ni", sole_rotation, p_sole)
    return cop


def combined_cop(
    cops: np.ndarray, normal_forces: np.ndarray, in_contact: np.ndarray, min_force: float = 10.0
) -> np.ndarray:
    """(n, 3) CoP of the loaded feet in contact: Σ F_z,j p_j / Σ F_z,j over feet with F_z,j ≥ min_force.

    cops (f, n, 3) per-foot CoPs, normal_forces (f, n) world F_z, in_contact (f, n) bool (the debounced contact).
    A foot counted in contact by the debounce but reading less than `min_force` in this sample (impact ringing
    can briefly read negative) carries no load and is left out (§3 step 4). NaN where no foot qualifies.
    """
    in_contact = np.asarray(in_contact, dtype=bool) & (normal_forces >= min_force)
    w = np.where(in_contact, normal_forces, 0.0)
    p = np.where(in_contact[..., None], np.nan_to_num(cops), 0.0)
    total = w.sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out: np.ndarray = (w[..., None] * p).sum(axis=0) / total[:, None]
    out[~in_contact.any(axis=0) | (total <= 0.0)] = np.nan
    return out


def wrench_cop(force: np.ndarray, moment: np.ndarray, point: np.ndarray) -> np.ndarray:
    """(n, 2) ground CoP of a world-frame wrench (force, moment about `point`): (o_x − M_y/F_z, o_y + M_x/F_z)."""
    return np.column_stack([point[:, 0] - moment[:, 1] / force[:, 2], point[:, 1] + moment[:, 0] / force[:, 2]])
