"""Independent references for steered bases: contact rows from frames, the ICR condition by jets, the KKT form.

The contact rows are written from each wheel's contact point (an operational frame
r below the wheel centre, steering joints included) as in :mod:`tests.wheel_truth`,
every wheel's lateral row kept. The steering coordination is written here as the
ICR condition in Cramer's form: the intersection P = (X/D, Y/D) of the two defining
axle lines t_i·x = c_i, t_j·x = c_j, and h_k = t_k·(X, Y) - D c_k = 0 for each further
steered wheel, with its gradient and Hessian in the steering angles carried by
second-order jets (no finite differences, and not mm-dyn's determinant code).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

Z = np.array([0.0, 0.0, 1.0])


class Jet:
    """A value with its gradient and Hessian in m variables (second-order forward mode)."""

    def __init__(self, f, g, H):
        self.f, self.g, self.H = float(f), np.asarray(g, float), np.asarray(H, float)

    @classmethod
    def const(cls, x, m):
        return cls(x, np.zeros(m), np.zeros((m, m)))

    def __add__(self, o):
        o = o if isinstance(o, Jet) else Jet.const(o, len(self.g))
        return Jet(self.f + o.f, self.g + o.g, self.H + o.H)

    __radd__ = __add__

    def __sub__(self, o):
        o = o if isinstance(o, Jet) else Jet.const(o, len(self.g))
        return Jet(self.f - o.f, self.g - o.g, self.H - o.H)

    def __mul__(self, o):
        if not isinstance(o, Jet):
            return Jet(self.f * o, self.g * o, self.H * o)
        return Jet(
            self.f * o.f,
            self.f * o.g + o.f * self.g,
            self.f * o.H + o.f * self.H + np.outer(self.g, o.g) + np.outer(o.g, self.g),
        )

    __rmul__ = __mul__


def cos_sin(x: float, k: int, m: int) -> tuple[Jet, Jet]:
    """cos and sin of variable k (value x) as jets."""
    e = np.zeros(m)
    e[k] = 1.0
    E = np.outer(e, e)
    c, s = np.cos(x), np.sin(x)
    return Jet(c, -s * e, -c * E), Jet(s, c * e, -s * E)


class SteeredGeometry:
    """Contact rows (all of them) and the ICR rows of a steered robot, from frames and placements."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.model = robot.model.copy()
        m = self.model
        d = m.createData()
        q0 = pin.neutral(m)
        pin.forwardKinematics(m, d, q0)
        wheels = [(w.joint, w.radius) for w in robot.wheels]
        wheels += [(w, r) for s in robot.steered for w, r in zip(s.wheels, s.radius, strict=True)]
        wheels += [(c.wheel, c.radius) for c in robot.casters]
        self.contacts = []
        for k, (name, r) in enumerate(wheels):
            jid = m.getJointId(name)
            fid = m.addFrame(pin.Frame(f"contact_{k}", jid, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
            self.contacts.append((jid, fid, r))
        self.data = m.createData()
        # axle lines at q = 0: (steering index or None, point p, axle n0, sign of the steering axis)
        lines = []
        for w in robot.wheels[:1]:
            lines.append((None, d.oMi[w.joint_id].translation[:2], self._axle(d, w.joint_id)))
        self.steer_indices = [s.steer_index for s in robot.steered]
        for s in robot.steered:
            # the steering axis in the world: the joint's motion subspace axis, rotated by its placement
            S = np.asarray(d.joints[s.steer_id].S).reshape(6, -1)[3:, 0]
            axis = d.oMi[s.steer_id].rotation @ S
            lines.append(
                (s.steer_index, d.oMi[s.steer_id].translation[:2], self._axle(d, s.wheel_ids[0]), np.sign(axis[2]))
            )
        self.lines = lines
        self.defining = [ln for ln in lines if ln[0] is None] + [
            ln for ln, s in zip(lines[len(lines) - len(robot.steered) :], robot.steered, strict=True) if s.independent
        ]
        self.coordinated = [
            ln
            for ln, s in zip(lines[len(lines) - len(robot.steered) :], robot.steered, strict=True)
            if not s.independent
        ]

    @staticmethod
    def _axle(d, jid):
        S = np.asarray(d.joints[jid].S).reshape(6, -1)[3:, 0]
        a = d.oMi[jid].rotation @ S
        return a[:2] / np.linalg.norm(a[:2])

    def _normal(self, line, q):
        """t = z × n(β) and t·p as jets in the steering angles."""
        m = len(self.steer_indices)
        idx, p, n0 = line[0], line[1], line[2]
        t0 = np.array([-n0[1], n0[0]])
        if idx is None:
            tx, ty = Jet.const(t0[0], m), Jet.const(t0[1], m)
        else:
            c, s = cos_sin(q[idx], self.steer_indices.index(idx), m)
            s = s * line[3]  # R(σβ): sin(σβ) = σ sin β
            tx, ty = c * t0[0] - s * t0[1], s * t0[0] + c * t0[1]
        return tx, ty, tx * p[0] + ty * p[1]

    def icr_conditions(self, q) -> list[Jet]:
        """h_k (value, gradient, Hessian in the steering angles) of every coordinated wheel (Cramer's form)."""
        if not self.coordinated:
            return []
        (ai, bi, ci), (aj, bj, cj) = (self._normal(ln, q) for ln in self.defining)
        D = ai * bj - aj * bi
        X = ci * bj - cj * bi
        Y = ai * cj - aj * ci
        out = []
        for ln in self.coordinated:
            ak, bk, ck = self._normal(ln, q)
            out.append(ak * X + bk * Y - ck * D)
        return out

    def rows(self, q, qdot):
        """(A_ref, drift) of every contact (both directions) and every ICR condition (velocity form)."""
        robot, m, d = self.robot, self.model, self.data
        qp = robot.to_pinocchio(q)
        pin.forwardKinematics(m, d, qp)
        for jid, fid, r in self.contacts:
            f = m.frames[fid]
            f.placement = pin.SE3(np.eye(3), d.oMi[jid].rotation.T @ (-r * Z))
            m.frames[fid] = f
        pin.forwardKinematics(m, d, qp, qdot, np.zeros(m.nv))
        pin.updateFramePlacements(m, d)
        pin.computeJointJacobians(m, d, qp)
        rows, drift = [], []
        for jid, fid, r in self.contacts:
            a_o = pin.getClassicalAcceleration(m, d, jid, pin.LOCAL_WORLD_ALIGNED)
            a_c = a_o.linear + np.cross(a_o.angular, -r * Z)
            v_c = pin.getFrameVelocity(m, d, fid, pin.LOCAL_WORLD_ALIGNED).linear.copy()
            w_p = pin.getVelocity(m, d, m.parents[jid], pin.LOCAL_WORLD_ALIGNED).angular.copy()
            S = np.asarray(d.joints[jid].S).reshape(6, -1)[3:, 0]
            axle = d.oMi[jid].rotation @ (S / np.linalg.norm(S))
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            for u in (np.cross(Z, axle), axle):
                rows.append(u @ J)
                drift.append(np.cross(w_p, u) @ v_c + u @ a_c)
        beta_dot = qdot[self.steer_indices]
        for h in self.icr_conditions(q):
            row = np.zeros(robot.n)
            row[self.steer_indices] = h.g
            rows.append(row)
            drift.append(beta_dot @ h.H @ beta_dot)
        return np.array(rows), np.array(drift)


def kkt_qddot(robot, geometry: SteeredGeometry, q, v, tau) -> np.ndarray:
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
