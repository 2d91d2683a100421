"""Where the runs of a study execute: in-process, a local Dask cluster, or an existing one.

``scheduler`` selects it:

- ``"serial"``: one after the other in this process;
- ``"local"``: a ``dask.distributed.LocalCluster`` of ``workers`` processes (default:
  the number of cores), one thread each (the simulation holds the GIL), without the
  workers' statistical profiler (it costs ~30 % of a run) and with the workers' event
  loops woken less often (:data:`LOCAL_CLUSTER_CONFIG`), closed afterwards;
- ``"auto"`` (default): serial for at most :data:`SERIAL_MAX_RUNS` runs, else ``"local"``;
- an address ``"tcp://host:8786"`` or a ``dask.distributed.Client``: that cluster's workers.

Workers receive the study's JSON description and rebuild the robots themselves, never a
live Pinocchio object. Each run is a task with a deterministic key; records are
collected as they complete, so a run that a lost worker was computing is simply
recomputed by the scheduler on another worker, and arrives once.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
from collections.abc import Callable, Iterator, Sequence

from ..exceptions import InvalidArgumentError
from .errors import require
from .runner import run_id, run_one

#: ``"auto"`` runs at most this many runs in-process, more on a local cluster.
SERIAL_MAX_RUNS = 4
MODES: tuple[str, ...] = ("auto", "local", "serial")

#: Dask settings of the clusters that :func:`dask_client` starts. A run holds its worker's GIL
#: for seconds; every wake-up of the worker's event loop (a tick every 20 ms, a resource sample
#: every 500 ms by default) takes the GIL from it, and with every core busy the run may then wait
#: for the operating system to schedule it again (on a 2-core machine the gain was within the
#: machine's run-to-run noise). The statistical profiler (a stack sample every 10 ms) cost ~30 %
#: of a run. The dashboard's resource plots refresh every 10 s.
#: A worker-saturation of 1 sends a worker its next run only when it is free: with Dask's 1.1 a
#: one-thread worker holds a second run in its own queue, which at the end of a study can wait
#: there behind a long run while another worker idles.
LOCAL_CLUSTER_CONFIG: dict[str, object] = {
    "distributed.worker.profile.enabled": False,
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "10s",
}


def _lost_record(task, exc: BaseException) -> dict:
    draw, ref, ctrl = task
    return {
        "run_id": run_id(draw, ref, ctrl),
        "draw": int(draw),
        "reference": ref,
        "controller": ctrl,
        "status": "error",
        "diverged": False,
        "error_type": type(exc).__name__,
        "error": f"the cluster could not compute this run: {exc}",
        "t_end_s": float("nan"),
    }


def resolve_mode(scheduler, n_runs: int) -> str:
    """``"serial"``, ``"local"`` or ``"client"`` for a ``scheduler`` argument."""
    if scheduler is None or scheduler == "auto":
        return "serial" if n_runs <= SERIAL_MAX_RUNS else "local"
    if scheduler in ("serial", "local"):
        return scheduler
    if isinstance(scheduler, str):
        if "://" not in scheduler and ":" not in scheduler:
            raise InvalidArgumentError(
                "scheduler", scheduler, f"one of {MODES}, a scheduler address 'tcp://host:port' or a Client"
            )
        return "client"
    if type(scheduler).__name__ == "Client":
        return "client"
    raise InvalidArgumentError(
        "scheduler", scheduler, f"one of {MODES}, a scheduler address 'tcp://host:port' or a Client"
    )


@contextlib.contextmanager
def dask_client(scheduler, workers: int | None = None):
    """A ``dask.distributed.Client`` for ``"local"`` (a new cluster), an address, or a Client (kept open)."""
    distributed = require("distributed")  # before dask.config.set: its defaults must outlive the block
    if scheduler == "local" or scheduler is None or scheduler == "auto":
        import dask

        n = workers or os.cpu_count() or 1
        with dask.config.set(LOCAL_CLUSTER_CONFIG):  # the workers inherit the settings at their start
            cluster = distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
            )
        client = distributed.Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()
    elif isinstance(scheduler, str):
        client = distributed.Client(scheduler)
        try:
            yield client
        finally:
            client.close()
    else:
        yield scheduler


def execute(
    spec_json: str,
    tasks: Sequence[tuple[int, str, str]],
    *,
    scheduler=None,
    workers: int | None = None,
    on_client: Callable | None = None,
) -> Iterator[dict]:
    """Run the tasks (draw, reference, controller) and yield their records as they complete.

    Args:
        spec_json: :meth:`~mm_dyn.studies.StudySpec.to_json` of the study.
        tasks: The runs to compute.
        scheduler: See the module docstring.
        workers: Number of local workers (``"local"`` only; default: the cores).
        on_client: Called with the Client once it is connected (e.g. to show its dashboard).

    Yields:
        One record per task (in completion order), also for a run the cluster failed to compute.
    """
    mode = resolve_mode(scheduler, len(tasks))
    if mode == "serial" or not tasks:
        for draw, ref, ctrl in tasks:
            yield run_one(spec_json, draw, ref, ctrl)
        return
    distributed = require("distributed")
    token = hashlib.sha1(spec_json.encode()).hexdigest()[:12]
    with dask_client("local" if mode == "local" else scheduler, workers) as client:
        if on_client is not None:
            on_client(client)
        futures = {}
        for task in tasks:
            fut = client.submit(run_one, spec_json, *task, key=f"mm-dyn-run-{token}-{run_id(*task)}", pure=False)
            futures[fut.key] = (fut, task)
        try:
            for fut in distributed.as_completed([f for f, _ in futures.values()]):
                task = futures[fut.key][1]
                try:
                    rec = fut.result()
                except Exception as exc:  # e.g. KilledWorker after repeated worker losses
                    rec = _lost_record(task, exc)
                fut.release()
                yield rec
        finally:
            for fut, _ in futures.values():
                fut.cancel()


__all__ = ["LOCAL_CLUSTER_CONFIG", "MODES", "SERIAL_MAX_RUNS", "dask_client", "execute", "resolve_mode"]
