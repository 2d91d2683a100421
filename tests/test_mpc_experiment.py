"""``mm-dyn reproduce mpc`` (quick run): MPC beside sliding mode (5.2) and two-step (5.3) on the same runs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mm_dyn import experiments
from mm_dyn.robot import load


@pytest.fixture(scope="module")
def mpc_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("mpc")
    return out, experiments.get("mpc").run(out, quick=True)


def test_mpc_experiment(mpc_run):
    out, metrics = mpc_run
    on_disk = json.loads((out / "metrics.json").read_text())
    assert on_disk["claims"] == json.loads(json.dumps(metrics["claims"]))
    for name in metrics["figures"]:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(metrics["5.2"]) == {"line", "circle"}
    # 5.1 (quick: 3.5 s, into task 2 with the 10 N force): millimetre tracking once started
    r51 = metrics["5.1"]
    assert {"task1", "task2", "mpc"} <= set(r51)
    assert r51["task1"]["ee_rms_after_settle_m"] < 2e-3
    assert r51["task2"]["ee_rms_m"] < 5e-3
    assert r51["mpc"]["slip_max_m_per_s"] < 1e-8
    # ground forces: task 1's; none under the end-effector force (mm_dyn.contact takes no external force)
    for k in ("task2", "mpc"):
        assert r51[k]["min_tip_over_margin_m"] is None and "external force" in r51[k]["ground_contact"]
    robot = load("planar_2dof")
    poly = robot.ground_forces(robot.neutral(), np.zeros(robot.nv), vdot=np.zeros(robot.nv)).polygon[:, :2]
    edges = np.roll(poly, -1, axis=0) - poly
    normals = np.column_stack([-edges[:, 1], edges[:, 0]]) / np.linalg.norm(edges, axis=1)[:, None]
    width = min(np.max((poly - poly[i]) @ normals[i]) for i in range(len(poly)))
    # inside the polygon, never farther from its edge than half its smallest width
    assert 0.0 < r51["task1"]["min_tip_over_margin_m"] <= width / 2
    assert r51["task1"]["max_friction_utilisation"] > 0.0  # 13.7 in the start-up transient: the wheels slip
    assert set(metrics["5.3"]) == {"line", "circle", "platform_line"}
    t_final = metrics["settings"]["t_final_used_s"]
    for name, runs in metrics["5.3"].items():
        mpc = runs["mpc"]
        # the full model on a perfect plant: sub-millimetre tracking (the 1 mm target)
        assert mpc["ee_rms_m"] < 1e-3, name
        assert mpc["ee_max_m"] >= mpc["ee_rms_m"]
        # one solve per sampling period (0.02 s), plus the sample at t_final
        assert mpc["solves"] == round(t_final / 0.02) + 1
        assert mpc["iterations_mean"] <= 1.0
    for res in (metrics["5.2"], metrics["5.3"]):
        for runs in res.values():
            for m in runs.values():
                assert m["slip_max_m_per_s"] < 1e-8
                assert m["tau_peak_Nm"] >= m["tau_rms_Nm"] / np.sqrt(len(m["tau_rms_per_input_Nm"])) > 0
    # the claims are recomputed from the tabulated numbers
    by_name = {c["claim"]: c for c in metrics["claims"]}
    for name, runs in metrics["5.2"].items():
        c = next(v for k, v in by_name.items() if k.startswith(f"5.2 {name}:"))
        ratio = runs["mpc"]["ee_rms_m"] / runs["sliding_mode"]["ee_rms_m"]
        assert c["ee_rms_ratio_mpc_over_sm"] == pytest.approx(ratio)


def test_force_input_is_the_gradient_of_the_force_potential():
    """τ_f = S⁻¹ Fᵀ J_pᵀ f against central differences of f·p(q) (J_pᵀ f = ∇_q (f·p))."""
    import mm_dyn
    from mm_dyn.experiments.mpc import force_input

    robot = mm_dyn.load("planar_2dof")
    rng = np.random.default_rng(2)
    f = np.array([0.0, 10.0, 0.0])
    for _ in range(3):
        q = robot.random_configuration(rng)
        grad = np.array(
            [
                (f @ robot.end_effector_position(q + 1e-6 * e) - f @ robot.end_effector_position(q - 1e-6 * e)) / 2e-6
                for e in np.eye(robot.n)
            ]
        )
        F = robot.F(q)
        S = F[robot.input_indices].T
        np.testing.assert_allclose(S @ force_input(robot, q, f), F.T @ grad, atol=1e-7)
