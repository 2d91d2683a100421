"""mm_dyn.studies in-process: study files, samplers, conditions, records, resume and extend.

Every number is checked against an independent computation: the seed stream against
numpy's SeedSequence.spawn, a scaled plant against one edited by hand with Pinocchio,
a record against a direct simulate() call, an extended study against a fresh one.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest

import mm_dyn
from mm_dyn.studies import (
    RecordStore,
    StudyMismatchError,
    StudySpec,
    StudySpecError,
    apply_conditions,
    body_names,
    draw_conditions,
    run_one,
    run_rng,
    run_study,
)

BASE = {
    "name": "unit",
    "plant": {"robot": "omni_3dof"},
    "controllers": {"sm": {"kind": "sliding_mode"}, "ct": {"kind": "computed_torque", "lam": 3.0}},
    "references": ["line"],
    "t_final": 0.4,
    "dt": 0.002,
    "samples": 3,
    "seed": 7,
    "conditions": [
        {"kind": "scale", "parameter": "mass", "bodies": "all", "distribution": "uniform", "low": 0.7, "high": 1.3},
        {"kind": "scale", "parameter": "inertia", "bodies": ["link2"], "distribution": "normal", "mean": 1, "std": 0.1},
        {"kind": "scale", "parameter": "damping", "joints": "all", "low": 0.7, "high": 1.3},
        {"kind": "payload", "frame": "tool", "low": 0.0, "high": 0.5},
        {"kind": "initial_offset", "coordinates": ["platform_x", "joint2"], "low": -0.01, "high": 0.01},
    ],
}
NOT_COMPARED = ["wall_time_s"]


def spec_with(**changes) -> StudySpec:
    d = json.loads(json.dumps(BASE))
    d.update(changes)
    return StudySpec.from_dict(d)


# -- bad study files ------------------------------------------------------------------------
BAD = [
    ({"plant": {"robot": "omni_9dof"}}, "plant.robot", "omni_3dof"),
    ({"controllers": {"x": {"kind": "pid"}}}, "controllers.x.kind", "sliding_mode"),
    ({"controllers": {"x": {"kind": "computed_torque", "gain": 2}}}, "controllers.x.gain", "lam"),
    ({"t_final": 0.0}, "t_final", "> 0"),
    ({"t_final": -1.0}, "t_final", "> 0"),
    ({"references": ["figure8"]}, "references", "circle"),
    ({"conditions": [{"kind": "scale", "parameter": "stiffness", "low": 0.9, "high": 1.1}]}, "parameter", "mass"),
    (
        {"conditions": [{"kind": "scale", "parameter": "mass", "low": -0.5, "high": 1.1}]},
        "conditions[0].low",
        "positive",
    ),
    (
        {"conditions": [{"kind": "scale", "parameter": "mass", "bodies": ["link9"], "low": 0.9, "high": 1.1}]},
        "conditions[0].bodies",
        "link2",
    ),
    ({"conditions": [{"kind": "payload", "frame": "hand", "low": 0, "high": 1}]}, "conditions[0].frame", "tool"),
    ({"conditions": [{"kind": "wind", "low": 0, "high": 1}]}, "conditions[0].kind", "initial_offset"),
    ({"conditions": [{"kind": "payload", "frame": "tool", "low": 0, "hihg": 1}]}, "conditions[0].hihg", "high"),
    ({"samples": 0}, "samples", "≥ 1"),
    ({"dtt": 0.01}, "dtt", "t_final"),
]


@pytest.mark.parametrize(("change", "key", "option"), BAD, ids=[b[1] for b in BAD])
def test_bad_study_is_rejected_before_any_run(tmp_path, change, key, option):
    d = json.loads(json.dumps(BASE))
    d.update(change)
    with pytest.raises(StudySpecError) as info:
        run_study(d, tmp_path / "out", scheduler="serial")
    msg = str(info.value)
    assert key in msg and option in msg, msg
    assert isinstance(info.value, mm_dyn.MmDynError)
    assert not (tmp_path / "out").exists()  # nothing ran, nothing was written


def test_bad_study_file_through_the_cli(tmp_path, capsys):
    from mm_dyn.cli import main

    f = tmp_path / "bad.toml"
    f.write_text('t_final = 1.0\n[plant]\nrobot = "omni_3dof"\n[controllers.a]\nkind = "lqr"\n')
    assert main(["study", str(f), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert "controllers.a.kind" in err and "'computed_torque', 'sliding_mode'" in err
    assert not (tmp_path / "o").exists()


def test_toml_round_trip(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(
        'name = "t"\nt_final = 2.5\nsamples = 4\nseed = 3\nreferences = ["circle"]\n'
        '[plant]\nrobot = "omni_3dof_real"\n[model]\nrobot = "omni_3dof"\n'
        '[controllers.sm]\nkind = "sliding_mode"\nuncertainty_inertial = 0.4\n'
        '[[conditions]]\nkind = "payload"\nframe = "tool"\nlow = 0.0\nhigh = 1.0\n'
    )
    spec = StudySpec.from_toml(f)
    assert (spec.t_final, spec.samples, spec.seed, spec.references) == (2.5, 4, 3, ("circle",))
    assert spec.plant.robot == "omni_3dof_real" and spec.model.robot == "omni_3dof"
    assert spec.controllers[0].settings["uncertainty_inertial"] == 0.4
    assert StudySpec.from_dict(spec.to_dict()) == spec


# -- samplers ---------------------------------------------------------------------------------
def test_seed_stream_is_numpy_spawn_by_run_index():
    children = np.random.SeedSequence(11).spawn(6)
    for i, child in enumerate(children):
        assert np.array_equal(run_rng(11, i).random(5), np.random.default_rng(child).random(5))
    assert not np.array_equal(run_rng(11, 0).random(5), run_rng(12, 0).random(5))


def test_uniform_and_normal_statistics():
    spec = spec_with(samples=1)
    conds = spec.resolve()
    n = 3000
    vals = pd.DataFrame([draw_conditions(conds, 5, i) for i in range(n)])
    mass = vals[[c for c in vals if c.startswith("scale.mass.")]].to_numpy()
    assert mass.shape[1] == len(body_names(mm_dyn.load("omni_3dof")))
    assert mass.min() >= 0.7 and mass.max() <= 1.3  # the box is respected
    # U[a, b]: mean (a+b)/2, variance (b-a)^2/12; 5 standard errors
    assert abs(mass.mean() - 1.0) < 5 * np.sqrt(0.6**2 / 12 / mass.size)
    assert abs(mass.var() - 0.6**2 / 12) < 0.05 * 0.6**2 / 12
    assert mass.min() < 0.71 and mass.max() > 1.29  # and filled
    inertia = vals["scale.inertia.link2"].to_numpy()
    assert abs(inertia.mean() - 1.0) < 5 * 0.1 / np.sqrt(n)
    assert abs(inertia.std() - 0.1) < 0.1 * 0.1
    off = vals[["initial_offset.platform_x", "initial_offset.joint2"]].to_numpy()
    assert np.abs(off).max() <= 0.01
    # reproducible, and draw i does not depend on how many draws are made
    again = pd.DataFrame([draw_conditions(conds, 5, i) for i in range(n - 1, -1, -1)])[::-1].reset_index(drop=True)
    pd.testing.assert_frame_equal(vals, again)


# -- conditions against hand-edited Pinocchio models ------------------------------------------
def test_conditions_change_the_plant_as_stated():
    spec = spec_with()
    nominal = mm_dyn.load("omni_3dof")
    plant = mm_dyn.load("omni_3dof")
    conds = spec.resolve(plant)
    values = draw_conditions(conds, 7, 1)
    offset = apply_conditions(plant, conds, values)
    # by hand: the same edits with Pinocchio on a fresh model
    ref = mm_dyn.load("omni_3dof")
    m = ref.model
    for body, j in body_names(ref).items():
        inert = m.inertias[j]
        i_c = inert.inertia * (values["scale.inertia.link2"] if body == "link2" else 1.0)
        m.inertias[j] = pin.Inertia(inert.mass * values[f"scale.mass.{body}"], inert.lever, i_c)
    fid = m.getFrameId("tool")
    f = m.frames[fid]
    m_p = values["payload.tool"]
    m.inertias[f.parentJoint] += pin.Inertia(m_p, f.placement.translation, np.zeros((3, 3)))
    ref.refresh()
    q, v = nominal.random_configuration(3), np.random.default_rng(2).normal(size=nominal.nv)
    qd = nominal.qdot(q, v)
    np.testing.assert_allclose(plant.mass_matrix(q), ref.mass_matrix(q), rtol=1e-13, atol=1e-13)
    # total mass and centre of mass: closed form with the payload as a point mass at the tool
    masses = [nominal.model.inertias[j].mass for j in body_names(nominal).values()]
    factors = [values[f"scale.mass.{b}"] for b in body_names(nominal)]
    total = sum(a * mm for a, mm in zip(factors, masses, strict=True)) + m_p
    data = plant.model.createData()
    qp = plant.to_pinocchio(q)
    assert pin.computeTotalMass(plant.model) == pytest.approx(total, rel=1e-13)
    # damping: every nonzero coefficient times its factor, base untouched
    for name, d0, d in zip(nominal.coordinate_names, nominal.damping, plant.damping, strict=True):
        expected = d0 * values.get(f"scale.damping.{name}", 1.0)
        assert d == pytest.approx(expected, rel=1e-15)
    assert plant.damping[:3].tolist() == [0.0, 0.0, 0.0]
    # the payload moves the robot's centre of mass to (M c + m_p p_tool) / (M + m_p)
    without = mm_dyn.load("omni_3dof")
    for body, j in body_names(without).items():
        inert = without.model.inertias[j]
        i_c = inert.inertia * (values["scale.inertia.link2"] if body == "link2" else 1.0)
        without.model.inertias[j] = pin.Inertia(inert.mass * values[f"scale.mass.{body}"], inert.lever, i_c)
    wd = without.model.createData()
    c0 = pin.centerOfMass(without.model, wd, qp).copy()
    m0 = pin.computeTotalMass(without.model)
    pin.framesForwardKinematics(plant.model, data, qp)
    p_tool = data.oMf[fid].translation
    np.testing.assert_allclose(
        pin.centerOfMass(plant.model, data, qp), (m0 * c0 + m_p * p_tool) / (m0 + m_p), atol=1e-13
    )
    # the offset is on the listed coordinates only
    names = list(nominal.reduced_velocity_names)
    expect = np.zeros(nominal.nv)
    expect[names.index("platform_x")] = values["initial_offset.platform_x"]
    expect[names.index("joint2")] = values["initial_offset.joint2"]
    np.testing.assert_array_equal(offset, expect)
    assert np.isfinite(qd).all()


def test_record_equals_a_direct_simulation():
    """run_one against the same run assembled by hand from the sliding-mode experiment's pieces."""
    from mm_dyn.controllers import SlidingModeController
    from mm_dyn.experiments.sliding_mode import make_references, sliding_mode_settings

    spec = spec_with(samples=2)
    rec = run_one(spec.to_json(), 1, "line", "sm")
    plant = mm_dyn.load("omni_3dof")
    conds = spec.resolve(plant)
    values = {k: rec[k] for k in draw_conditions(conds, spec.seed, 1)}
    offset = apply_conditions(plant, conds, values)
    est = mm_dyn.load("omni_3dof")
    ref = make_references()["line"]
    q0 = est.neutral()
    q0[est.independent_indices] = ref.position(0.0)
    sm = sliding_mode_settings(est, ref, q0)
    ctrl = SlidingModeController(
        est, ref, 3.0, uncertainty=sm["uncertainty"], eta=sm["eta"], boundary_layer=sm["boundary_layer"]
    )
    q_start = q0.copy()
    q_start[est.independent_indices] += offset
    traj = mm_dyn.simulate(plant, ctrl, q_start, np.zeros(est.nv), 0.4, 0.002)
    q_des = np.tile(q0, (len(traj.t), 1))
    q_des[:, est.independent_indices] = ref.position(traj.t)
    ee = np.linalg.norm(traj.ee_position - np.array([plant.end_effector_position(q) for q in q_des]), axis=1)
    assert rec["status"] == "ok"
    assert rec["ee_rms_m"] == pytest.approx(np.sqrt(np.mean(ee**2)), rel=1e-12)
    assert rec["ee_max_m"] == pytest.approx(ee.max(), rel=1e-12)
    assert rec["tau_peak_Nm"] == pytest.approx(np.abs(traj.tau).max(), rel=1e-12)
    e_x = traj.q[:, 0] - ref.position(traj.t)[:, 0]
    assert rec["joint_rms.platform_x"] == pytest.approx(np.sqrt(np.mean(e_x**2)), rel=1e-12)
    # omni wheels roll without slip by construction: round-off only
    assert rec["slip_max_m_per_s"] < 1e-9


