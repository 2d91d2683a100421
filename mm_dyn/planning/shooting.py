"""Starting values and well-conditioned search coordinates for the shooting segments of a plan.

Where β is stiff against Σ the Euler-Lagrange flow of (23) and (27) is a saddle:
self-motion errors grow like exp(ρt) forwards and backwards in time. A segment's
free initial values p = [c; λ_g](t0) then move its end configuration by a factor
e^{ρT} more than its start, and a change in one segment moves the start of every
later one: raw initial values are a badly coupled set of search variables. This
module provides what :meth:`~mm_dyn.planning.Planner.optimize` can use instead
(``coordinates="nodes"``, ``start=...``).

- :class:`NodeCoordinates`: search variables w_j ∈ R^{n-m} that displace the
  *end configuration* of each segment. Around a reference plan (initial values
  p̄_j, start configurations q̄_j) the segment's end configuration moves, to first
  order, by M_j δp + N_j B_jᵀ δq_start (M_j, N_j from central differences of the
  segment's flow, in orthonormal bases E_j, B_j of null(J) at its end and start).
  The initial values

  .. math:: p_j = \\bar p_j + M_j^{-1} (w_j - N_j B_j^T (q_j - \\bar q_j))

  put segment j's end at w_j whatever the segments before it did (to first
  order): the cost becomes a function of the segment end configurations (the
  commutation configurations among them), like a direct method's knots, with the
  exact Euler-Lagrange arcs between them. The plans it produces are ordinary
  plans of the given initial values; only the search coordinates change. A
  segment's perturbed runs are integrated together on one step sequence
  (:mod:`mm_dyn.planning.ensemble`), so the differences are those of one smooth
  discrete flow.
- :func:`gradient_projection`: the classical local redundancy resolution
  q' = J_e⁺[u; 0] - k N Σ⁻¹ ∇β (N = I - J_e⁺ J_e), a cheap plan that descends β
  along the self-motions; it needs no optimisation and no reference solution.
- :func:`fit_initial_values`: the initial values of every segment whose arcs pass
  through a reference motion's configurations at the segment ends (Levenberg-Marquardt
  on each segment in turn), so any plan-like motion can start the search.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidArgumentError, MmDynError, SimulationError
from .ensemble import integrate_ensemble

#: Residual [m, rad] the fit sees for initial values whose segment cannot be integrated.
_FIT_MISS = 1e3

#: Difference schemes of :meth:`NodeCoordinates.linearize`.
DIFFERENCES: tuple[str, ...] = ("central", "forward")

#: Default gains k [s] tried by :func:`best_gradient_projection`.
GRADIENT_PROJECTION_GAINS: tuple[float, ...] = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0)


def path_null_basis(system, t: float, q: np.ndarray) -> np.ndarray:
    """Orthonormal basis (n×(n-m)) of null(J(q)): the configuration changes that keep f(q) (first order)."""
    g = system.geometry(t, q)
    _, _, vt = np.linalg.svd(g.J)
    return vt[system.m :].T.copy()


@dataclass
class NodeCoordinates:
    """Search variables that displace the segment end configurations, linearised around a reference plan.

    Built by :meth:`linearize`. Attributes (per segment j, K segments):

    Attributes:
        reference: The reference initial values p̄ (flat, shape (n_parameters,)).
        reference_cost: V_o of the reference plan.
        q_start: q̄_j, the reference start configurations, shape (K, n).
        q_end: The reference end configurations, shape (K, n).
        start_basis: B_j (n×(n-m)), orthonormal bases of null(J) at q̄_j.
        end_basis: E_j (n×(n-m)) at the reference end configurations.
        gain_inverse: M_j⁻¹ ((r+k)×(n-m)).
        start_gain: N_j ((n-m)×(n-m)).
        condition: cond(M_j) per segment.
        step: Difference step used.
        offsets: Where segment j's variables start in w (and in p), shape (K + 1,).
        gradient: ∇_w V_o at w = 0, shape (n_parameters,), from the costs of the same
            perturbed segment runs (no further integration); ``None`` where a segment fell
            back to raw initial values. Moving node j moves segment j's end and segment
            j+1's start, while segment j+1's initial values keep its own end in place (to
            first order), so no later segment contributes:

            .. math:: \\nabla_{w_j} V_o = C_{p,j} M_j^{-1}
                + (C_{q,j+1} - C_{p,j+1} M_{j+1}^{-1} N_{j+1}) B_{j+1}^T E_j

            with C_{p,j} = ∂c_j/∂p_j and C_{q,j} = ∂c_j/∂(B_jᵀ q_start) the derivatives of
            segment j's cost c_j.
    """

    reference: np.ndarray
    reference_cost: float
    q_start: np.ndarray
    q_end: np.ndarray
    start_basis: tuple[np.ndarray, ...]
    end_basis: tuple[np.ndarray, ...]
    gain_inverse: tuple[np.ndarray, ...]
    start_gain: tuple[np.ndarray, ...]
    condition: np.ndarray
    step: float
    offsets: np.ndarray
    gradient: np.ndarray | None = None

    @property
    def size(self) -> int:
        """Number of search variables (equal to the number of initial values)."""
        return int(self.reference.size)

    @classmethod
    def linearize(
        cls,
        planner,
        params,
        step: float = 1e-5,
        differences: str = "central",
        runs=None,
        shared_steps: bool = True,
    ) -> NodeCoordinates:
        """Linearise every segment's flow (and its cost) around the plan of initial values ``params``.

        Args:
            planner: The :class:`~mm_dyn.planning.Planner`.
            params: Reference initial values p̄ (n_parameters,).
            step: Difference step [rad/s for c, multiplier units for λ_g; m or rad for q].
            differences: ``"central"`` (default): 2(r+k) + 2(n-m) integrations of each segment
                (the first: 2(r+k)), errors O(step²); ``"forward"``: half as many (and the
                reference), O(step).
            runs: The segment runs of the plan with initial values ``params`` (what
                ``planner._integrate(params)`` returned), reused as the reference runs (their end
                configurations chain the segments, their costs sum to the reference V_o) instead of
                integrating each segment once more; ``None``: integrate them here.
            shared_steps: ``True`` (default): a segment's perturbed runs (with forward differences,
                also the reference run they are differenced against) are integrated together on one
                step sequence (:func:`~mm_dyn.planning.ensemble.integrate_ensemble`): the differences
                are those of one smooth discrete flow, at about half the cost. Only for the
                ``"dopri5"`` integrator and the ``"kkt"`` solver; elsewhere, and with ``False``,
                each run is integrated on its own.

        Raises:
            InvalidArgumentError: an unknown ``differences``.
            SimulationError, SingularConfigurationError: the reference plan itself fails.
        """
        if differences not in DIFFERENCES:
            raise InvalidArgumentError("differences", differences, f"one of {DIFFERENCES}")
        central = differences == "central"
        p = np.array(params, dtype=float)
        offsets = planner.parameter_offsets
        q = planner.q0[planner.model.kin.kinematic_indices][planner.model.planned].copy()
        Qs, Qe, Bs, Es, Minv, Ns, cond = [], [], [], [], [], [], []
        cost_p, cost_q = [], []  # C_p,j and C_q,j of every segment (None: it fell back)
        total = 0.0
        if runs is not None and len(runs) != len(planner.segment_list):
            raise InvalidArgumentError("runs", len(runs), f"one run per segment ({len(planner.segment_list)})")
        for j, (_, s, t0, tf) in enumerate(planner.segment_list):
            pj = p[offsets[j] : offsets[j + 1]]
            run = planner.run_segment(j, q, pj[: s.r], pj[s.r :]) if runs is None else runs[j]
            total += run.cost
            qe = run.q_final
            B = path_null_basis(s, t0, q)
            E = path_null_basis(s, tf, qe)
            if Es and Es[-1].shape == E.shape:
                # turn E onto the previous end's basis (orthogonal Procrustes), so that the node
                # coordinates of consecutive segments point the same way
                u, _, vt = np.linalg.svd(E.T @ Es[-1])
                E = E @ (u @ vt)
            n_p, n_s = pj.size, B.shape[1]
            # the perturbed runs: initial values ±step e_a, then (after the first segment) start
            # configurations ±step B_a; with forward differences only the + runs and a reference
            signs = (1.0, -1.0) if central else (1.0,)
            members = [(q, pj + sign * step * e) for e in np.eye(n_p) for sign in signs]
            if j > 0:
                members += [(q + sign * step * b, pj) for b in B.T for sign in signs]
            together = shared_steps and planner.method == "dopri5" and s.solver == "kkt"
            if not central:
                members.insert(0, (q, pj))
            try:
                if together:
                    ends, costs = _run_together(planner, j, members)
                else:
                    ends, costs = _run_apart(planner, j, members, None if central else run)
                ok = bool(np.isfinite(ends).all() and np.isfinite(costs).all())
            except MmDynError:
                ok = False
            if ok:
                # column a of M (and of N) from the runs 2a and 2a + 1 (central), or 1 + a and 0 (forward)
                h = 2 * step if central else step
                plus = np.arange(0 if central else 1, len(members), 2 if central else 1)
                minus = plus + 1 if central else np.zeros_like(plus)
                D = E.T @ (ends[plus] - ends[minus]).T / h
                dc = (costs[plus] - costs[minus]) / h
                M, Cp = D[:, :n_p], dc[:n_p]
                N, Cq = (D[:, n_p:], dc[n_p:]) if j > 0 else (np.zeros((E.shape[1], n_s)), np.zeros(n_s))
                ok = all(np.isfinite(X).all() for X in (M, N, Cp, Cq))
            else:
                M, N = np.empty((E.shape[1], n_p)), np.zeros((E.shape[1], n_s))
            if ok and M.shape[0] == M.shape[1]:
                sv = np.linalg.svd(M, compute_uv=False)
                c = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
                ok = c < 1e10
            else:
                c = math.inf
            if ok:
                Mi = np.linalg.inv(M)
                cost_p.append(Cp)
                cost_q.append(Cq)
            else:  # fall back to the raw initial values for this segment
                Mi, N = np.eye(n_p, E.shape[1]), np.zeros((E.shape[1], n_s))
                cost_p.append(None)
                cost_q.append(None)
            Qs.append(q.copy())
            Qe.append(qe.copy())
            Bs.append(B)
            Es.append(E)
            Minv.append(Mi)
            Ns.append(N)
            cond.append(c)
            q = qe
        gradient = None
        if all(c is not None for c in cost_p):
            parts = []
            for j in range(len(Bs)):
                gj = cost_p[j] @ Minv[j]
                if j + 1 < len(Bs):
                    # segment j+1 starts where node j moved it; its initial values hold its end in place
                    gj = gj + (cost_q[j + 1] - cost_p[j + 1] @ Minv[j + 1] @ Ns[j + 1]) @ (Bs[j + 1].T @ Es[j])
                parts.append(gj)
            gradient = np.concatenate(parts)
        return cls(
            reference=p.copy(),
            reference_cost=total,
            q_start=np.array(Qs),
            q_end=np.array(Qe),
            start_basis=tuple(Bs),
            end_basis=tuple(Es),
            gain_inverse=tuple(Minv),
            start_gain=tuple(Ns),
            condition=np.array(cond),
            step=step,
            offsets=np.array(offsets),
            gradient=gradient,
        )

    def initial_values(self, j: int, w: np.ndarray, q: np.ndarray) -> np.ndarray:
        """p_j = p̄_j + M_j⁻¹ (w_j - N_j B_jᵀ (q - q̄_j)) for segment j started at q."""
        pbar = self.reference[self.offsets[j] : self.offsets[j + 1]]
        ds = self.start_basis[j].T @ (np.asarray(q) - self.q_start[j])
        return pbar + self.gain_inverse[j] @ (np.asarray(w) - self.start_gain[j] @ ds)


def _run_together(planner, j: int, members) -> tuple[np.ndarray, np.ndarray]:
    """End configurations (B, n) and costs (B,) of segment j's runs from (start q, initial values) pairs,
    integrated together on one step sequence."""
    _, s, t0, tf = planner.segment_list[j]
    bases: dict[bytes, np.ndarray] = {}  # the runs from one start share its basis
    P = []
    for qs, _ in members:
        key = qs.tobytes()
        if key not in bases:
            bases[key] = planner.segment_basis(j, qs)
        P.append(bases[key])
    values = np.array([pp for _, pp in members])
    run = integrate_ensemble(
        s,
        np.array([qs for qs, _ in members]),
        values[:, : s.r],
        values[:, s.r :],
        np.array(P),
        t0=t0,
        tf=tf,
        rtol=planner.rtol,
        atol=planner.atol,
        max_step=planner.max_step,
    )
    return run.q_final, run.cost


def _run_apart(planner, j: int, members, reference=None) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`_run_together`, each run integrated on its own; ``reference``: the run of members[0]."""
    _, s, _, _ = planner.segment_list[j]
    ends, costs = [], []
    for i, (qs, pp) in enumerate(members):
        r = reference if (i == 0 and reference is not None) else planner.run_segment(j, qs, pp[: s.r], pp[s.r :])
        ends.append(r.q_final)
        costs.append(r.cost)
    return np.array(ends), np.array(costs)


