"""The full model's forward dynamics in the platform frame, by Pinocchio's constrained (KKT) solve.

The body model (:func:`body_frame_model`) is the same tree with a planar base
joint, whose velocity ν = (x'_b, y'_b, φ', the joint speeds) holds the base
rates in the platform frame. There the wheels' constraint does not depend on
the heading, ν = Ñ(β) μ with μ = v (v's base part, if any, rotated into the
platform frame), and Ñ(β) depends on the caster swivel angles β alone (constant
without casters; :mod:`mm_dyn.caster_basis`). Written on the coordinate
partition of q' (dependent rows d, independent rows i, Ñ_i = I):

.. math::
    A(\\beta)\\,\\nu = 0, \\quad A = E_d^T - \\tilde N_d(\\beta)\\, E_i^T, \\quad
    A\\,\\dot\\nu = \\tilde N_d'\\,\\mu

and the dynamics of the body model with the constraint forces Aᵀλ is the KKT system

.. math::
    \\begin{bmatrix} M_b & A^T \\\\ A & 0 \\end{bmatrix}
    \\begin{bmatrix} \\dot\\nu \\\\ -\\lambda \\end{bmatrix} =
    \\begin{bmatrix} E\\tau - D\\nu - h_b(q_b, \\nu) \\\\ \\tilde N_d'\\mu \\end{bmatrix},
    \\qquad \\dot\\mu = \\dot\\nu_i

which :func:`pinocchio.forwardDynamics` solves in C++ after one CRBA and one
RNEA (Cholesky of M_b, then of A M_b⁻¹ Aᵀ). It is the reduced model
K μ' = Ñᵀ(E τ - D ν - h_b - M_b Ñ'μ) of Eq. (11) solved another way: both give
the same μ' (checked in the tests against the reduced form and against the
Lagrange-multiplier form written from each wheel's contact geometry).

**Omnidirectional platforms** (every platform rate independent: omni, Swedish and mecanum
wheels, no casters) need no constraint solve at all when each wheel is a leaf of the
tree, axisymmetric about its axle with its centre of mass on it. The wheel's spin then
changes no mass distribution: its only share of the kinetic energy is ½ I_a θ'², with
θ' = g_wᵀ μ_p (g_w its row of Ñ_d, μ_p the platform rates), so

.. math:: T = T_{\\text{wheels welded}}(q, \\mu) + \\tfrac12\\,\\mu_p^T G\\,\\mu_p, \\qquad
          G = \\textstyle\\sum_w (I_{a,w} + \\text{armature}_w)\\, g_w g_w^T

where the spin adds no velocity-dependent force on the platform rates (its gyroscopic
moment is horizontal, taken by the ground). With the generalised forces Ñᵀ(E τ - D ν),
μ' is :func:`pinocchio.aba` on the tree with the wheels welded to the platform and G as
the platform joint's armature (an inertia without bias forces, unlike a body's). That is
possible when G is diagonal, as for symmetric wheel layouts (three omni wheels at 120°, a
mecanum X); other layouts keep the
KKT solve. Checked against it and against the reduced form in the tests.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from . import body_frame_kernels as kernels
from .caster_basis import CasterGeometry


def tree_on_base(model: pin.Model, base_joint: pin.JointModel, suffix: str, base_name: str) -> pin.Model:
    """The tree of ``model`` above its planar base (joints 1-3) on the joint ``base_joint`` instead.

    The platform body's inertia (joints 1-3's bodies) goes on the new base joint; continuous joints become
    1-DOF revolute joints about the same axis, so every other joint has one configuration coordinate.
    Used for the platform-frame model (``JointModelPlanar``) and the ground-contact terms' free-flyer
    model (``JointModelFreeFlyer``); the caller sets the armature of its velocity layout.
    """
    out = pin.Model()
    out.name = model.name + suffix
    out.gravity = model.gravity
    base = out.addJoint(0, base_joint, pin.SE3.Identity(), base_name)
    out.appendBodyToJoint(base, model.inertias[1] + model.inertias[2] + model.inertias[3], pin.SE3.Identity())
    for jid in range(4, model.njoints):
        jm = model.joints[jid]
        if jm.nq == 2:
            jd = jm.createData()
            jm.calc(jd, np.array([1.0, 0.0]))
            axis = np.asarray(jd.S).reshape(6, -1)[3:, 0]
            jm = pin.JointModelRevoluteUnaligned(axis / np.linalg.norm(axis))
        parent = model.parents[jid]
        new_parent = base if parent <= 3 else parent - 2
        nid = out.addJoint(new_parent, jm, model.jointPlacements[jid], model.names[jid])
        out.appendBodyToJoint(nid, model.inertias[jid], pin.SE3.Identity())
    return out


def body_frame_model(model: pin.Model) -> pin.Model:
    """The same tree with a ``JointModelPlanar`` base and continuous joints as 1-DOF revolute joints.

    Its velocity is nu = (platform-frame x', y', phi', the other joint speeds): with
    q' = T(phi) nu, its CRBA gives M_b = Tᵀ M T and its RNEA at zero acceleration
    gives h_b = Tᵀ (M T' nu + C q' + g). Its configuration is (x, y, cos phi, sin phi,
    joint angles) with no (cos, sin) pair for the other joints.
    """
    out = tree_on_base(model, pin.JointModelPlanar(), "_body", "platform_planar")
    out.armature = np.array(model.armature, dtype=float)  # same velocity layout (nv = n)
    return out


def _as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """A slice for consecutive indices (a view, cheaper than fancy indexing), else the indices."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


#: Relative tolerance of the wheel-folding conditions (axisymmetric wheel, planar-body G).
FOLD_TOLERANCE = 1e-10


def _folded_wheels(model: pin.Model, N0: np.ndarray, independent: np.ndarray, dependent: np.ndarray):
    """The body model with the wheels welded to the platform and their spin inertia G as armature (module doc).

    Returns:
        The folded model, whose coordinates are those of ``independent`` (the platform rates and
        the joints it keeps), or ``None`` where the conditions fail (a platform rate depends on
        others, a dependent coordinate is not a wheel spinning about its own axis of symmetry at
        a leaf of the tree, or G is not diagonal).
    """
    if not {0, 1, 2} <= set(independent.tolist()) or not len(dependent):
        return None
    joint_of = {model.idx_vs[j]: j for j in range(2, model.njoints)}  # 1-DOF joints after the planar base
    G = np.zeros((3, 3))
    for i in dependent.tolist():
        jid = joint_of.get(i)
        row = N0[i]
        if jid is None or model.parents[jid] != 1 or np.any(row[3:]) or any(p == jid for p in model.parents):
            return None
        jm = model.joints[jid]
        jd = jm.createData()
        jm.calc(jd, np.zeros(jm.nq))
        S = np.asarray(jd.S).reshape(6, -1)
        if S.shape[1] != 1 or np.any(S[:3, 0]):
            return None  # not a revolute joint
        a = S[3:, 0] / np.linalg.norm(S[3:, 0])
        inertia = model.inertias[jid]
        c, Ic = inertia.lever, inertia.inertia
        i_axis = float(a @ Ic @ a)
        i_perp = 0.5 * (np.trace(Ic) - i_axis)
        symmetric = Ic - (i_axis * np.outer(a, a) + i_perp * (np.eye(3) - np.outer(a, a)))
        if np.abs(symmetric).max() > FOLD_TOLERANCE * (np.abs(Ic).max() + 1e-300):
            return None
        if np.linalg.norm(c - (c @ a) * a) > FOLD_TOLERANCE * (1.0 + np.linalg.norm(c)):
            return None
        g = row[:3]
        G += (i_axis + float(model.armature[i])) * np.outer(g, g)
    spin = np.diag(G).copy()
    if np.abs(G - np.diag(spin)).max() > FOLD_TOLERANCE * (spin.max() + 1e-300):
        return None  # an asymmetric layout: G couples the platform rates
    # the tree without the wheels, each welded to the platform at θ = 0 (axisymmetric: any θ is the same)
    wheels = {joint_of[i] for i in dependent.tolist()}
    platform = model.inertias[1]
    for jid in sorted(wheels):
        platform = platform + model.jointPlacements[jid].act(model.inertias[jid])
    folded = pin.Model()
    folded.name = model.name + "_folded"
    folded.gravity = model.gravity
    new_id = {0: 0, 1: folded.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), model.names[1])}
    folded.appendBodyToJoint(1, platform, pin.SE3.Identity())
    for jid in range(2, model.njoints):
        if jid in wheels:
            continue
        new_id[jid] = folded.addJoint(
            new_id[model.parents[jid]], model.joints[jid], model.jointPlacements[jid], model.names[jid]
        )
        folded.appendBodyToJoint(new_id[jid], model.inertias[jid], pin.SE3.Identity())
    armature = np.asarray(model.armature, dtype=float)[independent]
    armature[:3] += spin  # the wheels' spin: inertia on the platform rates, with no bias force (module doc)
    folded.armature = armature
    return folded