def test_exact_model_tracks_exactly_and_failures_are_records():
    """Computed torque on the exact plant from rest on the reference: zero error (closed form)."""
    d = json.loads(json.dumps(BASE))
    d.update(conditions=[], samples=1)
    rec = run_one(StudySpec.from_dict(d).to_json(), 0, "line", "ct")
    assert rec["status"] == "ok" and rec["ee_max_m"] < 1e-8
    # a payload of 1e6 kg makes the state blow up: a 'diverged' record, not an exception
    d["conditions"] = [{"kind": "payload", "frame": "tool", "low": 1e6, "high": 1e6}]
    d["t_final"] = 1.0
    rec = run_one(StudySpec.from_dict(d).to_json(), 0, "line", "ct")
    assert rec["status"] == "diverged" and rec["diverged"] and rec["error"]


# -- records: resume, extend, mismatch --------------------------------------------------------
def test_rerun_and_extend_recompute_nothing_that_exists(tmp_path, capsys):
    spec = spec_with(samples=2)
    first = run_study(spec, tmp_path, scheduler="serial")
    assert (first.computed, first.reused, len(first.records)) == (4, 0, 4)
    # off a terminal the progress is a printed line (logs show it), ending with the count done
    assert capsys.readouterr().err.strip().splitlines()[-1].startswith("unit: 4/4 runs, diverged=0, errors=0, ")
    again = run_study(spec, tmp_path, scheduler="serial")
    assert (again.computed, again.reused) == (0, 4)
    assert capsys.readouterr().err == ""  # nothing to compute, nothing to report
    more = run_study(spec.with_samples(3), tmp_path, scheduler="serial")
    assert (more.computed, more.reused) == (2, 4)
    fresh = run_study(spec.with_samples(3), None, scheduler="serial")
    pd.testing.assert_frame_equal(more.records.drop(columns=NOT_COMPARED), fresh.records.drop(columns=NOT_COMPARED))
    store = RecordStore(tmp_path)
    meta = json.loads(store.description.read_text())
    assert meta["mm_dyn_version"] == mm_dyn.__version__ and meta["description"]["samples"] == 3
    csv = pd.read_csv(store.csv)
    np.testing.assert_allclose(csv.ee_rms_m, more.records.ee_rms_m, rtol=1e-12)
    with pytest.raises(StudyMismatchError, match="t_final"):
        run_study(spec_with(samples=3, t_final=0.5), tmp_path, scheduler="serial")


