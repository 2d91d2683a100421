"""``mm-dyn reproduce all``: the experiments as parallel processes, with a status line every few seconds.

The experiments are independent, so each runs as its own ``mm-dyn reproduce NAME``
process (at most ``jobs`` at once, the longest first and the others at a lower
priority, so that they fill what it leaves of the cores, each with one BLAS thread:
:data:`BLAS_THREAD_VARIABLES`) writing its output to ``OUT/NAME/log.txt``. While they
run, a status line names each one's state and its last line of output (the planner's
search progress, say), at most every :data:`~mm_dyn.progress.LINE_INTERVAL_S` seconds;
when one ends, its output (tables, verdicts) is printed whole, with the time it took.
A failed experiment fails the command, after the others have finished.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..progress import LINE_INTERVAL_S

#: Environment variables that size the BLAS thread pools; each job gets one thread unless they are set.
BLAS_THREAD_VARIABLES: tuple[str, ...] = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

#: Niceness added to every experiment process but the longest one's.
LOWER_PRIORITY = 10

#: Expected order of run times, longest first (an unknown experiment runs after these).
LONGEST_FIRST: tuple[str, ...] = ("planning", "mpc", "two-step", "sliding-mode", "robustness", "check")


@dataclass
class Job:
    """One experiment process."""

    name: str
    argv: list[str]
    log: Path
    #: Added niceness of the process (0: normal priority).
    nice: int = 0
    process: subprocess.Popen | None = None
    start: float = 0.0
    wall_time: float | None = None
    returncode: int | None = None
    _handle: object = field(default=None, repr=False)

    def last_line(self) -> str:
        try:
            text = self.log.read_text(errors="replace")
        except OSError:
            return ""
        lines = [ln.strip() for ln in text.replace("\r", "\n").splitlines() if ln.strip()]
        return lines[-1][:100] if lines else ""


def _command(name: str, out: Path, html: bool, quick: bool) -> list[str]:
    argv = [sys.executable, "-m", "mm_dyn.cli"]
    if name == "check":
        return [*argv, "check", "--out", str(out)]
    argv += ["reproduce", name, "--out", str(out)]
    if html:
        argv.append("--html")
    if quick:
        argv.append("--quick")
    return argv


def default_jobs() -> int:
    """Processes to run at once: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def run_all(
    names: Sequence[str], out: Path, *, html: bool = False, quick: bool = False, jobs: int | None = None
) -> dict[str, float]:
    """Run the experiments ``names`` (and the model checks, as ``"check"``) in parallel processes.

    Args:
        names: Experiment names (``mm-dyn reproduce NAME``), or ``"check"`` for ``mm-dyn check``.
        out: Output directory; experiment ``NAME`` writes to ``out/NAME``.
        html: Pass ``--html`` to the experiments.
        quick: Pass ``--quick`` to the experiments.
        jobs: Processes at once (default: the cores available).

    Returns:
        Wall time of each experiment [s].

    Raises:
        ExperimentError: one or more experiments failed (their names and logs in the message).
    """
    jobs = default_jobs() if jobs is None else max(1, int(jobs))
    order = sorted(names, key=lambda n: LONGEST_FIRST.index(n) if n in LONGEST_FIRST else len(LONGEST_FIRST))
    pending = []
    for k, name in enumerate(order):
        target = out / name
        target.mkdir(parents=True, exist_ok=True)
        # The longest job decides the wall time: the others run at a lower priority, so that they
        # use what it leaves of the cores instead of slowing it down.
        nice = 0 if k == 0 else LOWER_PRIORITY
        pending.append(Job(name, _command(name, target, html, quick), target / "log.txt", nice=nice))
    print(f"running {', '.join(order)} as {min(jobs, len(order))} parallel processes (logs: {out}/NAME/log.txt)")
    return run_jobs(pending, jobs)


def run_jobs(pending: list[Job], jobs: int, interval: float = LINE_INTERVAL_S) -> dict[str, float]:
    """Run processes, ``jobs`` at once in the given order, with a status line every ``interval`` seconds.

    Returns:
        Wall time of each job [s].

    Raises:
        ExperimentError: one or more jobs exited with a non-zero status (after all have ended).
    """
    from ..exceptions import ExperimentError  # noqa: PLC0415

    pending = list(pending)
    order = [j.name for j in pending]
    env = dict(os.environ, MPLBACKEND=os.environ.get("MPLBACKEND", "Agg"), PYTHONUNBUFFERED="1")
    # The jobs fill the cores as processes: a BLAS thread pool in each would only oversubscribe them
    # (the planning experiment's transcription took 136 s beside the others instead of 11 s alone).
    for var in BLAS_THREAD_VARIABLES:
        env.setdefault(var, "1")
    running: list[Job] = []
    done: list[Job] = []
    start = time.perf_counter()
    last_status = start
    sys.stdout.flush()
    try:
        while pending or running:
            while pending and len(running) < jobs:
                job = pending.pop(0)
                job._handle = open(job.log, "w")  # noqa: SIM115 - closed when the job ends
                # a session of its own, so that stopping the job stops the processes it started too
                job.process = subprocess.Popen(
                    job.argv,
                    stdout=job._handle,
                    stderr=subprocess.STDOUT,
                    env=env,
                    start_new_session=True,
                    preexec_fn=(lambda k=job.nice: os.nice(k)) if job.nice else None,
                )
                job.start = time.perf_counter()
                running.append(job)
            time.sleep(0.2)
            for job in list(running):
                code = job.process.poll()
                if code is None:
                    continue
                job.returncode, job.wall_time = code, time.perf_counter() - job.start
                job._handle.close()
                running.remove(job)
                done.append(job)
                state = "done" if code == 0 else f"FAILED (exit status {code})"
                print(f"\n== {job.name}: {state} in {job.wall_time:.1f} s ==")
                print(job.log.read_text(errors="replace").rstrip())
                sys.stdout.flush()
            now = time.perf_counter()
            if running and now - last_status >= interval:
                last_status = now
                parts = [f"{j.name} {now - j.start:.0f} s: {j.last_line() or 'starting'}" for j in running]
                waiting = f" | waiting: {', '.join(j.name for j in pending)}" if pending else ""
                print(f"[{now - start:5.0f} s] " + " | ".join(parts) + waiting)
                sys.stdout.flush()
    except BaseException:
        # Ctrl-C or an error here: the experiment processes must not outlive the command
        for job in running:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(job.process.pid, signal.SIGTERM)
        for job in running:
            job.process.wait()
            job._handle.close()
        raise
    total = time.perf_counter() - start
    times = {j.name: j.wall_time for j in done}
    print("\n" + ", ".join(f"{n} {times[n]:.1f} s" for n in order) + f"; all done in {total:.1f} s")
    failed = {j.name: str(j.log) for j in done if j.returncode != 0}
    if failed:
        raise ExperimentError(failed)
    return times


__all__ = ["LONGEST_FIRST", "LOWER_PRIORITY", "Job", "default_jobs", "run_all", "run_jobs"]
