"""Per-contact ground forces from the full-state dynamics, and the stability measures they give.

Tangential forces. With q'' = F v' + F'v, the generalised force the floor must supply
is r = M q'' + h + D q' - E τ (h from Pinocchio's RNEA, D the joint damping). The
floor acts on contact i through its traction directions d_ij (world, see
:mod:`mm_dyn.contact.contacts`) with the rows R_ij = d_ijᵀ J_c,i(q) (J_c,i the Jacobian
of the wheel's material point in contact, as in the constraint A); with the rows of
the mimic joints appended,

    R(q)ᵀ λ = r,    λ = (Rᵀ)⁺ r  (the minimum-norm solution),

and contact i's tangential force is f_t,i = Σ_j λ_ij d_ij [N]. The two lateral rows of
the wheels on one axle (and the rows of three or more contacts in general) make λ
indeterminate in the rigid model: the minimum norm splits such forces equally. Along
a Swedish wheel's free roller direction the force is zero by construction.

Steered bases add their coordinated steering angles' concurrency rows ∇g_k (the ICR
condition, :mod:`mm_dyn.steering`) as non-floor rows, as the mimic rows are: their
multipliers are the steering linkage's share of r. A coordinated wheel's lateral row is
not in A (the ICR condition implies it), and a two-wheel module's two lateral rows
coincide: the minimum norm splits those lateral forces, as for two wheels on one axle.
A skid-steer base's rows are the ICR approximation (:mod:`mm_dyn.skid_steer`), not rolling
contacts: its wheels are listed as conventional wheels and λ is the minimum-norm split of
the approximation's constraint wrench over their rolling and lateral rows (which span it).
The net floor wrench, the normal forces and the ZMP are then exact for the modelled motion;
the per-wheel tangential forces (and utilisations) are that equivalent split, not the
sliding friction of the real skidding wheels.

Normal forces. The RNEA's force on the first base joint, data.f[1], is the wrench the
world must exert on the whole robot, (F, M_O) = (ṗ - m g, L̇_O - c × m g) (linear
momentum p, angular momentum L_O about the world origin); its in-plane part (F_x, F_y,
M_z) is Σ f_t,i, its out-of-plane part is what the normal forces N_i at the contact
points p_i supply. Tangential forces act at floor height, so about a floor point P

    Σ N_i = F_z,    Σ N_i (p_i - P) × ẑ = -(M_P)_xy    i.e.  Σ N_i (y_i, -x_i) = (M_P,x, M_P,y).

With three non-collinear contacts this is determinate; with more, N is its minimum-norm
solution, N_i = c_0 + c_1 x_i + c_2 y_i (a rigid platform on equally stiff contacts).
The zero-moment point is p_zmp = P + (-M_P,y, M_P,x, 0) / F_z; a distribution with every
N_i ≥ 0 exists iff it lies in the support polygon (see :mod:`mm_dyn.contact.stability`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pinocchio as pin

from ..exceptions import PlatformError
from .contacts import PLATFORM_JOINT, Contact, traction_directions
from .stability import convex_hull, force_angles, signed_margin

_SKEW_Z = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


@dataclass(frozen=True)
class GroundForces:
    """The floor's forces on each contact at one state, and the robot's stability there.

    Contacts are in the order of :attr:`names` (wheels, casters, support points), m of them;
    every vector is in the world frame [m, N]. The forces, the ZMP and the utilisation are
    computed with the call; the geometric measures (polygon, margins, force-angle measure) on
    first access.

    Attributes:
        names: Contact names (wheel joints, support points).
        kinds: ``"conventional"``, ``"omni"``, ``"swedish"``, ``"caster"``, ``"steered"`` or ``"support"``.
        normal: Normal forces N_i, shape (m,) [N] (the minimum-norm distribution; negative: lifted).
        longitudinal: Tangential force along the wheel's rolling direction t = ẑ × a, shape (m,) [N].
        lateral: Tangential force along the wheel's axle a, shape (m,) [N] (zero at support points).
        friction_coefficient: μ_i, shape (m,) [-].
        utilisation: |f_t,i| / (μ_i N_i), shape (m,) [-] (inf where N_i ≤ 0 and the contact carries
            traction; 0 at support points).
        force: Total contact force Σ (f_t,i + N_i ẑ), shape (3,) [N].
        moment: Total contact moment about the world origin, shape (3,) [N·m].
        zmp: Zero-moment point on the floor, shape (3,) [m].
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    normal: np.ndarray
    longitudinal: np.ndarray
    lateral: np.ndarray
    friction_coefficient: np.ndarray
    utilisation: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    zmp: np.ndarray
    _state: tuple = field(repr=False, compare=False)

    @property
    def lifted(self) -> np.ndarray:
        """N_i < 0: the contact would have to pull on the floor (it lifts), shape (m,) of bool."""
        return self.normal < 0.0

    @property
    def max_utilisation(self) -> float:
        """The largest friction utilisation over the contacts [-] (> 1: a wheel slips)."""
        return float(self.utilisation.max())

    @property
    def min_normal(self) -> float:
        """The smallest normal force [N] (< 0: a contact lifts)."""
        return float(self.normal.min())

    @cached_property
    def _geometry(self):
        gm, q, x, y, c, s = self._state
        return gm.geometry(q, x, y, c, s)

    @property
    def points(self) -> np.ndarray:
        """Contact points on the floor, shape (m, 3) [m]."""
        return self._geometry[0]

    @property
    def tangential(self) -> np.ndarray:
        """Tangential forces f_t,i = longitudinal t_i + lateral a_i, shape (m, 3) [N] (zero z)."""
        t = self._geometry[1]
        return self.longitudinal[:, None] * t + self.lateral[:, None] * np.column_stack([t[:, 1], -t[:, 0], t[:, 2]])

    @property
    def polygon_contacts(self) -> np.ndarray:
        """Indices of the support polygon's vertices in the contacts, counter-clockwise from above, shape (k,)."""
        return self._geometry[2]

    @property
    def polygon(self) -> np.ndarray:
        """Support polygon: the convex hull of the contact points, counter-clockwise from above, shape (k, 3) [m]."""
        return self.points[self.polygon_contacts]

    @cached_property
    def com(self) -> np.ndarray:
        """Centre of mass, shape (3,) [m]."""
        gm, q = self._state[:2]
        return gm.com(q)

    @cached_property
    def _margin(self) -> tuple[float, int]:
        return signed_margin(self.zmp[:2], self.polygon[:, :2])

    @property
    def tip_over_margin(self) -> float:
        """Signed distance from the ZMP to the support polygon's boundary [m]; negative outside (tipping)."""
        return self._margin[0]

    @property
    def margin_edge(self) -> tuple[int, int]:
        """Contact indices (i, j) of the polygon edge nearest to the ZMP."""
        h, e = self.polygon_contacts, self._margin[1]
        return int(h[e]), int(h[(e + 1) % len(h)])

    @property
    def supported(self) -> bool:
        """Whether a distribution with every N_i ≥ 0 exists: F_z > 0 and the ZMP in the polygon."""
        return bool(self.force[2] > 0.0 and self.tip_over_margin >= 0.0)

    @cached_property
    def _force_angles(self) -> tuple[np.ndarray, np.ndarray]:
        com, f, m = self.com, self.force, self.moment
        cx, cy, cz = com.tolist()
        fx, fy, fz = f.tolist()
        moment_com = m - np.array([cy * fz - cz * fy, cz * fx - cx * fz, cx * fy - cy * fx])
        return force_angles(self.polygon, com, -f, -moment_com)

    @property
    def force_angle_measure(self) -> float:
        """β = min_i θ_i ‖d_i‖ ‖f_r‖ [N·m] (Papadopoulos & Rey, 1996); negative: the robot tips."""
        return float(self._force_angles[1].min())

    @property
    def force_angle(self) -> float:
        """θ [rad] about the critical tipping axis (negative: tipping)."""
        theta, beta = self._force_angles
        return float(theta[int(np.argmin(beta))])

    @property
    def critical_axis(self) -> tuple[int, int]:
        """Contact indices (i, j) of the critical tipping axis (the force-angle measure's minimum)."""
        h = self.polygon_contacts
        i = int(np.argmin(self._force_angles[1]))
        return int(h[i]), int(h[(i + 1) % len(h)])

    def __getitem__(self, name: str) -> dict[str, float]:
        """One contact's normal, longitudinal, lateral forces [N] and utilisation by name."""
        i = self.names.index(name)
        return {
            "normal": float(self.normal[i]),
            "longitudinal": float(self.longitudinal[i]),
            "lateral": float(self.lateral[i]),
            "utilisation": float(self.utilisation[i]),
        }


