"""Stability terms of the optimal-control problem: ZMP in the support polygon, friction, wheel loads.

The terms see the ground forces of :meth:`~mm_dyn.MobileManipulator.ground_forces` at a node
(x, τ) and penalise, as one-sided quadratic barriers ½ w Σ min(g_i, 0)² (zero where the
inequality g_i ≥ 0 holds; Gauss-Newton derivatives as for the other terms):

- :class:`ZMPMarginCost`: g_i = s_i(zmp) - margin for each support-polygon edge i, with s_i the
  signed distance of the ZMP to the edge's line (inward positive) [m];
- :class:`FrictionCost`: g_j = μ_j N_j - |f_t,j| for each wheel (utilisation ≤ 1) [N];
- :class:`MinNormalForceCost`: g_j = N_j - N_min for each contact [N].

Derivatives, analytically. In the platform frame every ground quantity depends on the body
velocities ν = Ñ μ, their rates ν' and the joint angles only (gravity is vertical): it is a
linear function of the generalised forces of a free-flyer copy of the body model,
τ_ff = RNEA_ff(q_ff, ν_ff, ν'_ff) with the base at the identity pose (its first six entries are
the wrench the floor must supply, in the platform frame). Pinocchio's RNEA derivatives give
∂τ_ff/∂(q, ν, ν'); the chain rule through ν' = Ñ (Pᵀ v' + (Pᵀ)' v) and the full model's
∂v'/∂(q, v, τ) (:meth:`~mm_dyn.MobileManipulator.forward_dynamics_derivatives`) gives the rest.
Contacts must be bolted to the platform (no casters yet).

Cost. In an integrated action model (full model, no input offset) a node's calc is one KKT
solve on the free-flyer body model (:meth:`GroundTerms.dynamics`): its accelerations are the
node's x' and its multipliers every ground value (:mod:`mm_dyn.contact.free_flyer`), and the
model's stability terms are valued together from them (:mod:`mm_dyn.optimal_control.ground_costs`).
In calcDiff the model hands its v' derivatives over (:meth:`GroundTerms.hold`); the terms'
derivatives (one ``computeRNEADerivatives``) are computed only at a node where some inequality
is active, whose rows alone enter ℓ_x, ℓ_u and the Gauss-Newton Hessians. An input offset (an
external force's input-space equivalent) is refused: the ground forces do not take external forces.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..contact.free_flyer import free_flyer_body_model
from ..exceptions import InvalidArgumentError, PlatformError
from .costs import CostTerm


class GroundTerms:
    """The ground quantities at a node and their derivatives (shared by the stability terms of one robot).

    Quantities: g = (F_z, M_x, M_y) of the contact wrench about the floor point below the
    platform origin, in the platform frame [N, N·m]; the per-contact longitudinal and lateral
    forces (2m,) [N]; the normal forces N = G⁺ g (m,) [N]; the ZMP in the platform frame (2,) [m].
    """

    def __init__(self, robot) -> None:
        gm = robot._ground()
        if not gm.fixed or gm._body is None:
            raise PlatformError(
                f"the stability terms need every contact bolted to the platform (robot {robot.name!r} has casters, "
                "whose swivelling moves the support polygon): not available yet; use ground_forces to check a run"
            )
        self.robot = robot
        self.gm = gm
        self.model = free_flyer_body_model(robot)
        self.data = self.model.createData()
        n = robot.n
        self.n = n
        self.N0 = gm._body.N0  # ν = Ñ μ (constant without casters)
        self.base_in_v = robot._base_in_v
        # rows of τ_ff that are the planar body model's generalised forces (x_b, y_b, phi, joints)
        self.planar_rows = np.r_[0, 1, 5, 6 : n + 3]
        self.ff_cols = self.planar_rows  # ν -> ν_ff embedding: the same indices
        self.E_rows = robot.input_indices
        self.h = gm.floor
        m = gm.m
        self.m = m
        self._key = None
        self._value = None
        self._offered = None
        self._pending = None
        # work buffers of the values' RNEA (the free-flyer base at the identity pose)
        self._qf = np.zeros(self.model.nq)
        self._qf[6] = 1.0
        self._vf = np.zeros(n + 3)
        self._af = np.zeros(n + 3)
        # per contact: traction or not; polygon in the platform frame
        self.traction = np.array([c.n_traction > 0 for c in gm.contacts])
        if gm._ff is not None:  # μ' = ν'_i in the free-flyer body model's ν'
            self._mu_cols = gm._ff_cols[gm._body.independent]
        self._xdot = np.zeros(n + robot.nv)  # dynamics()' work buffer
        self.all_traction = bool(self.traction.all())
        verts = gm._points_b[gm._hull, :2]
        d = np.roll(verts, -1, axis=0) - verts
        d /= np.linalg.norm(d, axis=1)[:, None]
        self.vertices = verts
        self.inward = np.column_stack([-d[:, 1], d[:, 0]])
        self.inward_offset = np.einsum("ij,ij->i", self.inward, verts)  # n_i · v_i

    def offer(self, q, v, u, vdot=None, derivatives=None) -> None:
        """Hand over the action model's v' (and its :class:`~mm_dyn.ForwardDynamicsDerivatives`) at (q, v, u).

        The node's action model has already computed them (the full model's dynamics at the same
        inputs); :meth:`evaluate` at the same (q, v, u) reuses them instead of recomputing.
        """
        self._offered = ((q.tobytes(), v.tobytes(), u.tobytes()), vdot, derivatives)

    def dynamics(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """x' = (q', v') of the full model at (q, v, u), shape (n + nv,); the values of :meth:`evaluate` kept.

        One KKT solve on the free-flyer body model (:meth:`~mm_dyn.contact.forces.GroundModel.free_flyer_solve`)
        gives ν' and the multipliers, whose image Z λ holds every ground value: the action model's
        dynamics and the terms' values at the cost of the dynamics alone (no RNEA of the values).
        The result is a work buffer, overwritten by the next call.
        """
        gm = self.gm
        phi = float(q[2])
        c, s = math.cos(phi), math.sin(phi)
        mu, nu_ff, fdata = gm.free_flyer_solve(q, v, u, c, s)
        n = self.n
        xdot = self._xdot
        xdot[:n] = nu_ff[gm._ff_cols]  # ν, then its base rates in the world
        b0, b1 = xdot[:2].tolist()
        xdot[0], xdot[1] = c * b0 - s * b1, s * b0 + c * b1
        mudot = fdata.ddq[self._mu_cols]  # μ' = ν'_i
        if self.base_in_v:  # v' = P μ' + P' μ with μ = Pᵀ v
            mudot = self.robot._vdot_from_mudot(mu, mudot, c, s)
        xdot[n:] = mudot
        # (longitudinal, lateral, normal, μ N, F, M) in the platform frame; the named values on demand (values())
        values = {"o": gm._Z.dot(fdata.lambda_c)}
        # the node's cost values follow at once, with these very arrays: matched by identity (held, so not
        # reused) until the action model's calc ends (:meth:`release`)
        self._pending = (q, v, u, values)
        return xdot

    def values(self, q: np.ndarray, v: np.ndarray, u: np.ndarray, named: bool = True) -> dict:
        """The values of :meth:`evaluate` at (q, v, u) (those of :meth:`dynamics` within the same node's calc).

        With ``named=False`` those of :meth:`dynamics` may hold o = Z λ alone (``"o"``).
        """
        p = self._pending
        if p is not None and q is p[0] and v is p[1] and u is p[2]:
            values = p[3]
            return values if not named or "zmp" in values else self._named(values)
        return self.evaluate(q, v, u, derivatives=False)[0]

    def _named(self, values: dict) -> dict:
        """``values`` (from :meth:`dynamics`: o = Z λ alone) with g, ll, normal and zmp added, in place."""
        o = values["o"]
        m, h = self.m, self.h
        fx, fy, fz, mx, my, _ = o[4 * m :].tolist()
        mpx, mpy = mx + h * fy, my - h * fx
        # F_z = 0 only at a diverged trial state of a line search: a NaN ZMP, whose cost the solver rejects
        values["zmp"] = np.array((-mpy / fz, mpx / fz)) if fz else np.full(2, np.nan)
        values.update(g=np.array((fz, mpx, mpy)), ll=o[: 2 * m], normal=o[2 * m : 3 * m])
        return values

    def hold(self, q: np.ndarray, v: np.ndarray, u: np.ndarray, key, derivatives=None, values=None) -> None:
        """Start of a node's calcDiff: :meth:`values` returns those at (q, v, u) for these very arrays.

        Args:
            q, v, u: The node.
            key: (q, v, u) as bytes.
            derivatives: The action model's :class:`~mm_dyn.ForwardDynamicsDerivatives` there, as :meth:`offer`.
            values: The node's values if known (from :meth:`dynamics` in the node's calc at the same point).
        """
        if derivatives is not None:
            self._offered = (key, derivatives.vdot, derivatives)
        if values is None:
            values = self.evaluate(q, v, u, derivatives=False)[0]
        self._pending = (q, v, u, values)

    def release(self) -> None:
        """End of the node's calc or calcDiff: :meth:`values` compares arrays by content again."""
        self._pending = None

    def _from_action(self, key):
        off = self._offered
        if off is not None and off[0] == key:
            return off[1], off[2]
        return None, None

    def evaluate(self, q: np.ndarray, v: np.ndarray, u: np.ndarray, derivatives: bool = True):
        """(values, jacobians) with values = dict(g, ll, normal, zmp) and each Jacobian (rows, n + nv + nu).

        With ``derivatives=False`` (a cost's value, as in the line search): the values and None,
        from v' and one RNEA.
        """
        key = (q.tobytes(), v.tobytes(), u.tobytes())
        if key == self._key and (self._value[1] is not None or not derivatives):
            return self._value
        robot = self.robot
        n, nv, nu = robot.n, robot.nv, robot.nu
        vdot, fdd = self._from_action(key)
        if derivatives:
            if fdd is None:
                fdd = robot.forward_dynamics_derivatives(q, v, u)
            vdot = fdd.vdot
        elif vdot is None:
            vdot = fdd.vdot if fdd is not None else robot.forward_dynamics(q, v, u)
        phi = float(q[2])
        c, s = math.cos(phi), math.sin(phi)
        if not derivatives:
            self._key, self._value = key, (self._values(q, v, u, vdot, c, s), None)
            return self._value
        # μ = Pᵀ v, μ' = Pᵀ v' + (Pᵀ)' v, with their derivatives in (q, v, τ): columns [q | v | τ]
        ncol = n + nv + nu
        mu, mudot = v.copy(), np.array(vdot, dtype=float)
        if derivatives:
            dmu = np.zeros((nv, ncol))
            dmu[:, n : n + nv] = np.eye(nv)
            dmudot = np.zeros((nv, ncol))
            dmudot[:, :n] = fdd.dvdot_dq
            dmudot[:, n : n + nv] = fdd.dvdot_dv
            dmudot[:, n + nv :] = fdd.dvdot_dtau
        if self.base_in_v:
            R = np.array([[c, s], [-s, c]])  # Pᵀ on the base rates
            dR = np.array([[-s, c], [-c, -s]])  # ∂Pᵀ/∂phi
            w = float(v[2])
            mu[:2] = R @ v[:2]
            mudot[:2] = R @ vdot[:2] + w * (dR @ v[:2])
            if derivatives:
                dmu[:2] = R @ dmu[:2]
                dmu[:2, 2] += dR @ v[:2]
                dmd = R @ dmudot[:2]
                dmd[:, 2] += dR @ vdot[:2] + w * (np.array([[-c, -s], [s, -c]]) @ v[:2])
                dmd[:, n : n + 2] += w * dR
                dmd[:, n + 2] += dR @ v[:2]
                dmudot[:2] = dmd
        nu_b = self.N0 @ mu
        nudot = self.N0 @ mudot
        # the free-flyer body model at the identity base pose
        nq_ff = self.model.nq
        q_ff = np.zeros(nq_ff)
        q_ff[6] = 1.0
        q_ff[7:] = q[3:]
        v_ff = np.zeros(n + 3)
        a_ff = np.zeros(n + 3)
        v_ff[self.ff_cols] = nu_b
        a_ff[self.ff_cols] = nudot
        model, data = self.model, self.data
        if derivatives:
            dtdq, dtdv, M = pin.computeRNEADerivatives(model, data, q_ff, v_ff, a_ff)
            tau_ff = data.tau.copy()  # computeRNEADerivatives runs the RNEA too
            M = np.triu(M) + np.triu(M, 1).T
            dnu = self.N0 @ dmu
            dnudot = self.N0 @ dmudot
            # dτ_ff/d(q, v, τ): joint angles (q[3:] -> ff tangent 6:), ν and ν'
            dtau = dtdv[:, self.ff_cols] @ dnu + M[:, self.ff_cols] @ dnudot
            dtau[:, 3:n] += dtdq[:, 6:]
        else:
            tau_ff = pin.rnea(model, data, q_ff, v_ff, a_ff).copy()
        # the planar rows minus E τ - D ν
        rb = tau_ff[self.planar_rows]
        if robot._has_friction:
            rb = rb + robot.damping * nu_b
        rb[self.E_rows] -= u
        h = self.h
        fx, fy, fz, mx, my = tau_ff[:5]
        g = np.array([fz, mx + h * fy, my - h * fx])
        ll = self.gm._W @ rb
        normal = self.gm._Gp @ g
        zmp = np.array([-g[2] / g[0], g[1] / g[0]])
        values = {"g": g, "ll": ll, "normal": normal, "zmp": zmp}
        jac = None
        if derivatives:
            drb = dtau[self.planar_rows].copy()
            if robot._has_friction:
                drb += robot.damping[:, None] * dnu
            drb[self.E_rows, n + nv + np.arange(nu)] -= 1.0
            dg = np.vstack([dtau[2], dtau[3] + h * dtau[1], dtau[4] - h * dtau[0]])
            dzmp = np.vstack([(-dg[2] - zmp[0] * dg[0]) / g[0], (dg[1] - zmp[1] * dg[0]) / g[0]])
            jac = {"g": dg, "ll": self.gm._W @ drb, "normal": self.gm._Gp @ dg, "zmp": dzmp}
        out = (values, jac)
        self._key, self._value = key, out
        return out

    def _values(self, q, v, u, vdot, c: float, s: float) -> dict:
        """The values of :meth:`evaluate` alone (one RNEA, scalar arithmetic where numpy's overhead dominates)."""
        mu, mudot = v.copy(), np.array(vdot, dtype=float)
        if self.base_in_v:  # μ = Pᵀ v, μ' = Pᵀ v' + (Pᵀ)' v
            x, y, w = v[:3].tolist()
            ax, ay = mudot[:2].tolist()
            mu[0], mu[1] = c * x + s * y, -s * x + c * y
            mudot[0] = c * ax + s * ay + w * (-s * x + c * y)
            mudot[1] = -s * ax + c * ay - w * (c * x + s * y)
        nu_b = self.N0.dot(mu)
        qf, vf, af = self._qf, self._vf, self._af
        qf[7:] = q[3:]
        vf[self.ff_cols] = nu_b
        af[self.ff_cols] = self.N0.dot(mudot)
        tau_ff = pin.rnea(self.model, self.data, qf, vf, af)
        rb = tau_ff[self.planar_rows]  # a copy (index array)
        fx, fy, fz, mx, my = tau_ff[:5].tolist()
        if self.robot._has_friction:
            rb += self.robot.damping * nu_b
        rb[self.E_rows] -= u
        h = self.h
        g = np.array((fz, mx + h * fy, my - h * fx))
        return {
            "g": g,
            "ll": self.gm._W.dot(rb),
            "normal": self.gm._Gp.dot(g),
            "zmp": np.array((-g[2] / fz, g[1] / fz)),
        }


