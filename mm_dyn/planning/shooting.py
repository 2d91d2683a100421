"""Starting values for the shooting segments of a plan, from a motion of one's choice.

A search over a stiff Euler-Lagrange flow needs a good start (see
:mod:`mm_dyn.planning.node_coordinates` for its coordinates). This module provides
what :meth:`~mm_dyn.planning.Planner.optimize` can start from (``start=...``):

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
from .node_coordinates import path_null_basis

#: Residual [m, rad] the fit sees for initial values whose segment cannot be integrated.
_FIT_MISS = 1e3

#: Default gains k [s] tried by :func:`best_gradient_projection`.
GRADIENT_PROJECTION_GAINS: tuple[float, ...] = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0)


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
    """Raised by a fit's residual to end Levenberg-Marquardt with the iterate it carries: the first one
    within the tolerance, or the best one evaluated once the segment's budget of runs is spent."""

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
        iterations: Segment runs Levenberg-Marquardt spent, per segment, beyond the starting guess's
            (0 where the guess was within ``tol``).
    """

    params: np.ndarray
    residuals: np.ndarray
    cost: float
    iterations: np.ndarray


def fit_initial_values(
    planner, reference: LocalPlan, *, max_iterations: int = 25, tol: float = 1e-9, step: float = 1e-6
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
        max_iterations: Levenberg-Marquardt iterations per segment, as a budget of
            ``max_iterations·(r+k+1)`` segment runs after the starting guess's (an iteration
            costs a forward-difference Jacobian, r+k runs, and a trial step). The fit counts
            its runs itself, because SciPy's ``max_nfev`` leaves the Jacobian's evaluations
            out from SciPy 1.16 on and counts them before; once the budget is spent it keeps
            the best initial values it evaluated. Section 5.1's fits need up to 80 runs on a
            segment (the 3 s first task from the gradient-projection start), within the 100 of
            the default.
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

        budget = max_iterations * (x.size + 1)
        # segment runs so far, the best iterate (‖r‖, x, r), and the run of every initial values
        # evaluated (keyed by their bytes): Levenberg-Marquardt starts by evaluating the starting
        # guess again, and the fit ends by running the values it keeps
        fit: dict = {"runs": 0, "stop": False, "best": (math.inf, x, np.full(E.shape[1], _FIT_MISS)), "runs_of": {}}

        def residual(xx: np.ndarray, j=j, s=s, q=q, E=E, target=target, fit=fit, budget=budget) -> np.ndarray:
            key = xx.tobytes()
            if key in fit["runs_of"]:
                run = fit["runs_of"][key]
            else:
                if fit["stop"] and fit["runs"] > budget:
                    raise _Fitted(fit["best"][1], fit["best"][2])  # the budget is spent: the best so far
                fit["runs"] += 1
                try:
                    run = planner.run_segment(j, q, xx[: s.r], xx[s.r :])
                except MmDynError:
                    run = None
                fit["runs_of"][key] = run
            if run is None:
                return np.full(E.shape[1], _FIT_MISS)
            r = E.T @ (run.q_final - target)
            if not np.isfinite(r).all():
                return np.full(E.shape[1], _FIT_MISS)
            norm = float(np.linalg.norm(r))
            if norm < fit["best"][0]:
                fit["best"] = (norm, xx.copy(), r)
            if fit["stop"] and norm <= tol:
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
                    max_nfev=2 * budget + 2,  # a backstop only: the residual ends the search on the budget
                )
                x_fit, r_fit = sol.x, sol.fun
            except _Fitted as done:
                x_fit, r_fit = done.x, done.r
            it = fit["runs"] - 1
            if np.linalg.norm(r_fit) < np.linalg.norm(r0):
                x, r0 = x_fit, r_fit
        run = fit["runs_of"].get(np.asarray(x, dtype=float).tobytes())
        if run is None:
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
    "GRADIENT_PROJECTION_GAINS",
    "FitResult",
    "LocalPlan",
    "best_gradient_projection",
    "fit_initial_values",
    "gradient_projection",
]
