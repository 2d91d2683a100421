# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 07 — Robustness studies: a Monte-Carlo over the uncertainty box, on Dask
#
# Section 5.2 compares sliding mode and computed torque at one parameter set (Table 2).
# `mm_dyn.studies` asks the question over the whole box: the plant's masses, inertias and
# joint damping are drawn within ±30 % of the Table 1 model that both controllers believe
# in, and every draw is simulated under both controllers. A study is plain data, so the
# same description runs in this process, on a local Dask cluster (the default for more
# than a handful of runs) or on a cluster elsewhere (`scheduler="tcp://host:8786"`).
#
# This notebook runs a small study (6 draws, 1.5 s); `mm-dyn reproduce robustness` runs the
# full one (500 draws of 10 s, both paths) and `mm-dyn study FILE.toml` runs your own.

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from mm_dyn.studies import StudySpec, run_study, write_report

box = {"kind": "scale", "distribution": "uniform", "low": 0.7, "high": 1.3}
spec = StudySpec.from_dict(
    {
        "name": "notebook-robustness",
        "plant": {"robot": "omni_3dof"},  # the simulated truth, before the draws
        "model": {"robot": "omni_3dof"},  # what the controllers believe in (Table 1)
        "controllers": {
            "sliding_mode": {"kind": "sliding_mode"},  # gain from bound (45) for ±30 %
            "computed_torque": {"kind": "computed_torque"},
        },
        "references": ["circle"],
        "t_final": 1.5,
        "samples": 6,
        "seed": 2026,
        "conditions": [
            {**box, "parameter": "mass", "bodies": "all"},
            {**box, "parameter": "inertia", "bodies": "all"},
            {**box, "parameter": "damping", "joints": "all"},
        ],
    }
)
print(f"{spec.samples} draws x {len(spec.references)} reference x {len(spec.controllers)} controllers")

# %% [markdown]
# Run it on a local cluster of two worker processes. In a notebook the progress bar is
# shown, and the Dask dashboard's link is printed (open it to watch the workers).

# %%
out = Path(tempfile.mkdtemp()) / "study"
result = run_study(spec, out, scheduler="local", workers=2)
df = result.records
print(f"{len(df)} runs in {result.wall_time_s:.1f} s ({result.mode}); status: {df.status.value_counts().to_dict()}")
df[["run_id", "status", "scale.mass.link2", "scale.mass.link3", "ee_rms_m", "ee_max_m", "tau_peak_Nm"]].head(6)

# %% [markdown]
# Each draw gives the same plant to both controllers, so the ratio of their RMS
# end-effector errors is a paired comparison (a diverged run counts as an infinite error).

# %%
from mm_dyn.experiments.robustness import ratios

r = ratios(df)
print(f"sliding mode below computed torque in {np.mean(r.ratio_ct_over_sm > 1):.0%} of the draws")
print("ratio CT / SM:", np.round(np.sort(r.ratio_ct_over_sm.to_numpy()), 1))

# %% [markdown]
# The records are a pandas DataFrame, saved as Parquet and CSV beside the description
# (`study.json`, with the mm-dyn version). Running the same study again recomputes
# nothing; asking for more draws computes only the new ones (same seed stream).

# %%
more = run_study(spec.with_samples(7), out, scheduler="serial")
print(f"extended: {more.computed} runs computed, {more.reused} reused, {len(more.records)} in all")

# %%
files = write_report(more.records, out, title=spec.name)  # ecdf.png, boxplots.png, worst_cases.csv
print(files)

# the empirical distribution of the RMS end-effector error, per controller, from the records
ok = more.records[more.records.status == "ok"]
fig, ax = plt.subplots(figsize=(6.5, 3.8))
for (controller, reference), group in ok.groupby(["controller", "reference"]):
    x = np.sort(group.ee_rms_m.to_numpy())
    ax.step(x, np.arange(1, x.size + 1) / x.size, where="post", label=f"{controller}, {reference}")
ax.set_xscale("log")
ax.set_xlabel("RMS end-effector error [m]")
ax.set_ylabel("fraction of draws")
ax.legend(fontsize=8)
fig.tight_layout()
plt.show()
