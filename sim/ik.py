"""Whole-body inverse kinematics on the Pinocchio model: both sole poses, the CoM, an upright torso.

The unknowns are the base position and the twelve leg joints; base orientation, torso, arms and head stay
as given. Newton steps on the 15 x 15 task Jacobian (two 6-D sole poses, the 3-D CoM), started from the
extrapolation of the two previous samples, converge in one or two iterations along a trajectory.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from sim.model import SimModel


class IKError(RuntimeError):
    """The IK did not converge (targets out of reach)."""


def sole_placement(pose: np.ndarray) -> pin.SE3:
    """The SE3 of a sole pose (x, y, z, yaw)."""
    c, s = np.cos(pose[3]), np.sin(pose[3])
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return pin.SE3(rot, np.asarray(pose[:3], dtype=float))


def bent_knees(sm: SimModel, base_height: float) -> np.ndarray:
    """The zero pose with the base at `base_height` over the soles and both knees bent symmetrically."""
    q = sm.neutral()
    q[2] = base_height
    reach = base_height - sm.hip_drop - sm.ankle_height
    a, b = sm.thigh, sm.shank
    cos_knee = np.clip((reach * reach - a * a - b * b) / (2 * a * b), -1.0, 1.0)
    knee = float(np.arccos(cos_knee))
    hip = -np.arctan2(b * np.sin(knee), a + b * np.cos(knee))
    ankle = -(knee + hip)
    for leg in (0, 6):
        q[sm.leg_q[leg + 2]] = hip
        q[sm.leg_q[leg + 3]] = knee
        q[sm.leg_q[leg + 4]] = ankle
    return q


class WholeBodyIK:
    """Solves the sole/CoM tasks for one model; holds its own Pinocchio data (one per thread)."""

    def __init__(self, sm: SimModel, tol: float = 1e-7, max_iter: int = 30) -> None:
        self.sm = sm
        self.data = sm.model.createData()
        self.cols = np.concatenate([np.arange(3), sm.leg_v])
        self.tol = tol
        self.max_iter = max_iter

    def com(self, q: np.ndarray) -> np.ndarray:
        """The whole-body CoM at q."""
        return pin.centerOfMass(self.sm.model, self.data, q).copy()

    def solve(self, q: np.ndarray, feet: np.ndarray, com: np.ndarray) -> np.ndarray:
        """q reaching sole poses `feet` (2, 4) and CoM `com` (3,), starting from `q`."""
        model, data, sm = self.sm.model, self.data, self.sm
        targets = [sole_placement(feet[0]), sole_placement(feet[1])]
        q = q.copy()
        dv = np.zeros(model.nv)
        err = np.empty(15)
        jac = np.empty((15, len(self.cols)))
        for _ in range(self.max_iter):
            jcom = pin.jacobianCenterOfMass(model, data, q)
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            for i, fid in enumerate(sm.sole_ids):
                err[6 * i:6 * i + 6] = pin.log6(data.oMf[fid].actInv(targets[i])).vector
                jac[6 * i:6 * i + 6] = pin.getFrameJacobian(model, data, fid, pin.LOCAL)[:, self.cols]
            err[12:] = com - data.com[0]
            jac[12:] = jcom[:, self.cols]
            if float(np.max(np.abs(err))) < self.tol:
                return q
            dv[:] = 0.0
            try:
                dv[self.cols] = np.linalg.solve(jac, err)
            except np.linalg.LinAlgError:
                dv[self.cols] = np.linalg.lstsq(jac, err, rcond=1e-9)[0]
            q = pin.integrate(model, q, dv)
        raise IKError(f"IK did not converge (residual {float(np.max(np.abs(err))):.2e}): targets out of reach")

    def solve_sequence(self, q0: np.ndarray, feet: np.ndarray, com: np.ndarray) -> np.ndarray:
        """q (n, nq) along sole trajectories `feet` (2, n, 4) and CoM `com` (n, 3), warm-started from q0."""
        out = np.empty((com.shape[0], self.sm.model.nq))
        q = q0
        for k in range(com.shape[0]):
            guess = q if k < 2 else pin.integrate(self.sm.model, q, pin.difference(self.sm.model, out[k - 2], q))
            q = self.solve(guess, feet[:, k], com[k])
            out[k] = q
        return out
