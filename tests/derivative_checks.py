"""Shared checks of the analytic derivatives against central finite differences of forward_dynamics."""

from __future__ import annotations

import numpy as np

from .conftest import random_state

VARIANTS = ("full", "no_coupling", "decoupled")


def central(f, x, h):
    """Central finite-difference Jacobian of f at x, one column per entry of x."""
    cols = []
    for i in range(len(x)):
        e = np.zeros(len(x))
        e[i] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.array(cols).T


def rel(a, b):
    """Relative error ‖a - b‖ / ‖b‖ (Frobenius; ‖b‖ at least 1e-12)."""
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12)


def forward_jacobians_by_differences(robot, q, v, tau, variant, h=1e-6):
    """(∂v'/∂q, ∂v'/∂v, ∂v'/∂τ) by central differences of ``robot.forward_dynamics``."""
    fd = robot.forward_dynamics
    Jq = central(lambda x: fd(x, v, tau, model=variant), q, h)
    Jv = central(lambda x: fd(q, x, tau, model=variant), v, h)
    Jt = central(lambda x: fd(q, v, x, model=variant), tau, h)
    return Jq, Jv, Jt


def worst_forward_derivative_error(robot, rng, states: int, vdot_tol: float = 1e-10) -> float:
    """Largest relative error of forward_dynamics_derivatives against differences over random states.

    The model variant cycles over the states; v' itself must equal forward_dynamics to ``vdot_tol``.
    """
    worst = 0.0
    for i in range(states):
        variant = VARIANTS[i % 3]
        q, v, tau = random_state(robot, rng)
        d = robot.forward_dynamics_derivatives(q, v, tau, model=variant)
        np.testing.assert_allclose(
            d.vdot, robot.forward_dynamics(q, v, tau, model=variant), rtol=vdot_tol, atol=vdot_tol
        )
        Jq, Jv, Jt = forward_jacobians_by_differences(robot, q, v, tau, variant)
        worst = max(worst, rel(d.dvdot_dq, Jq), rel(d.dvdot_dv, Jv), rel(d.dvdot_dtau, Jt))
    return worst


def numdiff_errors(model, numdiff, data, ndata, x, u, keys=("Fx", "Fu", "Lx", "Lu")) -> dict[str, float]:
    """calc and calcDiff of a Crocoddyl action model and of its NumDiff twin at (x, u): relative error per key."""
    model.calc(data, x, u)
    model.calcDiff(data, x, u)
    numdiff.calc(ndata, x, u)
    numdiff.calcDiff(ndata, x, u)
    return {key: rel(getattr(data, key), getattr(ndata, key)) for key in keys}
