"""Wall time of the planner on the double task of Eq. (53): one plan evaluation and the whole Powell search.

Run: ``python benchmarks/bench_planning.py [--maxfev N] [--rounds R]``. Prints the
figures; the target for the search is 30 s on one core.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mm_dyn.experiments.planning import SETTINGS, make_planner


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--maxfev", type=int, default=SETTINGS["powell"]["maxfev"], help="plan evaluations per round")
    ap.add_argument("--maxiter", type=int, default=SETTINGS["powell"]["maxiter"], help="Powell iterations per round")
    ap.add_argument("--rounds", type=int, default=SETTINGS["powell"]["rounds"], help="preconditioned Powell rounds")
    ap.add_argument("--repeat", type=int, default=5, help="repetitions of the single evaluation")
    args = ap.parse_args()

    planner = make_planner()
    print(f"double task of Eq. (53) on planar_2dof: segments {planner.segments}, {planner.n_parameters} parameters")
    x = np.zeros(planner.n_parameters)
    times = []
    for _ in range(args.repeat):
        planner._cache = None  # time a full integration, not the cached prefix
        t0 = time.perf_counter()
        v = planner.cost(x)
        times.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    plan = planner.evaluate_pseudoinverse()
    t_pinv = time.perf_counter() - t0
    print(f"one plan evaluation (search settings, zero initial values): {1e3 * min(times):.1f} ms (V_o = {v:.4f})")
    print(f"initial solution, recorded ({len(plan.t)} samples): {1e3 * t_pinv:.1f} ms (V_o = {plan.total_cost:.4f})")
    p = SETTINGS["powell"]
    t0 = time.perf_counter()
    result = planner.optimize(
        maxiter=args.maxiter, maxfev=args.maxfev, rounds=args.rounds, xtol=p["xtol"], ftol=p["ftol"], progress=False
    )
    wall = time.perf_counter() - t0
    print(
        f"Powell search: {wall:.1f} s, {result.evaluations} plan evaluations "
        f"({1e3 * wall / max(result.evaluations, 1):.1f} ms each), {result.iterations} iterations; "
        f"V_o {result.initial_cost:.4f} -> {result.final_cost:.4f} (target: under 30 s)"
    )


if __name__ == "__main__":
    main()