def test_study_command_writes_records_and_figures(tmp_path, capsys):
    from mm_dyn.cli import main

    f = tmp_path / "s.toml"
    f.write_text(
        'name = "cli"\nt_final = 0.3\nsamples = 2\nseed = 4\nreferences = ["circle"]\n'
        '[plant]\nrobot = "omni_3dof"\n[controllers.ct]\nkind = "computed_torque"\n'
        '[[conditions]]\nkind = "scale"\nparameter = "damping"\njoints = ["joint2"]\nlow = 0.5\nhigh = 2.0\n'
    )
    out = tmp_path / "o"
    assert main(["study", str(f), "--out", str(out), "--workers", "0", "--no-progress"]) == 0
    for name in ("records.parquet", "records.csv", "study.json", "ecdf.png", "boxplots.png", "worst_cases.csv"):
        assert (out / name).stat().st_size > 0, name
    df = pd.read_parquet(out / "records.parquet")
    assert list(df.run_id) == ["000000/circle/ct", "000001/circle/ct"]
    factors = [run_rng(4, i).uniform(0.5, 2.0) for i in range(2)]  # the only condition: one draw per run
    np.testing.assert_array_equal(df["scale.damping.joint2"], factors)
    assert "2 runs (2 computed now, 0 stored; serial" in capsys.readouterr().out
    assert main(["study", str(f), "--out", str(out), "--workers", "0", "--samples", "3", "--no-progress"]) == 0
    assert "3 runs (1 computed now, 2 stored" in capsys.readouterr().out


