"""``mm-dyn reproduce stability --quick``: the tip-over and slip limits of the three models."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mm_dyn
from mm_dyn.experiments import stability
from mm_dyn.experiments._report import ground_metrics


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("stability")
    return out, stability.run(out, quick=True)


def test_quick_run_writes_its_limits(quick_run):
    out, metrics = quick_run
    assert json.loads((out / "metrics.json").read_text())["experiment"] == "stability"
    for name in metrics["figures"]:
        assert (out / name).is_file()
    limits = metrics["limits"]
    for criterion in ("slips", "tips"):
        full = limits["full"][criterion]
        assert full["limit_Nm"] is not None
        lo, hi = full["bracket_Nm"]
        assert abs(lo) < abs(hi)
        # the partial-state models' predicted limits differ from the full model's (the table states by how much)
        for model in ("no_coupling", "decoupled"):
            rel = limits[model][criterion]["relative_to_full"]
            assert rel is not None
    assert abs(limits["decoupled"]["tips"]["relative_to_full"]) > 0.05


def test_the_full_limit_holds_in_an_independent_simulation(quick_run):
    """mm_dyn.simulate (its own RK4) and the Trajectory's ground series on both sides of the full tip-over bracket."""
    _, metrics = quick_run
    lo, hi = metrics["limits"]["full"]["tips"]["bracket_Nm"]
    robot = stability.make_robot()
    q0, v0 = stability.initial_state(robot)
    s = metrics["settings"]
    margins = {}
    for T in (lo, hi):
        traj = mm_dyn.simulate(robot, stability.controller(robot, q0, T), q0, v0, s["t_final_s"], s["dt_s"])
        margins[T] = ground_metrics(traj)["min_tip_over_margin_m"]
    assert margins[lo] >= 0 > margins[hi]
    assert np.isfinite(list(margins.values())).all()


def test_the_stability_terms_keep_the_optimised_reach_on_its_wheels(quick_run):
    """The same reach optimised without the terms slips (or tips) in simulation; with them it keeps its margin
    and utilisation <= 1 along the simulated run, at the same tool goal."""
    _, metrics = quick_run
    plain, stable = metrics["optimisation"]["plain"], metrics["optimisation"]["stability"]
    margin = metrics["settings"]["optimisation"]["zmp_margin_m"]
    assert plain["simulated_max_friction_utilisation"] > 1.0 or plain["simulated_min_tip_over_margin_m"] < 0.0
    assert stable["simulated_min_tip_over_margin_m"] >= margin
    assert stable["simulated_max_friction_utilisation"] <= 1.0
    for run in (plain, stable):
        assert run["simulated_ee_error_m"] < 0.01
        # the simulated run follows the plan (no drift off it)
        assert abs(run["simulated_min_tip_over_margin_m"] - run["planned_min_tip_over_margin_m"]) < 0.005


def test_mpc_with_the_stability_terms_stays_on_its_wheels_where_plain_mpc_tips(quick_run, monkeypatch):
    """Closed loop: the plain MPC's reach tips and slips; with the terms the margin and friction reserve hold.

    The reported figures are recomputed at every fifth sample of the run by the full model's RNEA form
    of the ground forces (not the free-flyer KKT solve that the MPC's terms and the series use).
    """
    from mm_dyn.experiments.stability_mpc import MPC_SETTINGS, mpc_runs

    _, metrics = quick_run
    plain, stable = metrics["mpc"]["plain"], metrics["mpc"]["stability"]
    s = metrics["settings"]["mpc"]
    assert plain["tips"] and plain["min_tip_over_margin_m"] < 0.0
    assert plain["max_friction_utilisation"] > 1.0
    assert not stable["tips"]
    assert stable["min_tip_over_margin_m"] >= s["zmp_margin_m"]
    assert stable["max_friction_utilisation"] <= 1.0
    assert stable["share_beyond_friction"] == 0.0
    # an independent recomputation: the run again, its margins and utilisation from ground_forces directly
    out, trajs = mpc_runs(quick=True)
    traj = trajs["stability"]
    robot = traj.robot
    monkeypatch.setattr(robot._ground(), "_ff", None)  # the RNEA form: v' from forward_dynamics, then W r
    margins, utils = [], []
    for k in range(0, len(traj.t), 5):
        g = robot.ground_forces(traj.q[k], traj.v[k], traj.tau[k])
        margins.append(g.tip_over_margin)
        utils.append(g.max_utilisation)
    assert min(margins) >= out["stability"]["min_tip_over_margin_m"] - 1e-12
    assert max(utils) <= out["stability"]["max_friction_utilisation"] + 1e-12
    assert out["stability"]["min_tip_over_margin_m"] == pytest.approx(stable["min_tip_over_margin_m"], abs=1e-9)
    assert MPC_SETTINGS["zmp_margin_m"] == s["zmp_margin_m"]