def _all_hold(g: np.ndarray) -> bool:
    """Every g_i ≥ 0 (False where one is NaN: a diverged trial state's cost must come out NaN)."""
    values = g.tolist()
    total = sum(values)
    return total == total and min(values, default=0.0) >= 0.0


class _GroundInequality(CostTerm):
    """½ w Σ_i min(g_i(x, τ), 0)²: one-sided barrier on ground inequalities g ≥ 0 (base class)."""

    #: Attributes whose change must reach the constants kept from them (here and in
    #: :class:`~mm_dyn.optimal_control.ground_costs.GroundCosts`).
    _PARAMETERS = frozenset({"weight", "margin", "minimum"})

    def __setattr__(self, name, value) -> None:
        super().__setattr__(name, value)
        if name in self._PARAMETERS:
            self._forget()
            for owner in self.__dict__.get("_owners", ()):
                owner.stale = True

    def _forget(self) -> None:
        """Drop the constants :meth:`_inequality` keeps from the parameters and the polygon (ZMP offset, μ)."""
        self.__dict__.pop("_offset", None)
        self.__dict__.pop("_mu", None)

    def bind(self, robot) -> None:
        super().bind(robot)
        cached = getattr(robot, "_ground_terms", None)
        if cached is None or cached.gm is not robot._ground():
            cached = GroundTerms(robot)
            robot.__dict__["_ground_terms"] = cached
        self.terms = cached
        self._forget()  # the per-term constants of _inequality came from the previous terms

    def _inequality(self, values, jacobians) -> tuple[np.ndarray, np.ndarray | None]:
        raise NotImplementedError

    def offer_dynamics(self, q, v, u, vdot=None, derivatives=None) -> None:
        """The action model's v' (and its derivatives) at this node: see :meth:`GroundTerms.offer`."""
        if u is not None:
            self.terms.offer(q, v, u, vdot, derivatives)

    def residual(self, q, v, u):
        if u is None:
            return np.zeros(0)
        gi, _ = self._inequality(self.terms.values(q, v, u), None)
        return np.minimum(gi, 0.0)

    def value(self, q, v, u) -> float:
        if u is None:
            return 0.0
        gi, _ = self._inequality(self.terms.values(q, v, u), None)
        if _all_hold(gi):  # the common case: no barrier
            return 0.0
        r = np.minimum(gi, 0.0)
        return 0.5 * self.weight * float(r.dot(r))

    def accumulate(self, q, v, u, acc) -> None:
        """Add ℓ and its Gauss-Newton derivatives: nothing where every g_i ≥ 0 (the values alone decide).

        The derivatives (:meth:`GroundTerms.evaluate`) are computed only at a node where a row is
        active, and only the active rows enter ℓ_x, ℓ_u, ℓ_xx, ℓ_uu, ℓ_xu.
        """
        if u is None:
            return
        gi, _ = self._inequality(self.terms.values(q, v, u), None)
        if _all_hold(gi):
            return
        active = gi < 0.0
        values, jac = self.terms.evaluate(q, v, u)
        gi, G = self._inequality(values, jac)
        r, G = gi[active], G[active]
        nx = self.robot.n + self.robot.nv
        Gx, Gu = G[:, :nx], G[:, nx:]
        w = self.weight
        wr = w * r
        acc.value += 0.5 * w * float(r @ r)
        acc.Lx += Gx.T.dot(wr)
        acc.Lu += Gu.T.dot(wr)
        wGx = w * Gx
        acc.Lxx += Gx.T.dot(wGx)
        acc.Luu += w * Gu.T.dot(Gu)
        acc.Lxu += wGx.T.dot(Gu)

    def residual_jacobians(self, q, v, u):
        r = self.robot
        n, nv = r.n, r.nv
        if u is None:
            return np.zeros(0), np.zeros((0, n)), np.zeros((0, nv)), None
        values, jac = self.terms.evaluate(q, v, u)
        gi, G = self._inequality(values, jac)
        active = gi < 0.0
        res = np.where(active, gi, 0.0)
        G = G * active[:, None]
        return res, G[:, :n], G[:, n : n + nv], G[:, n + nv :]


