"""L-BFGS over the node coordinates: the planner's gradient-based search (``Planner.optimize(method="l-bfgs")``).

Every iteration re-linearises the node coordinates w at the current plan
(:meth:`~mm_dyn.planning.node_coordinates.NodeCoordinates.linearize`), whose perturbed segment
runs also give ∇_w V_o at no further cost. The step is L-BFGS's (the two-loop recursion,
Nocedal & Wright, *Numerical Optimization*, Algorithm 7.4) over the last ``memory``
curvature pairs

.. math:: s_i = w_{i+1} - w_i, \\qquad y_i = \\nabla_w V_o(w_{i+1}) - \\nabla_w V_o(w_i),

kept only where s_iᵀ y_i > 0. The coordinates change at every iteration: node j's
variables are displacements in an orthonormal basis E_j of null(J) at the segment's end,
so the pairs are carried into the new coordinates by the block rotation
R = diag(E_j,newᵀ E_j,old) (the end configurations move little between iterations).
Along the direction a backtracking line search (Armijo's condition, quadratic
interpolation, a first trial of min(1, 2 α_prev), or of 1 for a steepest-descent step)
evaluates exact plans: every plan the search visits keeps the path and the no-slip
constraint, as Powell's do.

On the double task of Eq. (53) the cost is not convex where the search starts (the
node-coordinate Hessian at the gradient-projection start has eigenvalues from -37 to
300), so the first iterations take steepest-descent steps of length ``step`` until
curvature pairs with s_iᵀ y_i > 0 build up.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import CostLimitError, InvalidArgumentError, MmDynError
from ..progress import Progress
from .node_coordinates import NodeCoordinates

#: Armijo's sufficient-decrease constant of the line search.
ARMIJO = 1e-4

#: Most plan evaluations of one line search.
LINE_SEARCH_TRIALS = 10

#: Each line search along an L-BFGS direction starts at alpha = min(1, STEP_GROWTH alpha_prev),
#: alpha_prev the step the last one accepted (a steepest-descent step, of length ``step``, at 1).
#: On the Eq. (53) double task the unit L-BFGS step overshoots early on (the node coordinates are a
#: first-order map, and the plans diverge a little way out), and a first trial of 1 was rejected in
#: most iterations before 0.1 was accepted.
STEP_GROWTH = 2.0

#: A trial plan stops once its running cost passes V_o + CUTOFF |slope| alpha. Past that value
#: the quadratic interpolation gives less than 0.1 alpha, so the next trial is 0.1 alpha whatever
#: the rest of the plan costs: the cut-off saves integration without changing the search (up to
#: rounding and the integrator's tolerance: a Dormand-Prince step's cost increment can be a
#: tolerance below zero, so a cost within that of the limit may end a little under it).
CUTOFF = 4.0


@dataclass
class LBFGSOutcome:
    """What :func:`lbfgs` found.

    Attributes:
        parameters: Initial values [c_1; λ_g,1; ...] of the best plan (n_parameters,).
        cost: Its V_o.
        history: V_o after each iteration (the start first).
        gradient_norms: |∇_w V_o| at the start of each iteration.
        steps: The step alpha each iteration's line search accepted (along the L-BFGS direction,
            or along the steepest-descent step of length ``step``).
        evaluations: Plans evaluated by the line searches.
        failed_evaluations: Of those, plans that met a singular configuration or diverged.
        cut_evaluations: Of those, plans stopped at the line search's cut-off (:data:`CUTOFF`):
            rejected before their end.
        linearizations: Node linearisations (one per iteration; each costs 2(r+k) + 2(n-m)
            integrations of every segment with central differences, half with forward ones).
        iterations: Iterations that lowered V_o.
        success: The relative decrease fell below ``ftol`` (rather than the budget running out
            or the line search failing).
        message: Why the search stopped.
    """

    parameters: np.ndarray
    cost: float
    history: list[float] = field(default_factory=list)
    gradient_norms: list[float] = field(default_factory=list)
    steps: list[float] = field(default_factory=list)
    evaluations: int = 0
    failed_evaluations: int = 0
    cut_evaluations: int = 0
    linearizations: int = 0
    iterations: int = 0
    success: bool = False
    message: str = ""


def _two_loop(gradient: np.ndarray, pairs: list[tuple[np.ndarray, np.ndarray]], first_step: float) -> np.ndarray:
    """-H ∇ by the two-loop recursion, H_0 = (sᵀy / yᵀy) I of the newest pair (no pairs: a step of ``first_step``)."""
    r = gradient.copy()
    alphas = []
    for s, y in reversed(pairs):
        a = float(s @ r) / float(y @ s)
        alphas.append(a)
        r -= a * y
    if pairs:
        s, y = pairs[-1]
        r *= float(s @ y) / float(y @ y)
    else:
        r *= first_step / float(np.linalg.norm(gradient))
    for (s, y), a in zip(pairs, reversed(alphas), strict=True):
        b = float(y @ r) / float(y @ s)
        r += (a - b) * s
    return -r


def _rotation(new, old) -> np.ndarray:
    """R = diag(E_j,newᵀ E_j,old): node coordinates of ``old`` expressed in those of ``new``."""
    R = np.zeros((new.size, new.size))
    for j, (E_new, E_old) in enumerate(zip(new.end_basis, old.end_basis, strict=True)):
        a, b = new.offsets[j], new.offsets[j + 1]
        R[a:b, a:b] = E_new.T @ E_old
    return R


def lbfgs(
    planner,
    x0: np.ndarray,
    cost0: float,
    *,
    maxiter: int = 100,
    memory: int = 10,
    ftol: float = 1e-6,
    step: float = 0.05,
    differences: str = "forward",
    penalty: float = math.inf,
    cutoff: float = CUTOFF,
    progress: bool | None = None,
    callback: Callable[[np.ndarray, float], None] | None = None,
) -> LBFGSOutcome:
    """Minimise V_o over the node coordinates by L-BFGS, from the plan of initial values ``x0``.

    Args:
        planner: The :class:`~mm_dyn.planning.Planner`.
        x0: Starting initial values (n_parameters,); ``cost0`` their V_o.
        maxiter: Most iterations (each: one linearisation and a line search).
        memory: Curvature pairs kept.
        ftol: Stop once an iteration whose line search began at the unit step lowers V_o by
            less than ``ftol`` relative (after one that began below it, the next begins at 1).
        step: Length [m or rad] of the first step (steepest descent in node coordinates),
            and of any step taken while no curvature pair is kept.
        differences: ``"forward"`` or ``"central"`` differences of the linearisation.
        penalty: Running cost at which a plan evaluation gives up (it counts as failed).
        cutoff: A trial plan of the line search stops once its running cost passes
            V_o + cutoff |slope| alpha: at least :data:`CUTOFF` (the default, where stopping
            changes nothing; a lower value would stop trials the search might accept);
            ``math.inf``: every trial runs to its end. Used only where every task's β is known
            to be ≥ 0 (:attr:`~mm_dyn.planning.Planner.nondecreasing_cost`) and the plans are
            integrated by ``"dopri5"`` (RK4 runs every plan to its end).
        progress: ``None`` or ``True``: report each iteration (:class:`mm_dyn.progress.Progress`);
            ``False``: silent.
        callback: Called after each iteration with (initial values of the current plan, V_o).

    Returns:
        The :class:`LBFGSOutcome`: the best plan's initial values and V_o, and why it stopped
        (it never raises on a plan that fails: such trials count as failed evaluations).

    Raises:
        InvalidArgumentError: ``cutoff`` not a number of at least :data:`CUTOFF` (NaN included).
    """
    if not (isinstance(cutoff, int | float) and cutoff >= CUTOFF):
        raise InvalidArgumentError(
            "cutoff", cutoff, f">= CUTOFF = {CUTOFF:g} (below it a trial the line search could accept is stopped)"
        )

    if not planner.nondecreasing_cost:  # a β < 0 somewhere (Manipulability): a running cost may come back down
        cutoff = math.inf
    x, v = np.array(x0, dtype=float), float(cost0)
    out = LBFGSOutcome(parameters=x, cost=v, history=[v])
    bar = Progress("L-BFGS search", unit="iteration", enabled=progress)
    bar.update(0, V_o=v)
    pairs: list[tuple[np.ndarray, np.ndarray]] = []
    previous = None  # (coordinates, gradient, step taken) of the last iteration
    last_alpha = 1.0  # the step the last line search accepted
    runs = None  # the segment runs of the accepted plan: the next linearisation's reference runs
    for _ in range(max(1, int(maxiter))):
        try:
            nc = NodeCoordinates.linearize(planner, x, differences=differences, runs=runs)
        except MmDynError as e:
            out.message = f"the plan could not be linearised: {e}"
            break
        out.linearizations += 1
        g = nc.gradient
        if g is None or not np.isfinite(g).all():
            out.message = "a segment could not be linearised (its flow is singular there)"
            break
        gnorm = float(np.linalg.norm(g))
        out.gradient_norms.append(gnorm)
        if gnorm == 0.0:
            out.success, out.message = True, "zero gradient"
            break
        if previous is not None:
            nc_old, g_old, s_old = previous
            R = _rotation(nc, nc_old)
            pairs = [(R @ s, R @ y) for s, y in pairs]
            s, y = R @ s_old, g - R @ g_old
            if float(s @ y) > 1e-8 * float(np.linalg.norm(s) * np.linalg.norm(y)):
                pairs = [*pairs, (s, y)][-max(1, int(memory)) :]
        d = _two_loop(g, pairs, step)
        slope = float(g @ d)
        if not slope < 0.0:  # not a descent direction: forget the pairs
            pairs = []
            d = -step * g / gnorm
            slope = float(g @ d)
        # a steepest-descent step (no pairs) has its own length, ``step``: tried in full first
        first_alpha = min(1.0, STEP_GROWTH * last_alpha) if pairs else 1.0
        alpha, found = first_alpha, False
        for _ in range(LINE_SEARCH_TRIALS):
            out.evaluations += 1
            # V_o is a running integral of μV ≥ 0, so a trial is known to be rejected (and the next
            # alpha to be 0.1 alpha, the interpolation's lower clamp) once its running cost passes
            # v + cutoff |slope| alpha: it stops there instead of integrating the rest of the plan
            limit = v - cutoff * slope * alpha
            cut = False
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    trial_runs, _, used = planner._integrate(
                        alpha * d, record=False, coordinates=nc, cost_limit=min(penalty, limit)
                    )
                trial = float(sum(r.cost for r in trial_runs))
            except CostLimitError:
                trial, cut = math.inf, limit <= penalty
            except MmDynError:
                trial, cut = math.inf, False
            if not math.isfinite(trial):
                if cut:
                    out.cut_evaluations += 1
                else:
                    out.failed_evaluations += 1
                alpha *= 0.1
                continue
            if trial <= v + ARMIJO * alpha * slope:
                found = True
                break
            # the minimiser of the quadratic through V_o(0), its slope and V_o(alpha), kept in [0.1, 0.5] alpha
            a_min = -slope * alpha * alpha / (2.0 * (trial - v - slope * alpha))
            alpha = min(max(a_min, 0.1 * alpha), 0.5 * alpha)
        if not found:
            out.message = "the line search found no decrease along the L-BFGS direction"
            break
        previous = (nc, g, alpha * d)
        last_alpha = alpha
        out.steps.append(alpha)
        runs = trial_runs
        decrease = v - trial
        x, v = np.array(used, dtype=float), trial
        out.parameters, out.cost = x, v
        out.history.append(v)
        out.iterations += 1
        bar.update(1, V_o=v, gradient=f"{gnorm:.3g}")
        if callback is not None:
            callback(np.array(x), v)
        if decrease < ftol * abs(v):
            if first_alpha < 1.0:
                # the small decrease may be the capped first trial's: the next line search starts
                # at the unit step, and only a small decrease from there ends the search
                last_alpha = 1.0
                continue
            out.success, out.message = True, f"an iteration lowered V_o by less than ftol = {ftol:g} (relative)"
            break
    else:
        out.message = f"maximum number of iterations ({int(maxiter)}) reached"
    bar.close()
    return out


__all__ = ["ARMIJO", "CUTOFF", "LINE_SEARCH_TRIALS", "STEP_GROWTH", "LBFGSOutcome", "lbfgs"]
