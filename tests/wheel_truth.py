"""Independent references for wheeled robots: contact rows from each wheel's geometry, the KKT form.

The constraint rows here are written from the contact geometry alone, not from
mm-dyn's constraint code: the material point of each wheel at the floor is an
operational frame of a copy of the model (its Jacobian comes from Pinocchio's
frame algorithms), the drift from the classical acceleration of the wheel centre
and the wheel's angular acceleration (the contact moves over the wheel's rim, so
it is the geometric point r below the centre that is differentiated), and the
forbidden slip directions are built from the wheel's world axle and its roller angle.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

Z = np.array([0.0, 0.0, 1.0])


class ContactGeometry:
    """Rows A_ref(q) and drift d/dt(A_ref) q' of every contact of a robot, from frame kinematics."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.model = robot.model.copy()
        contacts = []
        for spec in robot.platform.wheels:
            jid = self.model.getJointId(spec.joint)
            gamma = None if spec.kind == "conventional" else spec.roller_angle
            contacts.append((jid, spec.radius or _radius(robot, spec.joint), gamma))
        for c in robot.platform.casters:
            jid = self.model.getJointId(c.wheel)
            contacts.append((jid, c.radius or _radius(robot, c.wheel), None))
        self.contacts = []
        for k, (jid, r, gamma) in enumerate(contacts):
            fid = self.model.addFrame(pin.Frame(f"contact_{k}", jid, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
            self.contacts.append((jid, fid, r, gamma))
        self.data = self.model.createData()

    def rows(self, q: np.ndarray, qdot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m, d = self.model, self.data
        qp = self.robot.to_pinocchio(q)
        pin.forwardKinematics(m, d, qp)
        for jid, fid, r, _ in self.contacts:
            f = m.frames[fid]
            f.placement = pin.SE3(np.eye(3), d.oMi[jid].rotation.T @ (-r * Z))
            m.frames[fid] = f
        pin.forwardKinematics(m, d, qp, qdot, np.zeros(m.nv))
        pin.updateFramePlacements(m, d)
        acc, vel, omega_parent, axles = [], [], [], []
        for jid, fid, r, _ in self.contacts:
            # the contact is a geometric point (r below the centre), not a material point of the wheel:
            # its acceleration is a_O + w' x (-r z) (classical acceleration of the centre, angular acceleration)
            a_o = pin.getClassicalAcceleration(m, d, jid, pin.LOCAL_WORLD_ALIGNED)
            acc.append(a_o.linear + np.cross(a_o.angular, -r * Z))
            vel.append(pin.getFrameVelocity(m, d, fid, pin.LOCAL_WORLD_ALIGNED).linear.copy())
            omega_parent.append(pin.getVelocity(m, d, m.parents[jid], pin.LOCAL_WORLD_ALIGNED).angular.copy())
            S = np.asarray(d.joints[jid].S).reshape(6, -1)[3:, 0]
            axles.append(d.oMi[jid].rotation @ (S / np.linalg.norm(S)))
        pin.computeJointJacobians(m, d, qp)
        rows, drift = [], []
        for (_, fid, _, gamma), a_c, v_c, w_p, axle in zip(self.contacts, acc, vel, omega_parent, axles, strict=True):
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            t = np.cross(Z, axle)
            dirs = [t, axle] if gamma is None else [math.cos(gamma) * axle + math.sin(gamma) * t]
            for u in dirs:
                rows.append(u @ J)
                drift.append(np.cross(w_p, u) @ v_c + u @ a_c)
        for mj in self.robot.mimic_joints:
            row = np.zeros(self.robot.n)
            row[mj.index], row[mj.primary_index] = 1.0, -mj.multiplier
            rows.append(row)
            drift.append(0.0)
        return np.array(rows).reshape(len(rows), self.robot.n), np.array(drift)


def _radius(robot, joint):
    for w in robot.wheels:
        if w.joint == joint:
            return w.radius
    for c in robot.casters:
        if c.wheel == joint:
            return c.radius
    raise KeyError(joint)


def kkt_qddot(robot, geometry: ContactGeometry, q, v, tau) -> np.ndarray:
    """q'' of M q'' + h = E tau + A_refᵀ λ, A_ref q'' = -drift (rows made independent by an SVD)."""
    qdot = robot.qdot(q, v)
    A, drift = geometry.rows(q, qdot)
    u, s, _ = np.linalg.svd(A, full_matrices=False)
    keep = s > 1e-9 * s.max()
    A, drift = (u[:, keep].T @ A), u[:, keep].T @ drift
    E = np.zeros((robot.n, robot.nu))
    E[robot.input_indices, np.arange(robot.nu)] = 1.0
    M = robot.mass_matrix(q)
    k = A.shape[0]
    kkt = np.block([[M, A.T], [A, np.zeros((k, k))]])
    sol = np.linalg.solve(kkt, np.concatenate([E @ tau - robot.bias_forces(q, qdot), -drift]))
    return sol[: robot.n]