class ZMPMarginCost(_GroundInequality):
    """ZMP inside the support polygon by at least ``margin``: g_i = s_i(zmp) - margin ≥ 0 per edge.

    Args:
        margin: Required distance from the ZMP to every edge [m] (≥ 0).
        weight: w [1/m²].
    """

    name = "zmp_margin"

    def __init__(self, margin: float = 0.02, weight: float = 1e4) -> None:
        super().__init__(weight)
        margin = float(margin)
        if not math.isfinite(margin) or margin < 0:
            raise InvalidArgumentError("margin", margin, "a distance ≥ 0 [m] from the ZMP to the polygon's edges")
        self.margin = margin

    def _inequality(self, values, jac):
        t = self.terms
        # n_i · (zmp - v_i) - margin; the terms' polygon is fixed with them (a new robot geometry binds anew)
        offset = self.__dict__.get("_offset")
        if offset is None:
            offset = self._offset = t.inward_offset + self.margin
        s = t.inward.dot(values["zmp"])
        s -= offset
        return s, None if jac is None else t.inward @ jac["zmp"]


class FrictionCost(_GroundInequality):
    """Friction utilisation ≤ 1 at every wheel: g_j = μ_j N_j - |f_t,j| ≥ 0 [N].

    Args:
        weight: w [1/N²].
        margin: Required reserve as a fraction of μ N: g_j = (1 - margin) μ_j N_j - |f_t,j| (0 ≤ margin < 1).
    """

    name = "friction"

    def __init__(self, weight: float = 1e-2, margin: float = 0.0) -> None:
        super().__init__(weight)
        margin = float(margin)
        if not math.isfinite(margin) or not 0.0 <= margin < 1.0:
            raise InvalidArgumentError("margin", margin, "a fraction 0 <= margin < 1 of the friction limit")
        self.margin = margin

    def _inequality(self, values, jac):
        t = self.terms
        m = t.m
        ll = values["ll"]
        L, A = ll[:m], ll[m:]
        ft = np.hypot(L, A)
        mu_src, mu = self.__dict__.get("_mu", (None, None))
        if mu_src is not t.gm.mu:  # (1 - margin) μ per contact, again where the robot's μ changed
            mu_src, mu = t.gm.mu, t.gm.mu * (1.0 - self.margin)
            self._mu = (mu_src, mu)
        g = mu * values["normal"]
        g -= ft
        if jac is None:
            return (g if t.all_traction else g[t.traction]), None
        dL, dA = jac["ll"][:m], jac["ll"][m:]
        safe = np.where(ft > 0, ft, 1.0)
        dft = (L[:, None] * dL + A[:, None] * dA) / safe[:, None]
        G = mu[:, None] * jac["normal"] - dft
        return g[t.traction], G[t.traction]


class MinNormalForceCost(_GroundInequality):
    """A minimum load on every contact: g_j = N_j - N_min ≥ 0 [N] (no wheel lifts or goes light).

    Args:
        minimum: N_min [N] (≥ 0).
        weight: w [1/N²].
    """

    name = "min_normal_force"

    def __init__(self, minimum: float = 0.0, weight: float = 1e-2) -> None:
        super().__init__(weight)
        minimum = float(minimum)
        if not math.isfinite(minimum) or minimum < 0:
            raise InvalidArgumentError("minimum", minimum, "a load N_min ≥ 0 [N]")
        self.minimum = minimum

    def _inequality(self, values, jac):
        return values["normal"] - self.minimum, None if jac is None else jac["normal"]


__all__ = ["FrictionCost", "GroundTerms", "MinNormalForceCost", "ZMPMarginCost", "free_flyer_body_model"]