@dataclass
class LocalPlan:
    """A motion sampled on a grid that includes every segment boundary.

    Attributes:
        t: Times [s], shape (N,) (a boundary appears once).
        q: Planned coordinates, shape (N, n).
        cost: V_o (16) of the motion (RK4 quadrature).
        gain: k [s] of the gradient projection (``nan`` otherwise).
    """

    t: np.ndarray
    q: np.ndarray
    cost: float
    gain: float = math.nan

    def at(self, t: float) -> np.ndarray:
        """q(t) by linear interpolation per coordinate."""
        return np.array([np.interp(t, self.t, self.q[:, i]) for i in range(self.q.shape[1])])

    def velocity(self, t: float, task) -> np.ndarray:
        """q'(t) from a cubic spline through the samples of ``task``'s interval (one-sided at its ends)."""
        from scipy.interpolate import CubicSpline

        m = (self.t >= task.t0 - 1e-9) & (self.t <= task.tf + 1e-9)
        if m.sum() < 2:
            return np.zeros(self.q.shape[1])
        if m.sum() < 4:
            i = np.flatnonzero(m)
            return (self.q[i[-1]] - self.q[i[0]]) / (self.t[i[-1]] - self.t[i[0]])
        return CubicSpline(self.t[m], self.q[m], axis=0)(min(max(t, task.t0), task.tf), 1)


