"""Stiff joint damping: the implicit-damping integrator and the divergence diagnosis (TIAGo's full hand)."""

from __future__ import annotations

import functools
import re

import numpy as np
import pytest

import mm_dyn


@functools.cache
def tiago_full_hand():
    path, dirs = mm_dyn.example_robot_data_urdf("tiago")
    platform = mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint")
    return mm_dyn.load(path, platform, "arm_tool_link", package_dirs=dirs)


def _energy_balance(robot, dt):
    traj = mm_dyn.simulate(robot, None, robot.neutral(), np.zeros(robot.nv), 2.0, dt, method="implicitfast")
    assert np.isfinite(traj.q).all() and np.isfinite(traj.v).all()
    energy = traj.energy()
    lost = energy[0] - energy[-1]
    dissipated = np.trapezoid(traj.dissipated_power(), traj.t)
    return lost, dissipated


def test_tiago_with_its_full_hand_runs_2_s_at_1_ms_and_the_energy_balance_holds():
    """Unforced, with the URDF damping: energy lost = ∫ q'ᵀ D q' dt, the mismatch first order in dt."""
    robot = tiago_full_hand()
    assert robot.n == 51
    lost, dissipated = _energy_balance(robot, 1e-3)
    assert lost > 10.0  # the arm falls and the damping takes tens of joules
    err_1 = abs(lost - dissipated) / lost
    assert err_1 < 2e-3
    lost_h, dissipated_h = _energy_balance(robot, 5e-4)
    err_h = abs(lost_h - dissipated_h) / lost_h
    assert 1.5 < err_1 / err_h < 2.6  # semi-implicit Euler: first order


def test_divergence_names_the_stiff_coordinates_and_a_stable_step():
    robot = tiago_full_hand()
    with pytest.raises(mm_dyn.SimulationError, match="too stiff for rk4") as err:
        mm_dyn.simulate(robot, None, robot.neutral(), np.zeros(robot.nv), 0.05, 1e-3)
    msg = str(err.value)
    assert "implicitfast" in msg and "locked_joints" in msg and "1/s" in msg
    h_max = float(re.search(r"largest stable step is ([0-9.e-]+) s", msg).group(1))
    # the stated limit is the RK4 stability bound of the stiffest damping mode at the start ...
    rates, _ = mm_dyn.simulation.damping_rates(robot, robot.neutral(), np.zeros(robot.nv))
    assert abs(h_max - 2.785 / rates[0]) < 1e-3 * h_max
    # ... and a step just below it runs, where 1 ms diverged
    traj = mm_dyn.simulate(robot, None, robot.neutral(), np.zeros(robot.nv), 0.05, 0.9 * h_max)
    assert np.isfinite(traj.v).all()


def test_damping_rates_are_the_decay_rates_of_the_damped_modes():
    """λ of (FᵀDF) x = λ K x: with gravity and velocity terms negligible, v' = -λ v along the mode."""
    robot = mm_dyn.load("omni_3dof")
    q = robot.neutral()
    rates, _ = mm_dyn.simulation.damping_rates(robot, q, np.zeros(robot.nv))
    r = robot.reduced_dynamics(q, np.zeros(robot.nv))
    FDF = (r.F.T * robot.damping) @ r.F
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(r.K, FDF)).real)[::-1]
    np.testing.assert_allclose(rates, np.maximum(lam, 0.0), rtol=1e-9, atol=1e-12)
