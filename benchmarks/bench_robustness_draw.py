"""CPU cost of one draw of ``mm-dyn reproduce robustness``: its four closed-loop runs, as a study runs them.

Run ``python benchmarks/bench_robustness_draw.py [--t-final S] [--draw I]``. It builds the
robustness study (Section 5.2 set-up, every mass, inertia and damping coefficient scaled
within ±30 %), runs the draw's four runs (sliding mode and computed torque, line and
circle) through :func:`mm_dyn.studies.run_one` in this process, after one warm-up run that
loads the robots, and prints each run's wall and CPU time and the draw's CPU time.

``PYTHONPATH=OTHER_TREE python benchmarks/bench_robustness_draw.py`` times another checkout
of mm-dyn, for a before/after comparison on the same machine.
"""

from __future__ import annotations

import argparse
import os
import time

from mm_dyn.experiments import robustness
from mm_dyn.studies import run_one


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=robustness.SETTINGS["t_final_s"], help="run length [s]")
    ap.add_argument("--draw", type=int, default=0, help="index of the draw of the conditions")
    args = ap.parse_args()
    s = robustness.SETTINGS
    spec = robustness.study(s["box"], args.draw + 1, s["seed_inside"], args.t_final, "bench")
    spec_json = spec.to_json()
    run_one(spec_json, args.draw, "line", "computed_torque")  # warm-up: the robots are built once per process
    print(f"draw {args.draw} of the ±{s['box']:.0%} study, runs of {args.t_final:g} s")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"  {'reference':10s} {'controller':16s} {'wall [s]':>9s} {'CPU [s]':>8s} {'status':>8s}")
    cpu_total = 0.0
    for ref in spec.references:
        for ctrl in spec.controllers:
            wall, cpu = time.perf_counter(), time.process_time()
            record = run_one(spec_json, args.draw, ref, ctrl.name)
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            cpu_total += cpu
            print(f"  {ref:10s} {ctrl.name:16s} {wall:9.2f} {cpu:8.2f} {record['status']:>8s}")
    print(f"CPU per draw: {cpu_total:.1f} s")


if __name__ == "__main__":
    main()
