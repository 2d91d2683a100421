"""Search coordinates that displace the shooting segments' end configurations (:class:`NodeCoordinates`).

Where β is stiff against Σ the Euler-Lagrange flow of (23) and (27) is a saddle:
self-motion errors grow like exp(ρt) forwards and backwards in time. A segment's
free initial values p = [c; λ_g](t0) then move its end configuration by a factor
e^{ρT} more than its start, and a change in one segment moves the start of every
later one: raw initial values are a badly coupled set of search variables.

:class:`NodeCoordinates` are search variables w_j ∈ R^{n-m} that displace the *end
configuration* of each segment instead. Around a reference plan (initial values p̄_j,
start configurations q̄_j) the segment's end configuration moves, to first order, by
M_j δp + N_j B_jᵀ δq_start (M_j, N_j from differences of the segment's flow, in
orthonormal bases E_j, B_j of null(J) at its end and start). The initial values

.. math:: p_j = \\bar p_j + M_j^{-1} (w_j - N_j B_j^T (q_j - \\bar q_j))

put segment j's end at w_j whatever the segments before it did (to first order): the
cost becomes a function of the segment end configurations (the commutation
configurations among them), like a direct method's knots, with the exact
Euler-Lagrange arcs between them. The plans it produces are ordinary plans of the given
initial values; only the search coordinates change. A segment's perturbed runs are
integrated together on one step sequence (:mod:`mm_dyn.planning.ensemble`), so the
differences are those of one smooth discrete flow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidArgumentError, MmDynError
from .ensemble import integrate_ensemble

#: Difference schemes of :meth:`NodeCoordinates.linearize`.
DIFFERENCES: tuple[str, ...] = ("central", "forward")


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
                (the first: 2(r+k)), errors O(step²); ``"forward"``: half as many (with shared
                steps, and a rerun of the reference), O(step).
            runs: The segment runs of the plan with initial values ``params`` (what
                ``planner._integrate(params)`` returned), reused as the reference runs (their end
                configurations chain the segments, their costs sum to the reference V_o) instead of
                integrating each segment once more; ``None``: integrate them here.
            shared_steps: ``True`` (default): a segment's perturbed runs (with forward differences,
                also the reference run they are differenced against) are integrated together on one
                step sequence (:func:`~mm_dyn.planning.ensemble.integrate_ensemble`): the differences
                are those of one smooth discrete flow, at about two thirds of the cost (Section 5.1:
                0.42 s against 0.63 s per linearisation). Only for the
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
            # the runs: with forward differences the reference first; initial values ±step e_a, then
            # (after the first segment) start configurations ±step B_a (only + with forward differences)
            signs = (1.0, -1.0) if central else (1.0,)
            members = [] if central else [(q, pj)]
            members += [(q, pj + sign * step * e) for e in np.eye(n_p) for sign in signs]
            if j > 0:
                members += [(q + sign * step * b, pj) for b in B.T for sign in signs]
            try:
                if shared_steps and planner.method == "dopri5" and s.solver == "kkt":
                    ends, costs = _run_together(planner, j, members)
                else:
                    ends, costs = _run_apart(planner, j, members, None if central else run)
                ok = True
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


__all__ = ["DIFFERENCES", "NodeCoordinates", "path_null_basis"]
