"""Wall time of the planner on the double task of Eq. (53): one plan evaluation and the whole search.

Run: ``python benchmarks/bench_planning.py [--generic] [--repeat N]``. Prints the
figures; the target for the search is 30 s on one core. The search is the one of
``mm-dyn reproduce planning``: a coarse direct transcription, the arcs fitted
through it, Powell in node coordinates. ``--generic`` also times the search from
the gradient-projection start (no transcription).
"""

from __future__ import annotations

import argparse
import time

from mm_dyn.experiments.planning import SETTINGS, make_planner
from mm_dyn.planning import transcribe


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=5, help="repetitions of the single evaluation")
    ap.add_argument("--generic", action="store_true", help="also time the search from the gradient-projection start")
    args = ap.parse_args()

    planner = make_planner()
    print(f"double task of Eq. (53) on planar_2dof: segments {planner.segments}, {planner.n_parameters} parameters")
    initial = planner.evaluate_pseudoinverse()
    st = SETTINGS["start"]
    t0 = time.perf_counter()
    coarse = transcribe(planner, intervals=st["intervals_per_task"], method=st["method"], initial=initial)
    t_coarse = time.perf_counter() - t0
    x, info = planner.starting_values(coarse)
    t_fit = time.perf_counter() - t0 - t_coarse
    times = []
    for _ in range(args.repeat):
        planner._cache = None  # time a full integration, not the cached prefix
        t1 = time.perf_counter()
        v = planner.cost(x)
        times.append(time.perf_counter() - t1)
    print(f"one plan evaluation (search settings): {1e3 * min(times):.1f} ms (V_o = {v:.4f})")
    print(
        f"coarse transcription ({st['intervals_per_task']} intervals/task): {t_coarse:.2f} s "
        f"(V_o = {coarse.cost:.4f}); arcs fitted through it: {t_fit:.2f} s (V_o = {info['fit_cost']:.4f})"
    )
    t0 = time.perf_counter()
    coarse = transcribe(planner, intervals=st["intervals_per_task"], method=st["method"], initial=initial)
    result = planner.optimize(start=coarse, progress=False, **SETTINGS["powell"])
    wall = time.perf_counter() - t0
    print(
        f"search (coarse transcription + fit + Powell): {wall:.1f} s, {result.evaluations} plan evaluations, "
        f"V_o {result.start_cost:.4f} -> {result.final_cost:.4f} (target: under 30 s)"
    )
    tr = transcribe(planner, intervals=SETTINGS["transcription"]["intervals_per_task"], initial=initial)
    print(f"reference transcription ({tr.intervals[0]} intervals/task): {tr.wall_time:.1f} s, V_o = {tr.cost:.4f}")
    print(f"search optimum minus reference: {100 * (result.final_cost - tr.cost) / tr.cost:+.3f} %")
    if args.generic:
        t0 = time.perf_counter()
        generic = planner.optimize(
            coordinates=SETTINGS["powell"]["coordinates"], progress=False, **SETTINGS["generic_start"]
        )
        wall = time.perf_counter() - t0
        print(
            f"search from the gradient-projection start: {wall:.1f} s, {generic.evaluations} plan evaluations, "
            f"V_o {generic.start_cost:.4f} -> {generic.final_cost:.4f} "
            f"({100 * (generic.final_cost - tr.cost) / tr.cost:+.2f} % against the reference)"
        )


if __name__ == "__main__":
    main()
