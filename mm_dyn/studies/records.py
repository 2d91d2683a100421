"""Study records on disk: ``records.parquet`` and ``records.csv`` beside ``study.json``.

``study.json`` holds the study's description, the mm-dyn version and the time of every
update, so that the records can be extended (more draws of the same seed stream) or a
run that was interrupted resumed, without recomputing what exists. Files are written to
a temporary name and renamed, so that an interruption never leaves a half-written table;
``study.json``'s ``complete`` (with ``expected_records``) is true only once every run of the
study is stored, so that the records of an interrupted run are not taken for the results.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
from pathlib import Path

from ..exceptions import InvalidArgumentError
from .errors import StudyMismatchError, require

#: Columns that identify a run, then its outcome; conditions and metrics follow, sorted.
KEY_COLUMNS: tuple[str, ...] = ("run_id", "draw", "reference", "controller", "seed")
STATUS_COLUMNS: tuple[str, ...] = ("status", "diverged", "error_type", "error", "t_end_s")
_METRIC_PREFIXES = ("ee_", "joint_", "tau_", "slip_", "wall_")
#: The ground-contact columns of a record (mm_dyn.studies.runner.ground_record), metrics too.
_GROUND_COLUMNS = ("min_tip_over_margin_m", "max_friction_utilisation", "min_normal_N", "ground_contact")


def to_frame(records):
    """Records (dicts) as a DataFrame in canonical order: rows by ``run_id``, columns as :data:`KEY_COLUMNS`."""
    pd = require("pandas")
    df = pd.DataFrame(list(records))
    if df.empty:
        return df
    cols = [c for c in df.columns if c not in KEY_COLUMNS + STATUS_COLUMNS]
    metric = {c for c in cols if c.startswith(_METRIC_PREFIXES) or c in _GROUND_COLUMNS}
    conds = sorted(c for c in cols if c not in metric)
    metrics = sorted(metric)
    df = df[[*KEY_COLUMNS, *STATUS_COLUMNS, *conds, *metrics]]
    return df.sort_values("run_id", kind="stable").reset_index(drop=True)


def _atomic(path: Path, write) -> None:
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


class RecordStore:
    """The output directory of a study.

    Attributes:
        directory: Where ``records.parquet``, ``records.csv`` and ``study.json`` live.
    """

    def __init__(self, directory: str | os.PathLike) -> None:
        self.directory = Path(directory)

    @property
    def parquet(self) -> Path:
        return self.directory / "records.parquet"

    @property
    def csv(self) -> Path:
        return self.directory / "records.csv"

    @property
    def description(self) -> Path:
        return self.directory / "study.json"

    def check_writable(self) -> None:
        """Create the directory and write a probe file in it, before any run is computed.

        Raises:
            InvalidArgumentError: it cannot be created or written (a file in the way, no permission).
        """
        probe = self.directory / ".mm_dyn_write_test"
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            probe.write_text("")
            probe.unlink()
        except OSError as exc:
            raise InvalidArgumentError(
                "out_dir", str(self.directory), f"a directory mm-dyn can create and write ({exc.strerror})"
            ) from exc

    def load(self, spec=None):
        """The stored records (a DataFrame, empty if none).

        Args:
            spec: The study about to run; the stored description must equal it but for ``samples``.

        Raises:
            StudyMismatchError: the stored records belong to another study.
        """
        pd = require("pandas")
        if spec is not None and self.description.exists():
            stored = json.loads(self.description.read_text())["description"]
            mine = spec.to_dict()
            diff = sorted(k for k in set(stored) | set(mine) if k != "samples" and stored.get(k) != mine.get(k))
            if diff:
                raise StudyMismatchError(self.directory, diff)
        if not self.parquet.exists():
            return pd.DataFrame()
        if spec is not None and not self.description.exists():
            # records without their description (interrupted before study.json was first written):
            # nothing says which study made them, so they are not reused
            raise StudyMismatchError(self.directory, ["study.json (missing beside records.parquet)"])
        return pd.read_parquet(self.parquet)

    def save(self, df, spec, *, csv: bool = True, extra: dict | None = None) -> None:
        """Write the records (Parquet, and CSV) and ``study.json`` (description, version, times)."""
        require("pyarrow")
        from .. import __version__

        self.directory.mkdir(parents=True, exist_ok=True)
        _atomic(self.parquet, lambda p: df.to_parquet(p, index=False))
        if csv:
            _atomic(self.csv, lambda p: df.to_csv(p, index=False))
        now = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        meta = {"created": now}
        if self.description.exists():
            meta = json.loads(self.description.read_text())
        meta.update(
            {
                "description": spec.to_dict(),
                "mm_dyn_version": __version__,
                "updated": now,
                "records": len(df),
                **(extra or {}),
            }
        )
        _atomic(self.description, lambda p: p.write_text(json.dumps(meta, indent=2, default=str)))


__all__ = ["KEY_COLUMNS", "STATUS_COLUMNS", "RecordStore", "to_frame"]
