"""Helpers of the MPC experiment (:mod:`mm_dyn.experiments.mpc`): time tables, slip, solve-time metrics, forces."""

from __future__ import annotations

import math

import numpy as np

from ..optimal_control import MPCController


class _Table:
    """f(t) sampled on a grid of step h up to t_max, linearly interpolated (constant outside)."""

    def __init__(self, fn, t_max: float, h: float) -> None:
        self.h = h
        self.values = np.asarray(fn(np.arange(math.ceil(t_max / h) + 2) * h), dtype=float)

    def __call__(self, t: float) -> np.ndarray:
        x = min(max(t / self.h, 0.0), len(self.values) - 1.0)
        i = min(int(x), len(self.values) - 2)
        w = x - i
        return (1.0 - w) * self.values[i] + w * self.values[i + 1]


def _slip(traj) -> float:
    viol = traj.constraint_violation()
    return float(np.abs(viol).max()) if viol.size else 0.0


def _mpc_metrics(ctrl: MPCController) -> dict:
    st = 1e3 * np.array(ctrl.solve_times)
    warm = st[1:] if len(st) > 1 else st
    cpu = 1e3 * np.array(ctrl.solve_cpu_times)
    cpu = cpu[1:] if len(cpu) > 1 else cpu
    return {
        "solves": len(st),
        "solve_cpu_ms_median": float(np.median(cpu)),
        "solve_cpu_ms_max": float(cpu.max()),
        "solve_ms_median": float(np.median(warm)),
        "solve_ms_p95": float(np.percentile(warm, 95)),
        "solve_ms_max": float(warm.max()),
        "first_solve_ms": float(st[0]),
        "iterations_mean": float(np.mean(ctrl.iterations_used[1:] or ctrl.iterations_used)),
    }


def force_input(robot, q: np.ndarray, force: np.ndarray) -> np.ndarray:
    """τ_f = S⁻¹ Fᵀ J_pᵀ f: the inputs whose effect on v' equals a world force f [N] on the end effector.

    With the force, K v' = S τ + Fᵀ J_pᵀ f + C = S (τ + τ_f) + C, exact where S is invertible
    (planar_2dof: S = I).
    """
    J = robot.position_jacobian(q)
    F = robot.F(q)
    S = F[robot.input_indices].T
    return np.linalg.solve(S, F.T @ (J.T @ force))


__all__ = ["force_input"]
