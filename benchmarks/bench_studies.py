"""Throughput of mm_dyn.studies: runs per second serially and on a local Dask cluster of 1 and 2 workers.

Run ``python benchmarks/bench_studies.py [--runs N] [--t-final S]``. One study of N
closed-loop runs (Section 5.2 set-up, ±30 % mass scaling, sliding mode and computed
torque on the line) is executed

- directly: the same runs as plain ``mm_dyn.simulate`` calls (the floor, no study code);
- serially through :func:`mm_dyn.studies.run_study` (``scheduler="serial"``);
- on a ``LocalCluster`` of 1 and of 2 worker processes, started and warmed up before the
  clock starts (cluster start-up is printed separately), and closed before the in-process
  figures are taken (a live scheduler's event loop would share this process's GIL);
- on a plain ``concurrent.futures.ProcessPoolExecutor`` of 1 and of 2 processes running the
  same :func:`~mm_dyn.studies.runner.run_one` calls (warmed up likewise): no Dask at all, so
  what two processes gain on this machine whoever schedules them, the ceiling for Dask's 2 workers;

the four interleaved, ``--repeat`` times, keeping the best of each (a shared machine's load
comes and goes).

It prints runs/s, the speed-up over serial, and the per-run overhead of going through
Dask, (T_dask,1 - T_serial) / N and (T_dask,1 - T_pool,1) / N (the second leaves out what
any second process costs), as a fraction of the wall time of one 10 s run. The
machine's load average is printed with the figures (a shared machine skews them).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import mm_dyn
from mm_dyn.studies import StudySpec, dask_client, run_study, study_tasks
from mm_dyn.studies.runner import build_controller, reference, run_one


def study(runs: int, t_final: float) -> StudySpec:
    return StudySpec.from_dict(
        {
            "name": "bench",
            "plant": {"robot": "omni_3dof"},
            "controllers": {"sm": {"kind": "sliding_mode"}, "ct": {"kind": "computed_torque"}},
            "references": ["line"],
            "t_final": t_final,
            "dt": 0.002,
            "samples": runs // 2,
            "seed": 1,
            "conditions": [{"kind": "scale", "parameter": "mass", "bodies": "all", "low": 0.7, "high": 1.3}],
        }
    )


def direct(spec: StudySpec) -> float:
    """Seconds of the same number of plain simulate() calls (nominal plant: the floor)."""
    est, plant = mm_dyn.load("omni_3dof"), mm_dyn.load("omni_3dof")
    ref = reference("line")
    q0 = est.neutral()
    q0[est.independent_indices] = ref.position(0.0)
    start = time.perf_counter()
    for _ in range(spec.samples):
        for c in spec.controllers:
            mm_dyn.simulate(plant, build_controller(c, est, ref), q0, np.zeros(est.nv), spec.t_final, spec.dt)
    return time.perf_counter() - start


def pooled(pool: ProcessPoolExecutor, spec: StudySpec) -> list[dict]:
    """The study's runs as plain run_one calls on a process pool (no Dask), in task order."""
    js = spec.to_json()
    return list(pool.map(run_one, *zip(*[(js, *t) for t in study_tasks(spec)], strict=True)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--t-final", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=3, help="interleaved repeats; the best of each is kept")
    args = ap.parse_args()
    spec = study(args.runs, args.t_final)
    n = spec.samples * len(spec.controllers)
    print(f"{n} runs of {spec.t_final:g} s (dt = {spec.dt:g} s, RK4), {os.cpu_count()} cores, best of {args.repeat}")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    best: dict[str, float] = {}
    starts: dict[str, float] = {}
    reference_records = run_study(spec, None, scheduler="serial", progress=False).records.drop(columns="wall_time_s")

    def timed(name, f):
        t0 = time.perf_counter()
        r = f()
        best[name] = min(best.get(name, np.inf), time.perf_counter() - t0)
        if hasattr(r, "records"):
            assert r.records.drop(columns="wall_time_s").equals(reference_records)  # same numbers anywhere
        elif isinstance(r, list):
            got = {x["run_id"]: x["ee_rms_m"] for x in r}
            assert got == dict(zip(reference_records.run_id, reference_records.ee_rms_m, strict=True))

    for _ in range(args.repeat):
        # in-process figures first, with no cluster alive (its scheduler thread would share this process's GIL)
        timed("plain simulate() calls", lambda: direct(spec))
        timed("study, serial", lambda: run_study(spec, None, scheduler="serial", progress=False))
        for w in (1, 2):
            name = f"study, local Dask cluster, {w} worker{'s' if w > 1 else ''}"
            t0 = time.perf_counter()
            with dask_client("local", w) as client:
                starts[name] = min(starts.get(name, np.inf), time.perf_counter() - t0)
                # warm up as a long-lived cluster would be: imports and first builds on every worker
                run_study(study(2 * w, 0.1), None, scheduler=client, progress=False)
                timed(name, lambda c=client: run_study(spec, None, scheduler=c, progress=False))
        for w in (1, 2):
            name = f"plain process pool, {w} process{'es' if w > 1 else ''} (no Dask)"
            t0 = time.perf_counter()
            with ProcessPoolExecutor(w, mp_context=multiprocessing.get_context("spawn")) as pool:
                pooled(pool, study(2 * w, 0.1))  # start-up and warm-up as for the clusters
                starts[name] = min(starts.get(name, np.inf), time.perf_counter() - t0)
                timed(name, lambda p=pool: pooled(p, spec))
    t_serial = best["study, serial"]
    one = study(2, 10.0).with_samples(1)
    t10 = direct(one) / 2  # one 10 s run (mean of SM and CT)
    print()
    print(f"{'execution':44s} {'wall [s]':>9s} {'runs/s':>8s} {'x serial':>9s} {'cluster start [s]':>18s}")
    for name, t in best.items():
        ts = starts.get(name)
        print(f"{name:44s} {t:9.2f} {n / t:8.2f} {t_serial / t:9.2f} {'' if ts is None else f'{ts:18.2f}'}")
    t_dask1 = best["study, local Dask cluster, 1 worker"]
    overhead = (t_dask1 - t_serial) / n
    overhead_pool = (t_dask1 - best["plain process pool, 1 process (no Dask)"]) / n
    print()
    print(f"one 10 s run (plain simulate, mean of SM and CT): {t10:.2f} s")
    print(
        f"Dask per-run overhead (T_1 worker - T_serial) / N: {overhead * 1e3:.1f} ms "
        f"= {overhead / t10:.2%} of a 10 s run"
    )
    print(
        f"Dask per-run overhead over a 1-process pool (T_1 worker - T_pool,1) / N: {overhead_pool * 1e3:.1f} ms "
        f"= {overhead_pool / t10:.2%} of a 10 s run"
    )
    speedup = t_serial / best["study, local Dask cluster, 2 workers"]
    ceiling = t_serial / best["plain process pool, 2 processes (no Dask)"]
    print(f"2 workers / serial throughput: {speedup:.2f}x (target >= 1.7x)")
    print(f"2 plain processes / serial throughput: {ceiling:.2f}x (what this machine gives two processes)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