def gradient_projection(planner, gain: float, dt: float | None = None) -> LocalPlan:
    """The local redundancy resolution q' = J_e⁺[u; 0] - k N Σ⁻¹ ∇β along all tasks (RK4).

    u = x_d' + K_p (x_d - f(q)) as in (23); N = I - J_e⁺ J_e projects on the
    self-motions allowed by the no-slip constraint, so every sample keeps the
    path and the platform's constraint. Tasks without β move with zero self-motion.

    Args:
        planner: The :class:`~mm_dyn.planning.Planner`.
        gain: k [s] (k Σ⁻¹∇β is a velocity).
        dt: Largest RK4 step [s] (default: the planner's ``dt``).

    Raises:
        InvalidArgumentError: a negative or non-finite gain.
        SimulationError: the motion diverged.
    """
    k = float(gain)
    if not math.isfinite(k) or k < 0:
        raise InvalidArgumentError("gain", gain, "a finite non-negative gain k [s]")
    h_max = planner.dt if dt is None else float(dt)
    model = planner.model
    q = planner.q0[model.kin.kinematic_indices][model.planned].copy()
    ts, qs = [planner.segment_list[0][2]], [q.copy()]
    cost = 0.0

    for _, s, t0, tf in planner.segment_list:
        beta_on = s._has_beta and k > 0

        def f(t: float, qq: np.ndarray, s=s, beta_on=beta_on) -> tuple[np.ndarray, float]:
            g = s.geometry(t, qq)
            u = g.vd + s.gain * (g.xd - g.x)
            qd = g.Ap @ np.concatenate((u, np.zeros(s.k)))
            b = 0.0
            if s._has_beta:
                b, grad = s.cost.value_and_gradient(model.qk(qq))
                if beta_on:
                    w = np.linalg.solve(s.Sigma, grad[model.planned])
                    qd = qd - k * (w - g.Ap @ (g.A @ w))
            return qd, s.mu * (0.5 * float(qd @ s.Sigma @ qd) + b)

        n_steps = max(1, math.ceil((tf - t0) / h_max - 1e-9))
        h = (tf - t0) / n_steps
        t = t0
        for i in range(n_steps):
            k1, r1 = f(t, q)
            k2, r2 = f(t + h / 2, q + h / 2 * k1)
            k3, r3 = f(t + h / 2, q + h / 2 * k2)
            k4, r4 = f(t + h, q + h * k3)
            q = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            cost += h / 6 * (r1 + 2 * r2 + 2 * r3 + r4)
            t = t0 + (i + 1) * h if i + 1 < n_steps else tf
            if not np.isfinite(q).all():
                raise SimulationError(t, "the gradient-projection motion diverged")
            ts.append(t)
            qs.append(q.copy())
    return LocalPlan(np.array(ts), np.array(qs), float(cost), k)


