"""Section 5.2 as a Monte-Carlo study: sliding mode against computed torque over the uncertainty box.

The paper's robustness argument rests on one parameter set (Table 2). Here the plant's
parameters are drawn around the Table 1 model (``omni_3dof``), which both controllers
believe in, with the set-up of :mod:`mm_dyn.experiments.sliding_mode` (references,
λ, η, boundary layer; sliding-mode gain k from bound (45) for ρ_I = ρ_D = 0.3):

- **inside**: every body's mass m (centre of mass kept), every body's rotational inertia
  about its centre of mass I_c and every joint's viscous coefficient d, each scaled by an
  independent factor a ~ U[0.7, 1.3]. Pinocchio's 10 inertial parameters π of each body
  (m, m c, I about the body origin) then lie within ±30 % of the estimate element-wise,
  the box that bound (45) covers;
- **outside**: the same with a ~ U[0.55, 1.45] (±45 %); the draws with some factor beyond
  ±30 % are where the bound no longer covers the mismatch.

For each draw and path (line, circle): r = RMS EE error of computed torque / that of
sliding mode. Reported: the fraction of draws with r > 1, the distribution of r, and the
same outside the box; per set, path and controller the runs' ground-force figures
(:func:`ground_summary`: the smallest tip-over margin, the largest friction utilisation, the
fractions of runs that tip or slip). The records are stored (``inside/``, ``outside/``) and extended by a
later call with more draws. ``mm-dyn reproduce all`` skips this experiment (it takes
four 10 s runs per draw, 9-45 s of CPU by the machine); ``quick`` runs 4 draws of 1 s for tests.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..studies import StudySpec, run_study, write_report
from ._report import (
    GROUND_HEADER,
    claim,
    format_table,
    ground_columns,
    print_claims,
    pyplot,
    save_figure,
    write_metrics,
)
from .sliding_mode import SETTINGS as SM_SETTINGS

#: Choices of the Monte-Carlo (written to metrics.json as "settings").
SETTINGS: dict = {
    "plant_nominal": "omni_3dof",
    "controller_model": "omni_3dof",
    "draws": 500,
    "outside_draws": 200,
    "quick_draws": 4,
    "quick_t_final_s": 1.0,
    "box": 0.3,
    "outside_box": 0.45,
    "seed_inside": 52,
    "seed_outside": 53,
    "scaled": "mass and I_c of every body, viscous coefficient of every joint: independent factors",
    "t_final_s": SM_SETTINGS["t_final_s"],
    "dt_s": SM_SETTINGS["dt_s"],
}


def study(box: float, draws: int, seed: int, t_final: float, name: str) -> StudySpec:
    """The Monte-Carlo study over a ±box of every mass, inertia and damping coefficient."""
    scale = {"kind": "scale", "distribution": "uniform", "low": 1.0 - box, "high": 1.0 + box}
    return StudySpec.from_dict(
        {
            "name": name,
            "plant": {"robot": SETTINGS["plant_nominal"]},
            "model": {"robot": SETTINGS["controller_model"]},
            "controllers": {
                "sliding_mode": {"kind": "sliding_mode"},
                "computed_torque": {"kind": "computed_torque"},
            },
            "references": ["line", "circle"],
            "t_final": t_final,
            "dt": SETTINGS["dt_s"],
            "samples": draws,
            "seed": seed,
            "conditions": [
                {**scale, "parameter": "mass", "bodies": "all"},
                {**scale, "parameter": "inertia", "bodies": "all"},
                {**scale, "parameter": "damping", "joints": "all"},
            ],
            # generous: a run is flagged, not dropped; the ratio uses every finished run
            "divergence_ee_error_m": 10.0,
        }
    )


def ratios(df):
    """Per (draw, reference): CT and SM RMS EE errors, r = CT/SM, max |a - 1| of the draw.

    A run that diverged (or raised) counts as an infinite error: r = inf where only computed
    torque diverged, 0 where only sliding mode did, NaN where both did.
    """
    import pandas as pd

    factors = [c for c in df.columns if c.startswith("scale.")]
    df = df.assign(ee_rank=np.where(df.status == "ok", df.ee_rms_m, np.inf))  # a diverged run is the worst
    wide = df.pivot_table(index=["draw", "reference"], columns="controller", values="ee_rank", aggfunc="first")
    wide = wide.rename(columns={"sliding_mode": "sm_ee_rms_m", "computed_torque": "ct_ee_rms_m"})
    dev = df.groupby(["draw", "reference"])[factors].first().sub(1.0).abs().max(axis=1).rename("max_deviation")
    out = pd.concat([wide, dev], axis=1).reset_index()
    out["ratio_ct_over_sm"] = out.ct_ee_rms_m / out.sm_ee_rms_m
    return out


def _summary(r) -> dict:
    x = r.ratio_ct_over_sm.to_numpy(dtype=float)
    both = int(np.isnan(x).sum())
    x = x[~np.isnan(x)]
    if x.size == 0:
        return {"draws": 0, "both_diverged": both}
    q = np.quantile(x, [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0], method="inverted_cdf")
    return {
        "draws": int(x.size),
        "fraction_sm_below_ct": float(np.mean(x > 1.0)),
        "computed_torque_diverged": int(np.isinf(r.ct_ee_rms_m).sum()),
        "sliding_mode_diverged": int(np.isinf(r.sm_ee_rms_m).sum()),
        "both_diverged": both,
        "ratio_quantiles_note": "ratio = inf where only computed torque diverged; quantiles are sample values",
        "ratio_quantiles": dict(zip(["min", "p05", "p25", "median", "p75", "p95", "max"], map(float, q), strict=True)),
        "ratio_geometric_mean_finite": float(np.exp(np.mean(np.log(x[np.isfinite(x) & (x > 0)])))),
    }


#: Record columns of the ground-force figures (:mod:`mm_dyn.studies.runner`).
GROUND_COLUMNS: tuple[str, str, str] = ("min_tip_over_margin_m", "max_friction_utilisation", "min_normal_N")


def ground_summary(df) -> dict:
    """The ground-force figures of a group of runs (records of :mod:`mm_dyn.studies.runner`).

    Args:
        df: The group's records.

    Returns:
        ``runs``, ``runs_with_figures`` (a run that raised or blew up has none), the smallest
        ``min_tip_over_margin_m`` [m] and ``min_normal_N`` [N], the largest ``max_friction_utilisation``
        [-] over those runs, and ``fraction_tipping`` (runs with a negative margin somewhere) and
        ``fraction_slipping`` (runs with a utilisation above 1); None values and a ``ground_contact``
        reason where no run has them (no support polygon, or records stored before mm-dyn recorded them).
    """
    n = len(df)
    recorded = all(c in df for c in GROUND_COLUMNS)
    has = df[list(GROUND_COLUMNS)].notna().all(axis=1).to_numpy() if recorded else np.zeros(n, dtype=bool)
    if not has.any():
        reasons = sorted(set(df["ground_contact"].dropna()) - {""}) if "ground_contact" in df else []
        if reasons:
            why = "; ".join(reasons)
        elif n == 0:
            why = "no runs in this group"
        elif recorded:
            why = "every run of the group raised or blew up"
        else:
            why = "the records were stored by an mm-dyn that did not record the ground forces"
        out = dict.fromkeys((*GROUND_COLUMNS, "fraction_tipping", "fraction_slipping"))
        return {"runs": n, "runs_with_figures": 0, **out, "ground_contact": why}
    g = df[has]
    margin = g.min_tip_over_margin_m.to_numpy(dtype=float)
    util = g.max_friction_utilisation.to_numpy(dtype=float)
    return {
        "runs": n,
        "runs_with_figures": int(has.sum()),
        "min_tip_over_margin_m": float(margin.min()),
        "max_friction_utilisation": float(util.max()),
        "min_normal_N": float(g.min_normal_N.to_numpy(dtype=float).min()),
        "fraction_tipping": float(np.mean(margin < 0.0)),
        "fraction_slipping": float(np.mean(util > 1.0)),
    }


def _ground_results(df) -> dict:
    """:func:`ground_summary` of a set's runs: all of them, and per path and controller."""
    out = {"all_runs": ground_summary(df)}
    for ref in ("line", "circle"):
        d = df[df.reference == ref]
        out[ref] = {c: ground_summary(d[d.controller == c]) for c in ("sliding_mode", "computed_torque")}
    return out


