"""The Section 5.2 Monte-Carlo (``mm-dyn reproduce robustness``) on a few short draws.

The summary in metrics.json is recomputed here from the stored records, independently of
the experiment's own pivot; the ±30 % box is checked on every drawn factor.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from mm_dyn import experiments
from mm_dyn.cli import main
from mm_dyn.experiments import robustness


def test_robustness_quick(tmp_path):
    m = robustness.run(tmp_path, quick=True, draws=1, outside_draws=1, scheduler="serial")
    stored = json.loads((tmp_path / "metrics.json").read_text())
    assert stored["results"]["inside"]["runs"] == 1 * 2 * 2
    for key, box in (("inside", 0.3), ("outside", 0.45)):
        df = pd.read_parquet(tmp_path / key / "records.parquet")
        factors = df[[c for c in df if c.startswith("scale.")]].to_numpy()
        assert np.abs(factors - 1).max() <= box
        # the plant's masses, inertias and damping coefficients are all scaled: 7 bodies x 2 + 6 joints
        assert factors.shape[1] == 7 * 2 + 6
        for ref in ("line", "circle"):
            d = df[df.reference == ref]
            sm = d[d.controller == "sliding_mode"].set_index("draw")
            ct = d[d.controller == "computed_torque"].set_index("draw")
            # the draws are shared: both controllers saw the same plant
            pd.testing.assert_frame_equal(sm.filter(like="scale."), ct.filter(like="scale."))
            ratio = ct.ee_rms_m / sm.ee_rms_m
            if key == "outside":
                ratio = ratio[np.abs(sm.filter(like="scale.") - 1).max(axis=1) > 0.3]
            res = m["results"][key][ref]
            assert res["draws"] == len(ratio)
            assert res["fraction_sm_below_ct"] == np.mean(ratio > 1)
            assert res["ratio_quantiles"]["max"] == ratio.max()
    assert (tmp_path / "robustness_ratio.png").stat().st_size > 10_000
    # a re-run with one more draw computes only that draw's 4 runs per set
    m2 = robustness.run(tmp_path, quick=True, draws=2, outside_draws=1, scheduler="serial")
    assert m2["results"]["inside"]["runs_computed_now"] == 4 and m2["results"]["outside"]["runs_computed_now"] == 0


def test_reproduce_all_leaves_robustness_out(capsys):
    assert "robustness" in experiments.EXPERIMENTS and "robustness" in experiments.NOT_IN_ALL
    try:
        main(["reproduce", "--help"])
    except SystemExit:
        pass
    out = capsys.readouterr().out
    assert "except robustness" in out and "--draws" in out