def best_gradient_projection(planner, gains: Sequence[float] = GRADIENT_PROJECTION_GAINS) -> LocalPlan:
    """:func:`gradient_projection` with the lowest V_o over ``gains`` (those that fail are skipped).

    Raises:
        SimulationError: every gain failed.
    """
    best = None
    for k in gains:
        try:
            lp = gradient_projection(planner, k)
        except MmDynError:
            continue
        if best is None or lp.cost < best.cost:
            best = lp
    if best is None:
        raise SimulationError(
            planner.segment_list[0][2], f"the gradient projection failed for every gain {tuple(gains)}"
        )
    return best


class _Fitted(Exception):  # noqa: N818 - a signal, not an error
    """Raised by a fit's residual at an iterate within the tolerance, to end the search there."""

    def __init__(self, x: np.ndarray, r: np.ndarray) -> None:
        super().__init__()
        self.x, self.r = x, r


@dataclass
class FitResult:
    """Initial values whose segment arcs pass through a reference motion's segment-end configurations.

    Attributes:
        params: [c_1; λ_g,1; ...] (n_parameters,).
        residuals: ‖E_jᵀ (q_end,j - q_ref(t_j))‖ per segment [m or rad] (E_j: null(J) basis at the target).
        cost: V_o of the plan of ``params``.
        iterations: Segment integrations spent by the fit, per segment.
    """

    params: np.ndarray
    residuals: np.ndarray
    cost: float
    iterations: np.ndarray


