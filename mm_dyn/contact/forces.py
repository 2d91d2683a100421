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

Where every contact is bolted to the platform (no casters, no steering) and the inputs are
given, one KKT solve gives it all: on the free-flyer body model the flat motion is three more
constraints, whose multipliers are (F_z, M_x, M_y) (:mod:`mm_dyn.contact.free_flyer`), and
with the wheel rows' multipliers every result above is one constant matrix Z times λ (the
per-contact split W r included), then the world frame and the ZMP (in one compiled call where
numba is installed, :mod:`mm_dyn.contact.kernels`). Equal to the RNEA form to rounding (tested).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..exceptions import PlatformError
from .contacts import PLATFORM_JOINT, Contact, traction_directions
from .free_flyer import free_flyer_body_model, planar_columns
from .ground_forces import GroundForces
from .kernels import KERNELS_AVAILABLE, ground_from_multipliers
from .stability import convex_hull


def _read_only(mu) -> np.ndarray:
    """μ as a read-only float array: edited in place, the μ N rows of Z would silently keep the old values."""
    out = np.array(mu, dtype=float)
    out.setflags(write=False)
    return out


_SKEW_Z = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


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
        self._mu = _read_only(mu)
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
            # (F_z, M_x + h F_y, M_y - h F_x) = H (F, M): the wrench about the floor point below the platform origin
            H = np.zeros((3, 6))
            H[0, 2] = H[1, 3] = H[2, 4] = 1.0
            H[1, 1], H[2, 0] = self.floor, -self.floor
            self._GpH = self._Gp @ H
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
        # the full model's fast path (mm_dyn.body_frame) where every contact is bolted to the platform: the
        # KKT solve on the free-flyer body model (mm_dyn.contact.free_flyer), whose multipliers give every force
        self._body = getattr(robot, "_body", None) if self.fixed and getattr(robot, "_fast", False) else None
        self._ff = None
        if self._body is not None:
            self._setup_free_flyer(self._body)

    @property
    def mu(self) -> np.ndarray:
        """Friction coefficient μ_i per contact, shape (m,) [-] (read-only: set a new array, as Z keeps μ N rows)."""
        return self._mu

    @mu.setter
    def mu(self, value: np.ndarray) -> None:
        value = self._mu = _read_only(value)
        if self._ff is not None:  # the μ N rows of Z; a new array, as a copy.copy of the model shares Z
            m = self.m
            Z = self._Z.copy()
            Z[3 * m : 4 * m] = value[:, None] * Z[2 * m : 3 * m]
            self._Z = Z

    def _setup_free_flyer(self, body) -> None:
        """The free-flyer KKT of :meth:`compute`: rows A_ff = [A_b on ν's columns; e_vz; e_ωx; e_ωy], Z.

        The generalised constraint force A_ffᵀ λ is the residual r = ID - τ_b; its base rows are the contact
        wrench (F, M) in the platform axes about the platform origin, and its planar rows the r whose
        per-contact split is W r: so [longitudinal; lateral] = W A_ff[:, cols]ᵀ λ, the wrench
        A_ff[:, :6]ᵀ λ and the normal forces G⁺ H of that wrench, all in one product Z λ.
        """
        n = self.n
        ff = free_flyer_body_model(self.robot)
        cols = planar_columns(n)
        k = body.A.shape[0]
        A = np.zeros((k + 3, n + 3))
        A[:k, cols] = body.A
        A[k, 2] = A[k + 1, 3] = A[k + 2, 4] = 1.0  # v_z = ω_x = ω_y = 0 (base frame)
        wrench = A[:, :6].T
        normal = self._GpH @ wrench
        self._Z = np.ascontiguousarray(np.vstack([self._W @ A[:, cols].T, normal, self._mu[:, None] * normal, wrench]))
        self._ff, self._ff_data, self._ff_cols = ff, ff.createData(), cols
        self._ff_A = np.asfortranarray(A)  # Pinocchio takes Eigen's column-major layout without a copy
        self._ff_gamma = np.zeros(k + 3)  # fixed wheels: no drift; the flat-motion rows: none either
        self._ff_q = pin.neutral(ff)  # the base at the identity pose: results in the platform frame
        self._ff_nu = np.zeros(n + 3)
        self._ff_tau = np.zeros(n + 3)
        # v without base rates and no base inputs (robot._plain): ν_ff = Ñ_ff v, τ_ff = E_ff τ without friction
        self._ff_plain = bool(getattr(self.robot, "_plain", False))
        self._ff_N0 = np.zeros((n + 3, body.N0.shape[1]))
        self._ff_N0[cols] = body.N0
        self._ff_E = cols[self.robot.input_indices]
        if np.array_equal(self._ff_E, np.arange(self._ff_E[0], self._ff_E[-1] + 1)):
            self._ff_E = slice(int(self._ff_E[0]), int(self._ff_E[-1]) + 1)  # a slice: cheaper to write
        self._ff_tau_E = np.zeros(n + 3)
        #: Whether :meth:`compute` takes the compiled kernel after the KKT solve (else the NumPy code).
        self._kernel = KERNELS_AVAILABLE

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

    def free_flyer_solve(self, q, v, tau, c: float, s: float):
        """(μ, ν_ff, data) of the KKT solve on the free-flyer body model at (q, v, τ) (bolted contacts only).

        Args:
            q: Minimal coordinates, shape (n,); ``c``, ``s``: cos and sin of its heading.
            v: Reduced velocity, shape (nv,).
            tau: Inputs, shape (nu,) [N·m, N].

        Returns:
            μ = Pᵀ v, shape (nv,) (``v`` itself where v holds no base rates); ν_ff, shape (n + 3,) [m/s, rad/s]
            (a new array, or the work buffer ``_ff_nu`` overwritten by the next
            call), and the model's data: ``data.ddq`` holds ν'_ff (its planar columns :attr:`_ff_cols` are the
            body model's ν') and ``data.lambda_c`` the multipliers [N, N·m], on which :attr:`_Z` gives every
            ground force (longitudinal, lateral, normal, μ N [N]; F [N], M [N·m] in the platform frame).
        """
        robot = self.robot
        ff, fdata = self._ff, self._ff_data
        q_ff = self._ff_q
        q_ff[7:] = q[3:]
        if self._ff_plain and not robot._has_friction:  # ν = Ñ v, τ_b = E τ: inline (called per sample)
            mu = v
            nu_ff = self._ff_N0.dot(v)
            tau_ff = self._ff_tau_E  # zero but on the input rows
            tau_ff[self._ff_E] = tau
        else:
            mu, nu, tau_b = robot._body_inputs(q, v, tau, c, s)
            nu_ff, tau_ff = self._ff_nu, self._ff_tau
            nu_ff[self._ff_cols] = nu
            tau_ff[self._ff_cols] = tau_b
        pin.crba(ff, fdata, q_ff)  # with the bias forces: cheaper than forwardDynamics' computeAllTerms
        pin.nonLinearEffects(ff, fdata, q_ff, nu_ff)
        pin.forwardDynamics(ff, fdata, tau_ff, self._ff_A, self._ff_gamma)
        return mu, nu_ff, fdata

    def compute(self, q, v, tau, vdot=None) -> GroundForces:  # noqa: PLR0915 (one state, inline)
        """The ground forces at (q, v) under inputs τ (and their accelerations v', if known), checked arrays."""
        robot = self.robot
        x, y, phi = q[:3].tolist()
        c, s = math.cos(phi), math.sin(phi)
        h = self.floor
        if vdot is None and self._ff is not None:
            # one KKT solve on the free-flyer body model (mm_dyn.contact.free_flyer): the multipliers of the
            # wheel rows and of the flat-motion rows are the floor's wrench; every force is Z λ (module doc)
            fdata = self.free_flyer_solve(q, v, tau, c, s)[2]
            m = self.m
            if self._kernel:  # the lines below in one compiled call (mm_dyn.contact.kernels)
                o, util, w, finite = ground_from_multipliers(self._Z, fdata.lambda_c, x, y, c, s, h, m)
                if not finite:  # NaN or inf in an argument reach F_z or the ZMP: name it
                    robot._check_q(q), robot._check_v(v), robot._check_tau(tau)
                # the frozen dataclass's fields set at once, as _result does (inline: called per sample)
                out = object.__new__(GroundForces)
                out.__dict__.update(
                    names=self.names,
                    kinds=self.kinds,
                    normal=o[2 * m : 3 * m],
                    longitudinal=o[:m],
                    lateral=o[m : 2 * m],
                    friction_coefficient=self._mu,
                    utilisation=util,
                    wrench_and_zmp=w,
                    _state=(self, q, x, y, c, s),
                )
                return out
            o = self._Z.dot(fdata.lambda_c)  # (longitudinal, lateral, normal, μ N, F, M): see _setup_free_flyer
            fx, fy, fz, mx, my, mz = o[4 * m :].tolist()  # (F, M) in the platform axes, about (x, y, 0)
            mpx, mpy = mx + h * fy, my - h * fx  # about the floor point below the platform origin
            zx, zy = -mpy / fz, mpx / fz
            zx, zy = x + c * zx - s * zy, y + s * zx + c * zy
            if not math.isfinite(fz + zx + zy):  # NaN or inf in an argument reach F_z or the ZMP: name it
                robot._check_q(q), robot._check_v(v), robot._check_tau(tau)
            longitudinal, lateral, normal = o[:m], o[m : 2 * m], o[2 * m : 3 * m]
            util = np.hypot(longitudinal, lateral)
            if min(normal.tolist()) > 0.0:
                util /= o[3 * m : 4 * m]
            else:
                util = self._utilisation(util, normal)
            # force, moment (about the world origin: + (x, y, 0) × F) and ZMP in the world, one array
            fx, fy = c * fx - s * fy, s * fx + c * fy
            mx, my = c * mx - s * my, s * mx + c * my
            w = np.array((fx, fy, fz, mx + y * fz, my - x * fz, mz + x * fy - y * fx, zx, zy, h))
            return self._result(normal, longitudinal, lateral, util, w, (self, q, x, y, c, s))
        else:
            model, data = self.model, self.data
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
            util = self._utilisation(t_norm, normal)
        if not math.isfinite(fz + zmp[0] + zmp[1]):  # NaN or inf in an argument reach F_z or the ZMP: name it
            robot._check_q(q), robot._check_v(v), robot._check_tau(tau)
        w = np.array((fx, fy, fz, mx, my, mz, *zmp))
        return self._result(normal, longitudinal, lateral, util, w, (self, q, x, y, c, s))

    def _utilisation(self, t_norm: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """|f_t| / (μ N) where some N ≤ 0: inf where such a contact carries traction, 0 where it carries none."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(t_norm > 0.0, t_norm / (self.mu * np.maximum(normal, 0.0)), 0.0)

    def _result(self, normal, longitudinal, lateral, util, wrench_and_zmp, state) -> GroundForces:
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
            wrench_and_zmp=wrench_and_zmp,
            _state=state,
        )
        return out