def _figure(inside, outside, box: float, out_dir: Path) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, ref in enumerate(["line", "circle"]):
        a = ax[0]
        for r, lab, ls in ((inside, f"inside ±{box:.0%}", "-"), (outside, "outside the box", "--")):
            x = np.sort(r[r.reference == ref].ratio_ct_over_sm.dropna().to_numpy())
            n_all = x.size
            x = x[np.isfinite(x) & (x > 0)]  # inf (CT diverged) beyond the axis: the curve ends below 1
            if x.size:
                a.step(
                    x,
                    np.arange(1, x.size + 1) / n_all,
                    where="post",
                    color=f"C{k}",
                    ls=ls,
                    label=f"{ref}, {lab} ({n_all - x.size} of {n_all} off-scale)",
                )
        b = ax[1]
        b.scatter(
            inside[inside.reference == ref].max_deviation,
            inside[inside.reference == ref].ratio_ct_over_sm,
            s=8,
            color=f"C{k}",
            label=f"{ref}, inside",
        )
        b.scatter(
            outside[outside.reference == ref].max_deviation,
            outside[outside.reference == ref].ratio_ct_over_sm,
            s=8,
            marker="x",
            color=f"C{k}",
            label=f"{ref}, ±45 % draws",
        )
    ax[0].axvline(1.0, color="k", lw=1)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("RMS EE error, computed torque / sliding mode [-]")
    ax[0].set_ylabel("fraction of draws ≤ x")
    ax[0].set_title("ECDF of the error ratio per draw")
    ax[0].legend(fontsize=7)
    ax[1].axhline(1.0, color="k", lw=1)
    ax[1].axvline(box, color="gray", ls=":", lw=1, label=f"edge of the ±{box:.0%} box")
    ax[1].set_yscale("log")
    ax[1].set_xlabel("max_i |a_i - 1| of the draw [-]")
    ax[1].set_ylabel("ratio CT / SM [-]")
    ax[1].set_title("ratio against the largest parameter deviation")
    ax[1].legend(fontsize=7)
    return save_figure(fig, out_dir / "robustness_ratio.png", dpi=100).name