def fit_initial_values(
    planner, reference: LocalPlan, *, max_iterations: int = 20, tol: float = 1e-9, step: float = 1e-6
) -> FitResult:
    """Fit each segment's initial values so that its arc ends at the reference configuration (Levenberg-Marquardt).

    Segments are fitted in time order, each from the previous arc's actual end, so
    the result is an ordinary plan (the path and the no-slip constraint hold
    exactly); only the segment ends follow the reference (to ``tol`` where the fit
    converges, as near as it gets otherwise). The starting guess of c is the
    reference velocity at the segment start projected on the self-motions, with λ_g = 0.

    Args:
        planner: The :class:`~mm_dyn.planning.Planner`.
        reference: A :class:`LocalPlan` (e.g. from :func:`gradient_projection`).
        max_iterations: Jacobian evaluations per segment (the budget of plan segments is
            ``max_iterations·(r+k+1)``).
        tol: Residual [m, rad] below which a segment's fit ends: its starting guess is kept
            when it is that close already, and Levenberg-Marquardt stops at the first iterate
            that is. The default, 1e-9, lies two orders of magnitude below the integrator's
            error at the Section 5.1 tolerances (1e-7): a closer fit would chase rounding.
        step: Relative finite-difference step of the Jacobian.
    """
    from scipy.optimize import least_squares

    model = planner.model
    q = planner.q0[model.kin.kinematic_indices][model.planned].copy()
    out, res, its = [], [], []
    total = 0.0
    for j, (task_index, s, t0, tf) in enumerate(planner.segment_list):
        target = reference.at(tf)
        E = path_null_basis(s, tf, target)
        g = s.geometry(t0, q)
        P = planner.segment_basis(j, q)
        Qe = P - g.Ap @ (g.A @ P)
        v_ref = reference.velocity(t0, planner.tasks[task_index])
        u = g.vd + s.gain * (g.xd - g.x)
        base = g.Ap @ np.concatenate((u, np.zeros(s.k)))
        c0 = np.linalg.lstsq(Qe, v_ref - base, rcond=None)[0] if s.r else np.zeros(0)
        x = np.concatenate((c0, np.zeros(s.k)))

        fit = {"runs": 0, "stop": False}  # segment runs so far; stop at a residual within tol

        def residual(xx: np.ndarray, j=j, s=s, q=q, E=E, target=target, fit=fit) -> np.ndarray:
            fit["runs"] += 1
            try:
                qe = planner.run_segment(j, q, xx[: s.r], xx[s.r :]).q_final
            except MmDynError:
                return np.full(E.shape[1], _FIT_MISS)
            r = E.T @ (qe - target)
            if not np.isfinite(r).all():
                return np.full(E.shape[1], _FIT_MISS)
            if fit["stop"] and np.linalg.norm(r) <= tol:
                # MINPACK's LM has no stop on the residual's size: end it from inside, with this iterate
                raise _Fitted(xx.copy(), r)
            return r

        r0 = residual(x)
        it = 0
        if np.linalg.norm(r0) > tol:
            fit["stop"] = True
            try:
                sol = least_squares(
                    residual,
                    x,
                    method="lm",
                    diff_step=step,
                    xtol=1e-12,
                    ftol=1e-12,
                    max_nfev=max_iterations * (x.size + 1),
                )
                x_fit, r_fit = sol.x, sol.fun
            except _Fitted as done:
                x_fit, r_fit = done.x, done.r
            it = fit["runs"] - 1
            if np.linalg.norm(r_fit) < np.linalg.norm(r0):
                x, r0 = x_fit, r_fit
        try:
            run = planner.run_segment(j, q, x[: s.r], x[s.r :])
        except MmDynError:  # keep the start's guess when even the fit cannot integrate
            x = np.concatenate((c0, np.zeros(s.k)))
            run = planner.run_segment(j, q, x[: s.r], x[s.r :])
        total += run.cost
        out.append(x)
        res.append(float(np.linalg.norm(r0)))
        its.append(it)
        q = run.q_final
    return FitResult(np.concatenate(out), np.array(res), float(total), np.array(its, dtype=int))


__all__ = [
    "DIFFERENCES",
    "GRADIENT_PROJECTION_GAINS",
    "FitResult",
    "LocalPlan",
    "NodeCoordinates",
    "best_gradient_projection",
    "fit_initial_values",
    "gradient_projection",
    "path_null_basis",
]
