"""Figures and tables of a study's records: ECDFs and box plots per controller, worst cases.

The empirical CDF of a metric x over n runs is F̂(x) = #{runs with x_i ≤ x} / n.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: Metrics drawn by :func:`write_report` (column, axis label).
REPORT_METRICS: tuple[tuple[str, str], ...] = (
    ("ee_rms_m", "RMS end-effector error [m]"),
    ("ee_max_m", "max end-effector error [m]"),
    ("tau_peak_Nm", "peak torque [N·m]"),
    ("tau_rms_Nm", "RMS torque [N·m]"),
)


def ecdf(x) -> tuple[np.ndarray, np.ndarray]:
    """(sorted finite values, F̂ at them) of a sample, each shape (n,)."""
    x = np.sort(np.asarray(x, dtype=float)[np.isfinite(np.asarray(x, dtype=float))])
    return x, np.arange(1, len(x) + 1) / max(len(x), 1)


def worst_cases(df, metric: str = "ee_rms_m", n: int = 5):
    """The n runs with the largest ``metric`` per (reference, controller), plus every failed run."""
    ok = df[df.status == "ok"] if "status" in df else df
    worst = ok.sort_values(metric, ascending=False).groupby(["reference", "controller"], sort=True).head(n)
    failed = df[df.status != "ok"] if "status" in df else df.iloc[:0]
    cols = [
        c
        for c in df.columns
        if c in ("run_id", "reference", "controller", "status", "error", metric)
        or c.startswith(("scale.", "payload.", "initial_offset."))
    ]
    pd = __import__("pandas")
    return pd.concat([worst, failed])[cols].reset_index(drop=True)


def write_report(df, out_dir: str | Path, *, title: str = "study", metrics=REPORT_METRICS) -> list[str]:
    """Write ``ecdf.png``, ``boxplots.png`` and ``worst_cases.csv``; return the file names.

    Args:
        df: The records (:func:`mm_dyn.studies.run_study`'s ``records``).
        out_dir: Directory (created).
        title: Figure title.
        metrics: (column, label) pairs to draw.
    """
    from ..experiments._report import pyplot, save_figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plt = pyplot()
    ok = df[df.status == "ok"]
    refs = sorted(df.reference.unique())
    ctrls = sorted(df.controller.unique())
    metrics = [(m, lab) for m, lab in metrics if m in df]
    fig, axes = plt.subplots(len(refs), len(metrics), figsize=(4 * len(metrics), 3.2 * len(refs)), squeeze=False)
    for i, r in enumerate(refs):
        for j, (m, lab) in enumerate(metrics):
            a = axes[i, j]
            for k, c in enumerate(ctrls):
                x, f = ecdf(ok[(ok.reference == r) & (ok.controller == c)][m])
                a.step(x, f, where="post", color=f"C{k}", label=f"{c} (n = {len(x)})")
            if m.startswith("ee_"):
                a.set_xscale("log")
            a.set_xlabel(lab)
            a.set_ylabel("fraction of runs ≤ x")
            a.set_title(f"{r}", fontsize=9)
            a.legend(fontsize=7)
    fig.suptitle(f"{title}: empirical CDFs per controller")
    save_figure(fig, out / "ecdf.png", dpi=90)
    fig, axes = plt.subplots(len(refs), len(metrics), figsize=(4 * len(metrics), 3.2 * len(refs)), squeeze=False)
    for i, r in enumerate(refs):
        for j, (m, lab) in enumerate(metrics):
            a = axes[i, j]
            data = [ok[(ok.reference == r) & (ok.controller == c)][m].to_numpy(dtype=float) for c in ctrls]
            a.boxplot(data, tick_labels=ctrls)
            if m.startswith("ee_"):
                a.set_yscale("log")
            a.set_ylabel(lab)
            a.set_title(r, fontsize=9)
            a.tick_params(axis="x", labelsize=7)
    fig.suptitle(f"{title}: distributions per controller")
    save_figure(fig, out / "boxplots.png", dpi=90)
    worst_cases(df).to_csv(out / "worst_cases.csv", index=False)
    return ["ecdf.png", "boxplots.png", "worst_cases.csv"]


__all__ = ["REPORT_METRICS", "ecdf", "worst_cases", "write_report"]
