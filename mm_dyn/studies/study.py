"""Run a study: check it, skip what is stored, execute the rest, checkpoint and save.

>>> from mm_dyn.studies import StudySpec, run_study
>>> spec = StudySpec.from_toml("payload.toml")            # doctest: +SKIP
>>> result = run_study(spec, "results/payload")           # doctest: +SKIP
>>> result.records.groupby("controller").ee_rms_m.describe()   # doctest: +SKIP

Running the same study again recomputes nothing; with more ``samples`` it computes
only the new draws (same seed stream); after an interruption it computes what is missing.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..progress import Progress
from .execution import execute, resolve_mode
from .records import RecordStore, to_frame
from .runner import run_id
from .spec import StudySpec


@dataclass
class StudyResult:
    """Outcome of :func:`run_study`.

    Attributes:
        spec: The study.
        records: One row per run (:mod:`mm_dyn.studies.records` column order).
        directory: Where they were saved (``None``: not saved).
        computed: Runs computed by this call.
        reused: Runs found in the stored records.
        mode: ``"serial"``, ``"local"`` or ``"client"``.
        wall_time_s: Seconds of this call.
    """

    spec: StudySpec
    records: object
    directory: Path | None
    computed: int
    reused: int
    mode: str
    wall_time_s: float

    @property
    def failed(self):
        """The records whose run diverged or raised."""
        return self.records[self.records.status != "ok"]


def study_tasks(spec: StudySpec) -> list[tuple[int, str, str]]:
    """Every run (draw, reference, controller) of the study, in record order."""
    return [(i, r, c.name) for i in range(spec.samples) for r in spec.references for c in spec.controllers]


def _in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    ip = shell.get_ipython() if shell is not None else None
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


def run_study(
    spec: StudySpec | dict | str | Path,
    out_dir: str | Path | None = None,
    *,
    scheduler=None,
    workers: int | None = None,
    progress: bool | None = None,
    checkpoint_s: float = 5.0,
) -> StudyResult:
    """Run the study's missing runs and return every record.

    Args:
        spec: A :class:`StudySpec`, its dict, or a TOML file.
        out_dir: Directory of the records (``records.parquet``, ``records.csv``, ``study.json``);
            ``None`` keeps them in memory only.
        scheduler: ``"auto"`` / ``None``, ``"serial"``, ``"local"``, a scheduler address or a
            ``dask.distributed.Client`` (:mod:`mm_dyn.studies.execution`).
        workers: Local workers (default: the cores).
        progress: Report progress (:class:`mm_dyn.progress.Progress`: a tqdm bar on a terminal
            or in a notebook, a line every few seconds otherwise, so that logs show it too);
            ``None`` (default): when more than one run is to be computed. In a notebook the Dask
            dashboard's link is printed too.
        checkpoint_s: Save the records at least this often [s] while running (with ``out_dir``).

    Returns:
        The :class:`StudyResult`.

    Raises:
        StudySpecError: a bad description (before any run).
        StudyMismatchError: ``out_dir`` holds records of another study (or records without study.json).
        InvalidArgumentError: ``out_dir`` cannot be created or written (checked before any run).
    """
    start = time.perf_counter()
    if isinstance(spec, str | Path):
        spec = StudySpec.from_toml(spec)
    elif isinstance(spec, dict):
        spec = StudySpec.from_dict(spec)
    spec.validate()
    store = RecordStore(out_dir) if out_dir is not None else None
    if store is not None:
        store.check_writable()  # before minutes of runs, not at the first save
    old = store.load(spec) if store is not None else to_frame([])
    expected = len(study_tasks(spec))

    def progress_of(n: int) -> dict:  # study.json: complete only once every run is stored
        return {"complete": n == expected, "expected_records": expected}

    done = set(old["run_id"]) if len(old) else set()
    records = old.to_dict("records") if len(old) else []
    tasks = [t for t in study_tasks(spec) if run_id(*t) not in done]
    mode = resolve_mode(scheduler, len(tasks))
    if progress is None:
        progress = len(tasks) > 1
    bar = None
    if progress and tasks:
        # a notebook's stderr is no terminal, but shows a tqdm widget
        bar = Progress(spec.name, len(tasks), "run", bar=True if _in_notebook() else None)

    def show_dashboard(client):
        if progress and _in_notebook():
            print(f"Dask dashboard: {client.dashboard_link}")

    last = time.perf_counter()
    computed = 0
    outcomes: dict[str, int] = {}  # records by status, shown beside the count
    try:
        for rec in execute(spec.to_json(), tasks, scheduler=scheduler, workers=workers, on_client=show_dashboard):
            if rec["run_id"] in done:  # cannot happen with deterministic keys; never store a run twice
                continue
            done.add(rec["run_id"])
            records.append(rec)
            computed += 1
            if bar is not None:
                outcomes[rec["status"]] = outcomes.get(rec["status"], 0) + 1
                bar.update(1, diverged=outcomes.get("diverged", 0), errors=outcomes.get("error", 0))
            if store is not None and time.perf_counter() - last >= checkpoint_s:
                store.save(to_frame(records), spec, csv=False, extra=progress_of(len(records)))
                last = time.perf_counter()
    except BaseException:  # Ctrl-C or a lost cluster: keep what was computed, for the next call
        if store is not None and computed:
            store.save(to_frame(records), spec, extra=progress_of(len(records)))
        raise
    finally:
        if bar is not None:
            bar.close()
    df = to_frame(records)
    if store is not None:
        store.save(df, spec, extra=progress_of(len(records)))
    return StudyResult(
        spec, df, store.directory if store else None, computed, len(old), mode, time.perf_counter() - start
    )


__all__ = ["StudyResult", "run_study", "study_tasks"]