def run(
    out_dir: Path,
    *,
    html: bool = False,
    quick: bool = False,
    draws: int | None = None,
    outside_draws: int | None = None,
    scheduler=None,
    workers: int | None = None,
) -> dict:
    """Run (or extend) both Monte-Carlo studies; write metrics.json, figures and a table.

    Args:
        out_dir: Output directory (records in ``inside/`` and ``outside/``; extended on a re-run).
        html: Unused (no animation for a Monte-Carlo).
        quick: 4 draws of 1 s each and only the ratio figure, for tests.
        draws: Draws inside the ±30 % box (default 500).
        outside_draws: Draws in the ±45 % box (default 200).
        scheduler, workers: Where to run (:func:`mm_dyn.studies.run_study`).

    Returns:
        The metrics (as written to ``metrics.json``).
    """
    del html
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    s = SETTINGS
    t_final = s["quick_t_final_s"] if quick else s["t_final_s"]
    n_in = draws if draws is not None else (s["quick_draws"] if quick else s["draws"])
    n_out = outside_draws if outside_draws is not None else (s["quick_draws"] if quick else s["outside_draws"])
    box, big = s["box"], s["outside_box"]
    results, tables, figures = {}, {}, []
    for key, b, n, seed in (("inside", box, n_in, s["seed_inside"]), ("outside", big, n_out, s["seed_outside"])):
        spec = study(b, n, seed, t_final, f"robustness-{key}")
        res = run_study(spec, out_dir / key, scheduler=scheduler, workers=workers)
        df = res.records[res.records.draw < n]
        if not quick:  # the per-set ECDFs and box plots (mm-dyn study's figures); quick: the ratio figure only
            write_report(df, out_dir / key, title=f"Section 5.2, ±{b:.0%}")
            figures += [f"{key}/ecdf.png", f"{key}/boxplots.png"]
        r = ratios(df)
        if key == "outside":
            r = r[r.max_deviation > box]
            df_g = df.merge(r[["draw", "reference"]], on=["draw", "reference"])  # the table's draws
        else:
            df_g = df
        tables[key] = r
        results[key] = {
            "box": b,
            "draws_requested": n,
            "runs": len(df),
            "runs_computed_now": res.computed,
            "runs_reused": res.reused,
            "runs_failed": int((df.status != "ok").sum()),
            "failed": df[df.status != "ok"][["run_id", "status", "error"]].to_dict("records"),
            "execution": res.mode,
            "wall_time_s": res.wall_time_s,
            "cpu_time_of_runs_s": float(df.wall_time_s.sum()),
            **{ref: _summary(r[r.reference == ref]) for ref in ("line", "circle")},
            "ground": _ground_results(df_g),
        }
    figures.append(_figure(tables["inside"], tables["outside"], box, out_dir))
    claims, rows, ground_rows = [], [], []
    for ref in ("line", "circle"):
        si = results["inside"][ref]
        so = results["outside"][ref]
        if si.get("draws"):
            claims.append(
                claim(
                    f"{ref}: fraction of ±{box:.0%} draws where sliding mode's RMS EE error < computed torque's",
                    si["fraction_sm_below_ct"],
                    1.0,
                    1.0,
                    "inside the box that bound (45) covers, sliding mode tracks better in every draw",
                )
            )
            claims.append(
                claim(
                    f"{ref}: median over ±{box:.0%} draws of RMS EE error CT / SM",
                    si["ratio_quantiles"]["median"],
                    1.0,
                    5.0,
                    "sliding mode's RMS EE error is typically ≥ 5x below computed torque's",
                )
            )
        for key, sx in (("inside", si), ("outside", so)):
            if sx.get("draws"):
                qd = sx["ratio_quantiles"]
                rows.append(
                    [
                        ref,
                        key,
                        sx["draws"],
                        sx["fraction_sm_below_ct"],
                        sx["computed_torque_diverged"],
                        sx["sliding_mode_diverged"],
                        qd["min"],
                        qd["p05"],
                        qd["median"],
                        qd["max"],
                    ]
                )
        for key in ("inside", "outside"):
            for c, g in results[key]["ground"][ref].items():
                frac = [("n/a" if g[f] is None else g[f]) for f in ("fraction_tipping", "fraction_slipping")]
                ground_rows.append([ref, key, c, g["runs_with_figures"], *ground_columns(g), *frac])
    settings = dict(s)
    settings.update({"t_final_used_s": t_final, "draws_used": n_in, "outside_draws_used": n_out})
    metrics = {
        "experiment": "robustness",
        "section": "5.2 (Monte-Carlo)",
        "quick": quick,
        "settings": settings,
        "sliding_mode_settings": {
            k: SM_SETTINGS[k] for k in ("lambda_1_per_s", "uncertainty", "eta", "boundary_layer")
        },
        "results": results,
        "claims": claims,
        "figures": figures,
        "ground_note": "results.<set>.ground: over the runs of the set ('outside': the draws of the ratio table), "
        "each run's figures from the ground forces at every sample (mm_dyn.contact); negative margin: the "
        "robot tips, utilisation above 1: a wheel slips",
        "wall_time_s": time.perf_counter() - start,
    }
    write_metrics(out_dir, metrics)
    print(
        format_table(
            [
                "path",
                "set",
                "draws",
                "P(SM < CT)",
                "CT diverged",
                "SM diverged",
                "ratio min",
                "ratio p05",
                "ratio median",
                "ratio max",
            ],
            rows,
            f"Section 5.2 Monte-Carlo on omni_3dof (Table 1) ± box, {t_final:g} s, ratio = RMS EE error CT / SM "
            "('outside': ±45 % draws with a factor beyond ±30 %)",
        )
    )
    print()
    print(
        format_table(
            ["path", "set", "controller", "runs", *GROUND_HEADER, "P(tip)", "P(slip)"],
            ground_rows,
            "Ground forces over the runs (mm_dyn.contact): smallest tip-over margin, largest friction "
            "utilisation, fraction of runs with a negative margin / a utilisation above 1",
        )
    )
    print_claims(claims)
    return metrics


__all__ = ["GROUND_COLUMNS", "SETTINGS", "ground_summary", "ratios", "run", "study"]