def test_urdf_path_description_rebuilds_the_bundled_robot():
    """A plant given as a URDF path with its platform options gives the bundled robot's records."""
    path = str(mm_dyn.urdf_directory() / "omni_3dof.urdf")
    by_path = {
        "robot": path,
        "platform": "omnidirectional",
        "wheels": ["wheel1_joint", "wheel2_joint", "wheel3_joint"],
        "end_effector": "tool",
    }
    bundled = spec_with(samples=1)
    spec = spec_with(samples=1, plant=by_path)
    spec.validate()
    assert spec.plant.to_dict()["robot"] == path and spec.plant.platform == "omnidirectional"
    a = run_one(bundled.to_json(), 0, "line", "ct")
    b = run_one(spec.to_json(), 0, "line", "ct")
    assert a["status"] == b["status"] == "ok"
    for k, v in a.items():
        if k != "wall_time_s" and isinstance(v, float):
            assert b[k] == v, k
    with pytest.raises(StudySpecError, match=r"plant\.platform = 'tracked'.*'omnidirectional'"):
        spec_with(samples=1, plant={**by_path, "platform": "tracked"})


def test_a_worker_keeps_its_robots_across_studies_of_the_same_robots():
    """Robots are built once per description: an extended study or another study reuses them, unedited."""
    from mm_dyn.studies.runner import _nominal, run_one

    base = {
        "name": "cache",
        "plant": {"robot": "omni_3dof"},
        "controllers": {"ct": {"kind": "computed_torque"}},
        "references": ["line"],
        "t_final": 0.05,
        "dt": 0.01,
        "samples": 2,
        "seed": 3,
        "conditions": [{"kind": "scale", "parameter": "mass", "bodies": "all", "low": 0.5, "high": 0.6}],
    }
    first = StudySpec.from_dict(base).to_json()
    extended = StudySpec.from_dict({**base, "samples": 5}).to_json()
    other = StudySpec.from_dict({**base, "name": "other", "plant": {"robot": "omni_3dof_real"}}).to_json()
    _, _, plant, model = _nominal(first)
    masses = [plant.model.inertias[j].mass for j in range(plant.model.njoints)]
    run_one(first, 1, "line", "ct")  # scales the masses of a copy, never of the nominal robot
    assert [plant.model.inertias[j].mass for j in range(plant.model.njoints)] == masses
    _, _, plant2, model2 = _nominal(extended)
    assert plant2 is plant and model2 is model
    _, _, plant3, model3 = _nominal(other)
    assert plant3 is not plant and plant3.name == "omni_3dof_real" and model3 is plant3  # model: the plant
