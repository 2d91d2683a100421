"""The Section 5.2 Monte-Carlo (``mm-dyn reproduce robustness``) on a few short draws.

The summary in metrics.json is recomputed here from the stored records, independently of
the experiment's own pivot; the ±30 % box is checked on every drawn factor. One run is
simulated again here, outside the study's runner, and its ground forces taken sample by
sample from :meth:`~mm_dyn.MobileManipulator.ground_forces`: its record's tip-over margin and
friction utilisation must be theirs, and the margin the ZMP's distance to the polygon's edges.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from mm_dyn import experiments
from mm_dyn.cli import main
from mm_dyn.controllers import ComputedTorqueController
from mm_dyn.experiments import robustness
from mm_dyn.experiments.sliding_mode import SETTINGS as SM_SETTINGS
from mm_dyn.experiments.sliding_mode import make_references
from mm_dyn.robot import load
from mm_dyn.simulation import simulate
from mm_dyn.studies import apply_conditions


def _resimulated_ground(rec, spec):
    """Per-sample (tip-over margin, max utilisation, ZMP distance to the polygon's edge lines), ee RMS."""
    plant, est = load("omni_3dof"), load("omni_3dof")
    values = {k: v for k, v in rec.items() if k.startswith("scale.")}
    apply_conditions(plant, spec.resolve(plant), values)
    ref = make_references()[rec["reference"]]
    q0 = est.neutral()
    q0[est.independent_indices] = ref.position(0.0)
    traj = simulate(
        plant,
        ComputedTorqueController(est, ref, SM_SETTINGS["lambda_1_per_s"]),
        q0,
        np.zeros(est.nv),
        spec.t_final,
        spec.dt,
    )
    forces = [plant.ground_forces(q, v, tau) for q, v, tau in zip(traj.q, traj.v, traj.tau, strict=True)]
    margin = np.array([g.tip_over_margin for g in forces])
    util = np.array([g.utilisation.max() for g in forces])
    # inside a convex counter-clockwise polygon: the distance to the nearest edge line
    edge_dist = []
    for g in forces:
        p, v = g.zmp[:2], g.polygon[:, :2]
        e = np.roll(v, -1, axis=0) - v
        edge_dist.append(np.min((e[:, 0] * (p[1] - v[:, 1]) - e[:, 1] * (p[0] - v[:, 0])) / np.linalg.norm(e, axis=1)))
    q_des = np.tile(est.neutral(), (len(traj.t), 1))
    q_des[:, est.independent_indices] = ref.position(traj.t)
    ee_err = np.linalg.norm(traj.ee_position - np.array([plant.end_effector_position(q) for q in q_des]), axis=1)
    return margin, util, np.array(edge_dist), float(np.sqrt(np.mean(ee_err**2)))


def test_robustness_quick(tmp_path, capsys):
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
        # ground forces: every group's figures are the min / max / fractions over its records
        # (outside: the draws of the ratio table)
        keep = df if key == "inside" else df[np.abs(df.filter(like="scale.") - 1).max(axis=1) > 0.3]
        for ref in ("line", "circle"):
            for ctrl in ("sliding_mode", "computed_torque"):
                d = keep[(keep.reference == ref) & (keep.controller == ctrl)]
                g = stored["results"][key]["ground"][ref][ctrl]
                assert g["runs_with_figures"] == len(d) > 0
                assert g["min_tip_over_margin_m"] == d.min_tip_over_margin_m.min()
                assert float(g["max_friction_utilisation"]) == d.max_friction_utilisation.max()
                assert g["fraction_tipping"] == np.mean(d.min_tip_over_margin_m < 0)
                assert g["fraction_slipping"] == np.mean(d.max_friction_utilisation > 1)
        assert stored["results"][key]["ground"]["all_runs"]["min_tip_over_margin_m"] == keep.min_tip_over_margin_m.min()
    # one run again, outside the study: its ground forces sample by sample
    inside = pd.read_parquet(tmp_path / "inside" / "records.parquet")
    rec = inside.set_index("run_id").loc["000000/line/computed_torque"].to_dict()
    rec["reference"] = "line"
    spec = robustness.study(0.3, 1, robustness.SETTINGS["seed_inside"], robustness.SETTINGS["quick_t_final_s"], "x")
    margin, util, edge_dist, ee_rms = _resimulated_ground(rec, spec)
    assert abs(ee_rms - rec["ee_rms_m"]) <= 1e-12 * rec["ee_rms_m"]  # the same run
    assert margin.min() > 0  # the ZMP stays inside the polygon: the margin is the nearest edge's distance
    np.testing.assert_allclose(margin, edge_dist, rtol=0, atol=1e-12)
    assert abs(rec["min_tip_over_margin_m"] - margin.min()) <= 1e-12
    assert abs(rec["max_friction_utilisation"] - util.max()) <= 1e-12
    out = capsys.readouterr().out
    assert "min tip margin [cm]" in out and f"{100 * margin.min():.4f}" in out
    assert (tmp_path / "robustness_ratio.png").stat().st_size > 10_000
    # a re-run with one more draw computes only that draw's 4 runs per set
    m2 = robustness.run(tmp_path, quick=True, draws=2, outside_draws=1, scheduler="serial")
    assert m2["results"]["inside"]["runs_computed_now"] == 4 and m2["results"]["outside"]["runs_computed_now"] == 0


def test_ground_summary_without_figures():
    """A group's figures over the runs that have them; None and the reason where none has."""
    rng = np.random.default_rng(0)
    df = pd.DataFrame(
        {
            "min_tip_over_margin_m": rng.normal(0.02, 0.03, 6),
            "max_friction_utilisation": rng.uniform(0.2, 1.4, 6),
            "min_normal_N": rng.uniform(-5.0, 40.0, 6),
            "ground_contact": "",
        }
    )
    df.loc[2, robustness.GROUND_COLUMNS] = np.nan  # a run that raised
    g = robustness.ground_summary(df)
    kept = df.drop(index=2)
    assert (g["runs"], g["runs_with_figures"]) == (6, 5)
    assert g["min_tip_over_margin_m"] == np.sort(kept.min_tip_over_margin_m)[0]
    assert g["max_friction_utilisation"] == np.sort(kept.max_friction_utilisation)[-1]
    assert g["fraction_tipping"] == sum(kept.min_tip_over_margin_m < 0) / 5
    assert g["fraction_slipping"] == sum(kept.max_friction_utilisation > 1) / 5
    why = "the robot has no support polygon"
    none = robustness.ground_summary(df.assign(**dict.fromkeys(robustness.GROUND_COLUMNS, np.nan), ground_contact=why))
    assert none["min_tip_over_margin_m"] is None and none["ground_contact"] == why
    raised = robustness.ground_summary(df.assign(**dict.fromkeys(robustness.GROUND_COLUMNS, np.nan)))
    assert raised["fraction_tipping"] is None and "raised" in raised["ground_contact"]
    old = robustness.ground_summary(df.drop(columns=[*robustness.GROUND_COLUMNS, "ground_contact"]))
    assert old["max_friction_utilisation"] is None and "did not record the ground forces" in old["ground_contact"]


def test_reproduce_all_leaves_robustness_out(capsys):
    assert "robustness" in experiments.EXPERIMENTS and "robustness" in experiments.NOT_IN_ALL
    try:
        main(["reproduce", "--help"])
    except SystemExit:
        pass
    out = capsys.readouterr().out
    assert "except robustness" in out and "--draws" in out