class GroundModel:
    """What :meth:`compute` needs, built once per robot and set of contacts.

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator`.
        contacts: Its contacts (:func:`~mm_dyn.contact.contacts.list_contacts`).
        floor: Floor height in the platform frame [m].
        mu: Friction coefficient per contact, shape (m,).

    Raises:
        PlatformError: fewer than three contacts, or all on one line: no support polygon.
    """

    def __init__(self, robot, contacts: list[Contact], floor: float, mu: np.ndarray) -> None:
        self.robot = robot
        self.constraint = robot.constraint
        self.contacts = tuple(contacts)
        self.names = tuple(c.name for c in contacts)
        self.kinds = tuple(c.kind for c in contacts)
        self.floor = floor
        self.mu = mu
        model = robot.model
        self.model = model
        self.data = model.createData()
        self.n = model.nv
        self.m = len(contacts)
        self.mimics = robot.constraint.mimics
        # a steered base's concurrency rows (the coordinated steering angles' ICR condition): not a floor force,
        # appended like the mimic rows; they carry the steering linkage's share of the generalised force
        self.concurrency = tuple(getattr(robot.constraint, "concurrency", ()))
        self._steer = tuple(
            (s.steer_index, model.joints[s.steer_id].idx_q, model.joints[s.steer_id].nq)
            for s in getattr(robot.constraint, "steered", ())
        )
        self.slices = []
        k = 0
        for c in contacts:
            self.slices.append(slice(k, k + c.n_traction))
            k += c.n_traction
        self.n_traction = k
        self.n_rows = k + len(self.mimics) + len(self.concurrency)
        self.fixed = all(c.point_in_platform is not None for c in contacts)
        names = ", ".join(self.names)
        if self.m < 3:
            raise PlatformError(
                f"robot {robot.name!r} touches the floor at {self.m} contacts ({names}): fewer than three give no "
                "support polygon, so the normal forces and the tip-over margin are undefined; name the other "
                "contacts with robot.support_points = [...] (frame names or platform-frame points (x, y) [m], e.g. "
                "ball casters or skids)"
            )
        q0 = pin.neutral(model)
        self._rows_at(q0)  # fills self._points, self._dirs at phi = 0
        G = self._normal_matrix(self._points[:, :2])
        if np.linalg.matrix_rank(G, tol=1e-9 * max(1.0, np.abs(G).max())) < 3:
            raise PlatformError(
                f"the contacts of robot {robot.name!r} ({names}) lie on one line: they give no support polygon; "
                "name a contact off that line with robot.support_points = [...] (frame names or platform-frame "
                "points (x, y) [m])"
            )
        if self.fixed:
            R, points, dirs = self._rows_at(q0)
            self._Lam = np.linalg.pinv(R.T)
            self._points_b = points
            self._dirs_b = dirs
            self._Gp = np.linalg.pinv(G)
            hull = convex_hull(points[:, :2])
            self._hull = hull
        # per-contact sums of the rows: tangential = T (λ d), longitudinal = L λ, lateral = A λ
        self._T = np.zeros((self.m, self.n_rows))
        self._L = np.zeros((self.m, self.n_rows))
        self._A = np.zeros((self.m, self.n_rows))
        for i, c in enumerate(contacts):
            sl = self.slices[i]
            self._T[i, sl] = 1.0
            if c.n_traction == 2:
                self._L[i, sl.start] = 1.0
                self._A[i, sl.start + 1] = 1.0
            elif c.n_traction == 1:  # u = cos γ a + sin γ t
                self._L[i, sl.start] = math.sin(c.roller_angle)
                self._A[i, sl.start] = math.cos(c.roller_angle)
        self._E_rows = robot.input_indices
        self._E_slice = getattr(robot, "_E_slice", self._E_rows)
        cols = set(robot.platform_indices.tolist()) | set(self.constraint.platform_indices.tolist())
        cols |= {i for mj in self.mimics for i in (mj.index, mj.primary_index)}
        self._cols = np.array(sorted(cols), dtype=int)
        self._com_data = model.createData()
        if self.fixed:
            self._W = np.vstack([self._L, self._A]) @ self._Lam
            self._t_b = np.array([self._rolling(ct, dirs[self.slices[i]]) for i, ct in enumerate(contacts)])
        # the full model's fast path (mm_dyn.body_frame) where every contact is bolted to the platform
        self._body = getattr(robot, "_body", None) if self.fixed and getattr(robot, "_fast", False) else None
        if self._body is not None:
            self._bdata = self._body.model.createData()

    # -- rows, points and directions at one configuration --------------------------------------
    def _rows_at(self, q_pin: np.ndarray):
        """(R ∈ R^{rows×n}, contact points (m, 3), traction directions (rows, 3)) in the world at q_pin."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q_pin)
        R = np.zeros((self.n_rows, self.n))
        dirs = np.zeros((self.n_rows, 3))
        points = np.zeros((self.m, 3))
        oMp = data.oMi[PLATFORM_JOINT]
        for i, c in enumerate(self.contacts):
            if c.kind == "support":
                points[i] = oMp.act(c.point_in_platform)
                continue
            M = data.oMi[c.joint_id]
            points[i] = M.translation - np.array([0.0, 0.0, c.radius])
            axle = M.rotation @ c.axis_local
            J = pin.getJointJacobian(model, data, c.joint_id, pin.LOCAL_WORLD_ALIGNED)
            Jc = J[:3] + c.radius * (_SKEW_Z @ J[3:])
            for j, d in zip(
                range(self.slices[i].start, self.slices[i].stop), traction_directions(c, axle), strict=True
            ):
                R[j] = d @ Jc
                dirs[j] = d
        for j, mj in enumerate(self.mimics):
            R[self.n_traction + j, mj.index] = 1.0
            R[self.n_traction + j, mj.primary_index] = -mj.multiplier
        if self.concurrency:
            beta = np.zeros(self.n)
            for i, iq, nq in self._steer:
                beta[i] = math.atan2(q_pin[iq + 1], q_pin[iq]) if nq == 2 else q_pin[iq]
            k0 = self.n_traction + len(self.mimics)
            for j, cc in enumerate(self.concurrency):
                for i in cc.indices:
                    R[k0 + j, i] = cc.partial(beta, (i,))
        self._points, self._dirs = points, dirs
        return R, points, dirs

    @staticmethod
    def _normal_matrix(xy: np.ndarray) -> np.ndarray:
        """G ∈ R^{3×m} of Σ N_i = F_z, Σ N_i y_i = M_x, Σ -N_i x_i = M_y (points relative to the moment point)."""
        return np.vstack([np.ones(len(xy)), xy[:, 1], -xy[:, 0]])

    # -- one state ----------------------------------------------------------------------------
    def com(self, q: np.ndarray) -> np.ndarray:
        """Centre of mass at minimal coordinates q, shape (3,) [m]."""
        return pin.centerOfMass(self.model, self._com_data, self.robot._to_pin(q), False).copy()

    def geometry(self, q, x, y, c, s):
        """(contact points (m, 3), rolling directions t (m, 3), polygon vertex indices) in the world."""
        if self.fixed:
            points = self._points_b.copy()
            points[:, :2] = self._points_b[:, :2] @ np.array([[c, s], [-s, c]]) + (x, y)
            t = self._t_b.copy()
            t[:, :2] = self._t_b[:, :2] @ np.array([[c, s], [-s, c]])
            return points, t, self._hull
        _, points, dirs = self._rows_at(self.robot._to_pin(q))
        t = np.zeros((self.m, 3))
        for i, ct in enumerate(self.contacts):
            t[i] = self._rolling(ct, dirs[self.slices[i]])
        return points, t, convex_hull(points[:, :2])

    @staticmethod
    def _rolling(ct: Contact, dirs: np.ndarray) -> np.ndarray:
        """Rolling direction t of a contact from its traction directions (zero at a support point)."""
        if ct.n_traction == 2:
            return dirs[0]
        if ct.n_traction == 1:  # u = cos γ a + sin γ t
            g = ct.roller_angle
            u = dirs[0]
            return math.sin(g) * u + math.cos(g) * np.array([-u[1], u[0], 0.0])
        return np.zeros(3)

    def compute(self, q, v, tau, vdot=None) -> GroundForces:  # noqa: PLR0915 (one state, inline)
        """The ground forces at (q, v) under inputs τ (and their accelerations v', if known), checked arrays."""
        robot, model, data = self.robot, self.model, self.data
        x, y, phi = q[:3].tolist()
        c, s = math.cos(phi), math.sin(phi)
        h = self.floor
        if vdot is None and self._body is not None:
            # the fast path's platform-frame velocities ν, accelerations ν' and body model (mm_dyn.body_frame):
            # its RNEA gives Pᵀ r (base rows in the platform frame) and the wrench in the platform frame
            _, nu, nudot = robot._nudot(q, v, tau, c, s)
            body = self._body
            rb = pin.rnea(body.model, self._bdata, body.body_configuration(q, c, s), nu, nudot)
            if robot._has_friction:
                rb = rb + robot.damping * nu  # D is zero on the base rows, where ν and q' differ
            rb[self._E_slice] -= tau
            fx, fy, fz, mx, my, mz = self._bdata.f[1].vector.tolist()  # platform axes, about (x, y, 0)
            mpx, mpy = mx + h * fy, my - h * fx  # about the floor point below the platform origin
            long_lat = self._W.dot(rb)
            normal = self._Gp.dot((fz, mpx, mpy))
            zx, zy = -mpy / fz, mpx / fz
            zmp = (x + c * zx - s * zy, y + s * zx + c * zy, h)
            fx, fy = c * fx - s * fy, s * fx + c * fy
            mx, my = c * mx - s * my, s * mx + c * my
            # about the world origin: + (x, y, 0) × F
            mx, my, mz = mx + y * fz, my - x * fz, mz + x * fy - y * fx
            qp = None
        else:
            if vdot is None:
                vdot = robot.forward_dynamics(q, v, tau)
            cons = self.constraint
            F = cons.basis_at(q)
            qdot = F @ v
            qddot = F @ vdot + cons.basis_dot(q, qdot) @ v
            qp = robot._to_pin(q)
            r = pin.rnea(model, data, qp, qdot, qddot)
            if robot._has_friction:
                r = r + robot.damping * qdot
            r[self._E_rows] -= tau
            f1 = data.f[1]
            fx, fy, fz = f1.linear.tolist()
            mx, my, mz = f1.angular.tolist()
            # moment about the world origin (joint 1's frame is at (x, 0, 0)), then about P = (x, y, floor)
            my -= x * fz
            mz += x * fy
            mpx = mx - (y * fz - h * fy)
            mpy = my - (h * fx - x * fz)
            zmp = (x - mpy / fz, y + mpx / fz, h)
            if self.fixed:
                r0, r1 = r[0], r[1]
                r[0], r[1] = c * r0 + s * r1, -s * r0 + c * r1
                long_lat = self._W.dot(r)  # longitudinal, lateral: linear in Pᵀ r
                normal = self._Gp.dot((fz, c * mpx + s * mpy, -s * mpx + c * mpy))
            else:
                R, points, _ = self._rows_at(qp)
                cols = self._cols  # the coordinates the rows touch (platform, mimic joints); r is zero elsewhere
                lam = np.linalg.lstsq(R[:, cols].T, r[cols], rcond=None)[0]
                long_lat = np.concatenate([self._L @ lam, self._A @ lam])
                G = self._normal_matrix(points[:, :2] - (x, y))
                normal = np.linalg.lstsq(G, np.array([fz, mpx, mpy]), rcond=None)[0]
        m = self.m
        longitudinal, lateral = long_lat[:m], long_lat[m:]
        t_norm = np.hypot(longitudinal, lateral)
        if min(normal.tolist()) > 0.0:
            util = t_norm / (self.mu * normal)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                util = np.where(t_norm > 0.0, t_norm / (self.mu * np.maximum(normal, 0.0)), 0.0)
        # the frozen dataclass's fields set at once (its __init__ sets them one by one through
        # object.__setattr__, a third of this call's cost on planar_2dof)
        out = object.__new__(GroundForces)
        out.__dict__.update(
            names=self.names,
            kinds=self.kinds,
            normal=normal,
            longitudinal=longitudinal,
            lateral=lateral,
            friction_coefficient=self.mu,
            utilisation=util,
            force=np.array([fx, fy, fz]),
            moment=np.array([mx, my, mz]),
            zmp=np.array(zmp),
            _state=(self, q, x, y, c, s),
        )
        return out
