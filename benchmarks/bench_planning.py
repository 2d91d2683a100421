"""Wall time of the planner on the double task of Eq. (53): one plan evaluation and the whole search.

Run: ``python benchmarks/bench_planning.py [--generic] [--repeat N]``. Prints the
figures; the target for the search is 30 s on one core. One linearisation of the node
coordinates is timed with the segment runs on shared steps and apart, alternately. The
search is the one of ``mm-dyn reproduce planning``: a coarse direct transcription, the
arcs fitted through it, Powell in node coordinates. ``--generic`` also times the search from
the gradient-projection start (no transcription): L-BFGS as the experiment runs it,
and beside it, in the same run, Powell with the rounds the experiment used before
(:data:`POWELL_GENERIC`).

``--against SRC`` times only one plan evaluation, here and in a second source tree
SRC (a checkout of another revision, e.g. a git worktree of main), alternately in two
worker processes, and says whether both give the same V_o to the last bit.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mm_dyn.experiments.planning import SETTINGS, make_planner
from mm_dyn.planning import NodeCoordinates, transcribe


def _evaluation_worker() -> None:
    """Answer "N" on stdin with the shortest of N plan evaluations [ms] and V_o (hex) on stdout."""
    planner = make_planner()
    st = SETTINGS["start"]
    initial = planner.evaluate_pseudoinverse()
    coarse = transcribe(planner, intervals=st["intervals_per_task"], method=st["method"], initial=initial)
    x, _ = planner.starting_values(coarse)
    print("ready", flush=True)
    for line in sys.stdin:
        times = []
        for _ in range(int(line)):
            planner._cache = None  # a full integration, not the cached prefix
            t1 = time.perf_counter()
            v = planner.cost(x)
            times.append(time.perf_counter() - t1)
        print(f"{1e3 * min(times):.3f} {v.hex()}", flush=True)


def _compare(against: str, rounds: int, repeat: int) -> None:
    """One plan evaluation timed here and in the tree ``against``, alternately."""
    trees = {"baseline": str(Path(against).resolve()), "this tree": str(Path(__file__).resolve().parents[1])}
    workers = {}
    with tempfile.TemporaryDirectory() as cwd:  # not the repository: its mm_dyn would shadow PYTHONPATH's
        for name, root in trees.items():
            env = dict(os.environ, PYTHONPATH=root)
            workers[name] = subprocess.Popen(
                [sys.executable, str(Path(__file__).resolve()), "--worker"],
                cwd=cwd,
                env=env,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
            )
            if workers[name].stdout.readline().strip() != "ready":
                raise RuntimeError(f"the worker of {root} did not start")
        best = {name: float("inf") for name in workers}
        values = {}
        for i in range(rounds):
            line = []
            for name, w in workers.items():
                w.stdin.write(f"{repeat}\n")
                w.stdin.flush()
                ms, values[name] = w.stdout.readline().split()
                best[name] = min(best[name], float(ms))
                line.append(f"{name} {float(ms):.1f} ms")
            print(f"round {i + 1}: " + ", ".join(line), flush=True)
        for w in workers.values():
            w.stdin.close()
            w.wait()
    b, n = best["baseline"], best["this tree"]
    same = values["baseline"] == values["this tree"]
    print(f"one plan evaluation: baseline {b:.1f} ms, this tree {n:.1f} ms (shortest of each): {b / n:.2f}x")
    print(f"V_o {float.fromhex(values['this tree']):.10f}: {'bitwise the same' if same else 'DIFFERENT'} in both trees")


#: The search from the gradient-projection start as ``mm-dyn reproduce planning`` ran it before L-BFGS:
#: Powell in node coordinates, re-linearised every 30 evaluations until a round gains less than 0.1 %.
POWELL_GENERIC: dict = {
    "start": "gradient-projection",
    "coordinates": "nodes",
    "rounds": 40,
    "maxiter": 1,
    "maxfev": 30,
    "round_tol": 1e-3,
    "step": 0.01,
    "xtol": 1e-3,
    "ftol": 1e-6,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=5, help="repetitions of the single evaluation")
    ap.add_argument("--generic", action="store_true", help="also time the search from the gradient-projection start")
    ap.add_argument("--against", metavar="SRC", help="time one plan evaluation here and in source tree SRC")
    ap.add_argument("--rounds", type=int, default=6, help="alternations of --against")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        _evaluation_worker()
        return
    if args.against:
        _compare(args.against, args.rounds, args.repeat)
        return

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
    lin = {}
    for _ in range(args.repeat):  # alternately, so that both see the same host
        for shared in (True, False):
            t1 = time.perf_counter()
            NodeCoordinates.linearize(planner, x, differences="forward", shared_steps=shared)
            lin[shared] = min(lin.get(shared, float("inf")), time.perf_counter() - t1)
    print(
        f"one linearisation (forward differences, L-BFGS's): {1e3 * lin[True]:.0f} ms with shared steps, "
        f"{1e3 * lin[False]:.0f} ms with each segment run apart ({lin[False] / lin[True]:.2f}x; shortest of each)"
    )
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
        for label, settings in (("L-BFGS", SETTINGS["generic_start"]), ("Powell", POWELL_GENERIC)):
            t0 = time.perf_counter()
            generic = planner.optimize(progress=False, **settings)
            wall = time.perf_counter() - t0
            linearizations = generic.info.get("linearizations") or len(generic.info.get("rounds", ()))
            print(
                f"search from the gradient-projection start, {label}: {wall:.1f} s, {generic.evaluations} plan "
                f"evaluations and {linearizations} linearisations, V_o {generic.start_cost:.4f} -> "
                f"{generic.final_cost:.4f} ({100 * (generic.final_cost - tr.cost) / tr.cost:+.3f} % against the "
                "reference)"
            )


if __name__ == "__main__":
    main()
