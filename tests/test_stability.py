"""Ground forces along a run: Trajectory series, the plot helper and the experiments' ground metrics."""

from __future__ import annotations

import numpy as np

import mm_dyn
from mm_dyn.experiments._report import GROUND_HEADER, ground_columns, ground_metrics
from tests.conftest import make_robot


def _run(name="caster_2dof", t_final=0.1):
    robot = make_robot(name)
    tau = np.full(robot.nu, 2.0)
    return mm_dyn.simulate(robot, lambda t, q, v: tau, robot.neutral(), np.zeros(robot.nv), t_final, dt=2e-3)


def test_trajectory_series_are_the_ground_forces_of_each_sample():
    traj = _run()
    robot = traj.robot
    n = len(traj)
    assert traj.zmp.shape == (n, 3)
    assert traj.tip_over_margin.shape == (n,)
    assert traj.friction_utilisation.shape == (n, 4)
    for i in (0, n // 2, n - 1):
        g = robot.ground_forces(traj.q[i], traj.v[i], traj.tau[i])
        assert np.array_equal(traj.zmp[i], g.zmp)
        assert traj.tip_over_margin[i] == g.tip_over_margin
        assert np.array_equal(traj.friction_utilisation[i], g.utilisation)
        assert np.array_equal(traj.ground_forces[i].normal, g.normal)
        # the ZMP in the platform frame, rotated back, is the world ZMP
        x, y, phi = traj.q[i, :3]
        zp = traj.ground.zmp_platform[i]
        back = np.array([x + np.cos(phi) * zp[0] - np.sin(phi) * zp[1], y + np.sin(phi) * zp[0] + np.cos(phi) * zp[1]])
        assert np.abs(back - g.zmp[:2]).max() < 1e-12
    m = ground_metrics(traj)
    assert m["min_tip_over_margin_m"] == traj.tip_over_margin.min()
    assert m["max_friction_utilisation"] == traj.friction_utilisation.max()
    assert m["min_normal_N"] == min(g.normal.min() for g in traj.ground_forces)
    cols = ground_columns(m)
    assert len(cols) == len(GROUND_HEADER) and cols[0] == m["min_tip_over_margin_m"] * 100


def test_plot_stability_draws_polygon_zmp_margin_and_utilisation():
    traj = _run(t_final=0.02)
    fig = traj.plot_stability(title="caster_2dof")
    axes = fig.axes
    assert len(axes) == 3
    zmp_line = next(ln for ln in axes[0].lines if ln.get_label() == "ZMP")
    assert np.allclose(zmp_line.get_xydata(), traj.ground.zmp_platform)
    assert np.allclose(axes[1].lines[0].get_ydata(), traj.tip_over_margin * 100)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_ground_metrics_of_a_robot_without_support_polygon():
    robot = make_robot("free_base")
    traj = mm_dyn.simulate(robot, None, robot.neutral(), np.zeros(robot.nv), 0.01)
    m = ground_metrics(traj)
    assert m["min_tip_over_margin_m"] is None and "no wheels" in m["ground_contact"]
    assert ground_columns(m) == ["n/a", "n/a"]


def test_motion_ground_metrics_of_a_plan_match_the_run_that_executes_it():
    """A kinematic plan's loads (v' by finite differences, τ by inverse dynamics) are those of the simulated run."""
    from mm_dyn.experiments._report import motion_ground_metrics

    robot = make_robot("planar_2dof")
    traj = mm_dyn.simulate(
        robot, lambda t, q, v: np.array([1.0, 1.2, 0.5, -0.3]), robot.neutral(), np.zeros(robot.nv), 0.3
    )
    kinematic = mm_dyn.Trajectory(robot, traj.t, traj.q, traj.v, traj.qdot, np.zeros_like(traj.tau), traj.ee_position)
    m = motion_ground_metrics(kinematic)
    exact = ground_metrics(traj)
    assert abs(m["min_tip_over_margin_m"] - exact["min_tip_over_margin_m"]) < 1e-4
    assert abs(m["min_normal_N"] - exact["min_normal_N"]) < 1e-2 * abs(exact["min_normal_N"]) + 1e-3