class BodyFrameDynamics:
    """μ' of the full model from Pinocchio's KKT solve on the body model (see the module docstring).

    Args:
        model: The body model (:func:`body_frame_model`), nq_b = n + 1, nv_b = n.
        N0: Ñ at β = 0, shape (n, nv) (its caster rows are recomputed per call).
        independent: Indices i of v's coordinates in q', shape (nv,).
        dependent: The other indices d, shape (n - nv,).
        casters: Each caster's :class:`~mm_dyn.caster_basis.CasterGeometry` (empty without).
        input_rows: Rows of τ_b that the inputs act on (E), shape (nu,), for :meth:`forward`.

    Attributes:
        kernels: Whether :meth:`forward` (one compiled kernel, :mod:`mm_dyn.body_frame_kernels`)
            applies: with casters where numba is available (:data:`mm_dyn._jit.KERNELS_AVAILABLE`).
    """

    def __init__(
        self,
        model: pin.Model,
        N0: np.ndarray,
        independent: np.ndarray,
        dependent: np.ndarray,
        casters: tuple[CasterGeometry, ...] = (),
        input_rows: np.ndarray | None = None,
    ) -> None:
        n = N0.shape[0]
        self.model = model
        self.data = model.createData()
        self.N0 = np.ascontiguousarray(N0)
        self.N0T = np.ascontiguousarray(N0.T)
        self.neg_N0T = -self.N0T
        self.neg_N0 = -self.N0
        self.independent = _as_slice(np.asarray(independent, dtype=int))
        dependent = np.asarray(dependent, dtype=int)
        dep_slice = _as_slice(dependent)
        self._blocks = None
        # Ñ = (Ñ_d; I) by blocks, for the derivatives of large trees (TIAGo): fewer flops than with Ñ whole
        if n > 24 and isinstance(self.independent, slice) and isinstance(dep_slice, slice):
            self._blocks = (self.independent, dep_slice, np.ascontiguousarray(N0[dep_slice]))
        self.casters = tuple(casters)
        caster_rows = np.array([i for g in self.casters for i in (g.swivel_index, g.wheel_index)], dtype=int)
        # rows of A: every dependent coordinate, the casters' last (their block is rewritten per call)
        dependent = np.concatenate([np.setdiff1d(dependent, caster_rows), caster_rows]).astype(int)
        A = np.zeros((len(dependent), n))
        A[np.arange(len(dependent)), dependent] = 1.0
        A[:, independent] -= N0[dependent]
        k2 = len(caster_rows)
        if k2:
            # a caster's rows: ν_c - G_c(β) ν_b = 0, with G_c in the base columns (written per call)
            A[-k2:] = 0.0
            A[np.arange(len(dependent) - k2, len(dependent)), caster_rows] = 1.0
        # Fortran order: Pinocchio takes Eigen's column-major layout without a transposed copy.
        self.A = np.asfortranarray(A)
        self.gamma = np.zeros(len(dependent))  # constraint drift, A ν' + γ = 0
        self.qb = np.empty(model.nq)  # (x, y, cos phi, sin phi, the joint angles)
        self._q_rest = np.r_[0, 1, 3:n]
        self._qb_rest = np.r_[0, 1, 4 : n + 1]
        #: The coordinates of q that v holds (the folded tree's, where the wheels fold), shape (nv,).
        self.kept = kept = np.asarray(independent, dtype=int)
        #: The tree with the wheels welded (module doc; ``None`` where they do not fold), on ``kept``.
        self.folded = None if self.casters else _folded_wheels(model, N0, kept, dependent)
        if self.folded is not None:
            self._fold_data = self.folded.createData()
            self._fold_q = np.empty(self.folded.nq)  # (x, y, cos phi, sin phi, the kept joint angles)
            self._fold_q_rest = np.r_[0, 1, kept[3:]]
            self._fold_qf_rest = np.r_[0, 1, 4 : len(kept) + 1]
            self._fold_lower = np.tril_indices(len(kept), -1)  # to mirror CRBA's upper triangle
        if k2:
            # Ñ's rows of caster c are G_c(β_c) ν_b with G_c affine in (cos β_c, sin β_c)
            # (CasterGeometry.affine, with σ folded in): vec G = W t(β), ∂(vec G)/∂β = W t'(β),
            # t = (1, cos β, sin β) and t' = (0, -sin β, cos β) per row, every caster at once.
            parts = [g.affine() for g in self.casters]
            rows_of = np.repeat(np.arange(len(parts)), 2)
            W = np.zeros((k2, 3, 1 + 2 * k2))
            for r, c in enumerate(rows_of):
                G0, Gc, Gs = parts[c]
                W[r, :, 0] = G0[r % 2]
                W[r, :, 1 + r] = Gc[r % 2]
                W[r, :, 1 + k2 + r] = self.casters[c].sign * Gs[r % 2]  # sin(σβ) = σ sin β
            # one product for both: [vec G; -vec ∂G/∂β] = W2 (1, cos β, sin β, sin β, cos β)
            W = W.reshape(3 * k2, 1 + 2 * k2)
            W2 = np.zeros((6 * k2, 1 + 4 * k2))
            W2[: 3 * k2, : 1 + 2 * k2] = W
            W2[3 * k2 :, 1 + 2 * k2 : 1 + 3 * k2] = W[:, 1 : 1 + k2]  # -(-sin β) Gc
            W2[3 * k2 :, 1 + 3 * k2 :] = -W[:, 1 + k2 :]  # -(cos β) Gs
            self._W2 = W2
            self._one = np.ones(1)
            self._swivel2 = np.repeat([g.swivel_index for g in self.casters], 2)
            self._caster_rows = _as_slice(caster_rows)
            self._caster_A = slice(len(dependent) - k2, len(dependent))
            self._k2 = k2
            self._swivel_of_row = np.repeat(np.arange(0, k2, 2), 2)  # β'_c = ν[swivel_c] = (G ν_b)[2c]
        self.kernels = False
        if k2 and input_rows is not None:
            a_rows = np.arange(len(dependent) - k2, len(dependent))
            self._kdata, self._kidx, buf = kernels.caster_layout(
                self.N0, W.reshape(k2, 3, -1), caster_rows, self._swivel2, a_rows, input_rows, len(dependent)
            )
            buf.A[:] = self.A  # the constant rows (the kernel writes the casters' base columns)
            self._kbuf = buf
            self.kernels = kernels.KERNELS_AVAILABLE

    def forward(self, q: np.ndarray, mu: np.ndarray, tau: np.ndarray, neg_damping: np.ndarray) -> np.ndarray:
        """μ' = ν'[independent] with casters, by one kernel and Pinocchio's KKT solve, shape (nv,).

        The same as :meth:`velocity`, τ_b = E τ - D ν and :meth:`mu_acceleration` (to rounding);
        ν stays in ``self._kbuf.nu`` until the next call.

        Args:
            q: Minimal coordinates, shape (n,).
            mu: μ, v in the platform frame (v itself where v holds no base rates), shape (nv,).
            tau: Inputs, shape (nu,) [N·m, N].
            neg_damping: -D, the viscous coefficients negated, shape (n,).
        """
        buf = self._kbuf
        kernels.caster_forward(q, mu, tau, neg_damping, self._kdata, self._kidx, buf.work)
        model, data, qb = self.model, self.data, buf.qb
        pin.crba(model, data, qb)
        pin.nonLinearEffects(model, data, qb, buf.nu)
        return pin.forwardDynamics(model, data, buf.tau_b, buf.A, buf.gamma)[self.independent]

    def body_configuration(self, q: np.ndarray, c: float, s: float) -> np.ndarray:
        """q_b = (x, y, cos phi, sin phi, q[3:]), shape (n + 1,) (a work buffer, overwritten per call)."""
        qb = self.qb
        qb[self._qb_rest] = q[self._q_rest]  # two index arrays: cheaper than a slice and two scalars
        qb[2] = c
        qb[3] = s
        return qb

    def folded_configuration(self, q: np.ndarray, c: float, s: float) -> np.ndarray:
        """q_f = (x, y, cos phi, sin phi, the kept joints) of :attr:`folded` (a work buffer, overwritten per call)."""
        qf = self._fold_q
        qf[self._fold_qf_rest] = q[self._fold_q_rest]
        qf[2] = c
        qf[3] = s
        return qf

    def velocity(self, q: np.ndarray, mu: np.ndarray) -> np.ndarray:
        """ν = Ñ(β) μ, shape (n,); with casters it also writes A(β) and γ for :meth:`acceleration`."""
        nu = self.N0.dot(mu)  # ndarray.dot: a third of the overhead of `@` on small arrays
        if self.casters:
            k2 = self._k2
            beta = q[self._swivel2]
            cos, sin = np.cos(beta), np.sin(beta)
            GdG = self._W2.dot(np.concatenate((self._one, cos, sin, sin, cos)))
            GdG = GdG.reshape(2 * k2, 3)  # rows of G, then of -∂G/∂β
            both = GdG.dot(nu[:3])  # G ν_b (the swivel and wheel rates), then -∂G/∂β ν_b: one product
            Gn = both[:k2]
            nu[self._caster_rows] = Gn
            rows = self._caster_A
            np.negative(GdG[:k2], out=self.A[rows, :3])  # A's caster rows: ν_c - G ν_b
            # γ = -Ñ'_d μ = -β' ∂G/∂β ν_b
            np.multiply(Gn[self._swivel_of_row], both[k2:], out=self.gamma[rows])
        return nu

    def mu_acceleration(self, q: np.ndarray, c: float, s: float, nu: np.ndarray, tau_b: np.ndarray) -> np.ndarray:
        """μ' = ν'_i, shape (nv,): by ABA on the folded tree where the wheels fold (module doc), else the KKT solve.

        Arguments as for :meth:`acceleration`.
        """
        if self.folded is None:
            return self.acceleration(q, c, s, nu, tau_b)[self.independent]
        qf = self.folded_configuration(q, c, s)
        # generalised forces on μ: Ñᵀ τ_b (virtual power τ_bᵀ ν = τ_bᵀ Ñ μ)
        return pin.aba(self.folded, self._fold_data, qf, nu[self.independent], self.N0T.dot(tau_b))

    def acceleration(self, q: np.ndarray, c: float, s: float, nu: np.ndarray, tau_b: np.ndarray) -> np.ndarray:
        """ν' of the KKT system at (q, ν) under the generalised forces τ_b = E τ - D ν, shape (n,).

        Args:
            q: Minimal coordinates, shape (n,); ``c``, ``s``: cos and sin of its heading.
            nu: ν from :meth:`velocity` at the same q (which writes the caster rows of A and γ).
            tau_b: Generalised forces on the body model, shape (n,).
        """
        if self.folded is not None:  # ν' = Ñ μ' (Ñ constant)
            return self.N0.dot(self.mu_acceleration(q, c, s, nu, tau_b))
        # Pinocchio's CRBA, RNEA and the two Cholesky factorisations (of M_b and of A M_b⁻¹ Aᵀ)
        qb = self.qb
        qb[self._qb_rest] = q[self._q_rest]  # body_configuration(), inline: called per step
        qb[2] = c
        qb[3] = s
        model, data = self.model, self.data
        # CRBA and the bias forces, then the solve: about a fifth cheaper than the one call of
        # pin.forwardDynamics(model, data, qb, nu, ...), whose computeAllTerms does more (Jacobians, CoM)
        pin.crba(model, data, qb)
        pin.nonLinearEffects(model, data, qb, nu)
        return pin.forwardDynamics(model, data, tau_b, self.A, self.gamma)
