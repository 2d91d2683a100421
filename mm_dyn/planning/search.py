"""The search over the planner's free initial values (:meth:`Planner.optimize`): Powell's method or L-BFGS.

Every plan the search evaluates is the plan of some initial values [c; λ_g] of every
task or shooting segment (the paper's free parameters); the options choose where
the search starts, the method (Powell's, the paper's, or L-BFGS with the gradient of
:mod:`mm_dyn.planning.lbfgs`) and in which coordinates Powell moves (raw initial values,
or the node coordinates of :class:`~mm_dyn.planning.node_coordinates.NodeCoordinates`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from .._validation import as_vector
from ..exceptions import InvalidArgumentError, MmDynError, SimulationError
from ..progress import Progress
from .lbfgs import lbfgs
from .node_coordinates import DIFFERENCES, NodeCoordinates
from .plan import PlanningResult

#: Coordinates in which :meth:`Planner.optimize` lets Powell move.
SEARCH_COORDINATES: tuple[str, ...] = ("nodes", "initial-values")

#: Methods of :meth:`Planner.optimize`.
SEARCH_METHODS: tuple[str, ...] = ("powell", "l-bfgs")


class PowellSearch:
    """:meth:`optimize`, the search of :class:`~mm_dyn.planning.Planner` (a mixin: it calls the planner's
    :meth:`~mm_dyn.planning.Planner.starting_values`, ``cost``, ``evaluate`` and ``_integrate``)."""

    def optimize(
        self,
        x0=None,
        *,
        start: str | object = "zero",
        method: str = "powell",
        coordinates: str | None = None,
        maxiter: int | None = None,
        maxfev: int | None = None,
        xtol: float = 1e-3,
        ftol: float = 1e-6,
        direc: np.ndarray | None = None,
        precondition: bool | None = None,
        rounds: int = 1,
        round_tol: float = 1e-4,
        step: float = 0.1,
        memory: int = 10,
        differences: str = "forward",
        hessian_step: float = 1e-3,
        penalty: float | None = None,
        progress: bool | None = None,
        callback: Callable[[np.ndarray, float], None] | None = None,
    ) -> PlanningResult:
        """Search the initial values [c; λ_g](t0) of every segment: Powell's method, or L-BFGS.

        Every plan the search evaluates is the plan of some initial values (the
        paper's free parameters): it keeps the path and the no-slip constraint, and
        its V_o is integrated exactly. What the options change is where the search
        starts, how it steps and in which coordinates.

        Args:
            x0: Starting initial values (overrides ``start``).
            start: Where the search starts (see :meth:`starting_values`): ``"zero"``
                (default, the paper's), ``"gradient-projection"`` (the arcs fitted through
                a cheap local plan that descends β), or a motion to fit the arcs through
                (a coarse :func:`~mm_dyn.planning.transcribe` result, a :class:`Plan`, ...).
            method: ``"powell"`` (default, the paper's: scipy.optimize.minimize) or
                ``"l-bfgs"`` (:func:`mm_dyn.planning.lbfgs.lbfgs`: quasi-Newton steps in node
                coordinates, with the gradient from each iteration's linearisation; it takes
                ``maxiter`` (default 100), ``ftol``, ``step``, ``memory``, ``differences``,
                ``penalty``, and no Powell option).
            coordinates: ``"initial-values"`` (Powell's default, the paper's): Powell moves
                [c; λ_g] directly; ``"nodes"``: Powell moves the segment end
                configurations (:class:`~mm_dyn.planning.node_coordinates.NodeCoordinates`,
                re-linearised at the best plan every round), which keeps a change of
                one segment from dragging the later ones along when β is stiff and the
                task is cut into segments. Linearising costs 2(r+k) + 2(n-m)
                integrations of every segment per round.
            maxiter: Powell iterations (sweeps over all directions) per round; ``None``: SciPy's default.
            maxfev: Plan evaluations per round; ``None``: SciPy's default.
            xtol, ftol: SciPy's Powell tolerances (line-search step; relative cost decrease).
            direc: Initial direction set (rows); overrides ``step`` and ``precondition``.
            precondition: Start each round's Powell from the eigenvectors of a
                finite-difference Hessian of V_o in the search coordinates, each scaled by
                min(1, 1/sqrt(|eig|)) (n(n+1)/2 + n + 1 extra evaluations); ``None``: on
                for ``"initial-values"``, off for ``"nodes"`` (which start from ``step``
                times the unit vectors).
            rounds: Powell runs; each after the first restarts from the best plan
                (re-linearised, or with a new preconditioning Hessian); the rounds stop
                early once one lowers V_o by less than ``round_tol`` relative.
            round_tol: Relative decrease below which no further round is run.
            step: Length of the initial Powell directions in node coordinates [m or rad]; with
                ``"l-bfgs"``, of its steepest-descent steps.
            memory: L-BFGS curvature pairs kept.
            differences: ``"forward"`` or ``"central"`` differences of L-BFGS's linearisations.
            hessian_step: Step of the finite-difference Hessian.
            penalty: Cost returned for initial values whose plan meets a singular
                configuration or diverges, and the running cost at which a plan
                evaluation gives up (default: 2|V_o| + 1, V_o the lower of the starting plan's
                and the initial solution's; 2|V_o,start| + 1 where the starting plan costs more
                than that).
            progress: ``None`` or ``True`` (default): report progress (a tqdm bar on a terminal, a
                line every few seconds otherwise, :class:`mm_dyn.progress.Progress`); ``False``: silent.
            callback: Called after each Powell iteration with (initial values of the best plan, V_o).

        Returns:
            The :class:`PlanningResult`.

        Raises:
            InvalidArgumentError: an unknown ``start``, ``method``, ``coordinates`` or
                ``differences``, or ``coordinates="initial-values"`` with ``"l-bfgs"``.
        """
        from scipy.optimize import minimize

        if method not in SEARCH_METHODS:
            raise InvalidArgumentError("method", method, f"one of {SEARCH_METHODS}")
        if coordinates is None:
            coordinates = "nodes" if method == "l-bfgs" else "initial-values"
        if coordinates not in SEARCH_COORDINATES:
            raise InvalidArgumentError("coordinates", coordinates, f"one of {SEARCH_COORDINATES}")
        if method == "l-bfgs" and coordinates != "nodes":
            raise InvalidArgumentError(
                "coordinates",
                coordinates,
                "'nodes' with method='l-bfgs' (its gradient comes from the node linearisation)",
            )
        if differences not in DIFFERENCES:
            raise InvalidArgumentError("differences", differences, f"one of {DIFFERENCES}")
        start_time = time.perf_counter()
        initial_plan = self.evaluate_pseudoinverse()
        if x0 is None:
            x0, info = self.starting_values(start)
        else:
            x0, info = as_vector("x0", x0, self.n_parameters), {"start": "x0"}
        info["coordinates"] = coordinates
        info["method"] = method
        try:
            v_start = self.cost(x0)
        except MmDynError:
            v_start = math.inf
        v_init = min(v_start, initial_plan.total_cost)
        if penalty is None:
            # twice the better of the two starting plans: a plan costing more is of no use to the
            # search, and it stops there instead of integrating the rest (a diverging plan can
            # cost ten plans' integration before its running cost passes a higher bound); never
            # at or below the starting plan's own V_o, where a failed plan would look like progress
            penalty = 2.0 * abs(v_init) + 1.0
            if math.isfinite(v_start) and v_start >= penalty:
                penalty = 2.0 * abs(v_start) + 1.0
        info["penalty"] = float(penalty)
        if method == "l-bfgs":
            if not math.isfinite(v_start):
                raise SimulationError(
                    self.segment_list[0][2], "the plan of the starting initial values cannot be integrated"
                )
            out = lbfgs(
                self,
                x0,
                v_start,
                maxiter=100 if maxiter is None else int(maxiter),
                memory=memory,
                ftol=ftol,
                step=step,
                differences=differences,
                penalty=penalty,
                progress=progress,
                callback=callback,
            )
            info.update(
                linearizations=out.linearizations,
                cut_evaluations=out.cut_evaluations,
                differences=differences,
                memory=int(memory),
                gradient_norms=out.gradient_norms,
            )
            return self._result(
                out.parameters,
                x0,
                v_start,
                initial_plan,
                start_time,
                info,
                evaluations=out.evaluations,
                iterations=out.iterations,
                history=out.history,
                success=out.success,
                message=out.message,
                failed=out.failed_evaluations,
            )
        if precondition is None:
            precondition = coordinates == "initial-values"
        bar = Progress("Powell search", unit="plan", enabled=progress)
        bar.update(0, V_o=v_init)
        best_x = np.array(x0, dtype=float)
        best_v = v_start if math.isfinite(v_start) else math.inf
        state = {"evals": 0, "failed": 0, "repeated": 0, "best": best_v, "x": best_x}
        history: list[float] = [v_init]
        # the round's search coordinates, and the value (and failure) of every point of this round, by its
        # bytes: each of Powell's line searches asks again for the point it starts from
        current: dict = {"coordinates": None, "values": {}}

        def objective(z: np.ndarray) -> float:
            state["evals"] += 1
            key = np.asarray(z, dtype=float).tobytes()
            if key in current["values"]:
                val, failed = current["values"][key]
                state["repeated"] += 1
            else:
                try:
                    with np.errstate(over="ignore", invalid="ignore"):
                        runs, _, used = self._integrate(
                            z, record=False, cost_limit=penalty, coordinates=current["coordinates"]
                        )
                    val = float(sum(r.cost for r in runs))
                except MmDynError:
                    val, used = math.inf, None
                failed = not math.isfinite(val)
                if failed:
                    val = penalty
                elif val < state["best"]:
                    state["best"], state["x"] = val, used
                current["values"][key] = (val, failed)
            state["failed"] += failed
            bar.update(1, V_o=state["best"])
            return val

        def cb(xk: np.ndarray) -> None:
            history.append(state["best"])
            bar.update(0, iteration=len(history) - 1, V_o=state["best"])
            if callback is not None:
                callback(np.array(state["x"]), state["best"])

        nit, success, message = 0, False, ""
        round_info: list[dict] = []
        for _ in range(max(1, int(rounds))):
            v_before = state["best"]
            current["values"] = {}  # the points of a round are in that round's coordinates
            options: dict = {"xtol": xtol, "ftol": ftol}
            if maxiter is not None:
                options["maxiter"] = int(maxiter)
            if maxfev is not None:
                options["maxfev"] = int(maxfev)
            if coordinates == "nodes":
                try:
                    current["coordinates"] = NodeCoordinates.linearize(self, state["x"])
                except MmDynError:
                    current["coordinates"] = None  # the best plan cannot be linearised: raw initial values
                z0 = np.zeros(self.n_parameters) if current["coordinates"] is not None else np.array(state["x"])
                rinfo = {
                    "coordinates": "nodes" if current["coordinates"] is not None else "initial-values",
                    "condition": None
                    if current["coordinates"] is None
                    else [float(c) for c in current["coordinates"].condition],
                }
            else:
                z0 = np.array(state["x"])
                rinfo = {"coordinates": "initial-values"}
            if direc is not None:
                options["direc"] = np.asarray(direc, dtype=float)
            elif precondition:
                d = _preconditioned_directions(objective, z0, hessian_step, penalty)
                if d is not None:
                    options["direc"] = d
            if "direc" not in options and rinfo["coordinates"] == "nodes":
                options["direc"] = step * np.eye(self.n_parameters)
            objective(z0)
            evals_before = state["evals"]
            res = minimize(objective, z0, method="Powell", options=options, callback=cb)
            nit += int(res.nit)
            success, message = bool(res.success), str(res.message)
            rinfo.update(start_cost=v_before, final_cost=state["best"], evaluations=state["evals"] - evals_before)
            round_info.append(rinfo)
            if not math.isfinite(v_before) or v_before - state["best"] <= round_tol * abs(v_before):
                break
        bar.close()
        info["rounds"] = round_info
        info["repeated_evaluations"] = state["repeated"]
        return self._result(
            state["x"],
            x0,
            v_start,
            initial_plan,
            start_time,
            info,
            evaluations=state["evals"],
            iterations=nit,
            history=history,
            success=success,
            message=message,
            failed=state["failed"],
        )

    def _result(
        self,
        x_best,
        x0,
        v_start: float,
        initial_plan,
        start_time: float,
        info: dict,
        *,
        evaluations: int,
        iterations: int,
        history: list[float],
        success: bool,
        message: str,
        failed: int,
    ) -> PlanningResult:
        """The :class:`PlanningResult` of a search that ended at initial values ``x_best`` (the plan recorded)."""
        x_best = np.array(x_best, dtype=float)
        plan = self.evaluate(x_best)
        return PlanningResult(
            initial_cost=initial_plan.total_cost,
            start_cost=v_start,
            final_cost=plan.total_cost,
            evaluations=evaluations,
            iterations=iterations,
            wall_time=time.perf_counter() - start_time,
            plan=plan,
            initial_plan=initial_plan,
            parameters=x_best,
            initial_parameters=np.array(x0),
            history=history,
            success=success,
            message=message,
            failed_evaluations=failed,
            info=info,
        )


def _preconditioned_directions(fun, x: np.ndarray, h: float, penalty: float) -> np.ndarray | None:
    """Eigenvectors of a forward-difference Hessian of ``fun`` at x, scaled by min(1, 1/sqrt(|eig|)) (rows)."""
    n = x.size
    f0 = fun(x)
    fi = np.empty(n)
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        fi[i] = fun(x + e)
    H = np.empty((n, n))
    for i in range(n):
        for j in range(i, n):
            e = np.zeros(n)
            e[i] += h
            e[j] += h
            H[i, j] = H[j, i] = (fun(x + e) - fi[i] - fi[j] + f0) / (h * h)
    if not np.isfinite(H).all() or max(f0, fi.max()) >= penalty:
        return None
    w, V = np.linalg.eigh(0.5 * (H + H.T))
    scale = np.minimum(1.0, 1.0 / np.sqrt(np.maximum(np.abs(w), 1e-12)))
    return (V * scale).T


__all__ = ["SEARCH_COORDINATES", "SEARCH_METHODS", "PowellSearch"]
