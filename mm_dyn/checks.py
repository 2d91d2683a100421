"""Self-checks of a loaded model against independent references, as figures to print.

:func:`model_checks` measures, at random states of a robot, how far the model is
from its own invariants: A F = 0, F'v against a finite difference, K positive
definite, K' - 2 C_r skew, the reduced dynamics against the Lagrange-multiplier
(KKT) form, and the energy drift of an unforced, frictionless simulation. The
test suite asserts the same properties; this module reports them to users.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class ModelChecks:
    """Worst values over the sampled states (dimensionless unless stated).

    Attributes:
        robot: Robot name.
        AF: max |A(q) F(q)|.
        Fdot_v: max |F'v - finite difference| [1/s²].
        K_min_eig: Smallest eigenvalue of K = Fᵀ M F [kg·m², kg].
        skew: max |N + Nᵀ| for N = K' - 2 C_r.
        kkt: max relative |q'' - q''_KKT|.
        energy_drift: Relative energy drift over ``t_final`` s, no input, no friction.
        t_final: Simulated time of the energy check [s].
    """

    robot: str
    AF: float
    Fdot_v: float
    K_min_eig: float
    skew: float
    kkt: float
    energy_drift: float
    t_final: float

    def as_dict(self) -> dict:
        """The figures as a plain dict (for JSON)."""
        return asdict(self)


def model_checks(robot, samples: int = 10, t_final: float = 2.0, seed: int = 0) -> ModelChecks:
    """Measure the invariants of ``robot`` at ``samples`` random states."""
    from .simulation import simulate  # noqa: PLC0415

    rng = np.random.default_rng(seed)
    eps = 1e-6
    E = np.zeros((robot.n, robot.nu))
    E[robot.input_indices, np.arange(robot.nu)] = 1.0
    worst = dict(AF=0.0, Fdot_v=0.0, K_min_eig=np.inf, skew=0.0, kkt=0.0)
    for _ in range(samples):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        tau = rng.normal(size=robot.nu)
        F = robot.F(q)
        A = robot.constraint_matrix(q)
        qdot = F @ v
        worst["AF"] = max(worst["AF"], float(np.abs(A @ F).max(initial=0.0)))
        dF = (robot.F(q + eps * qdot) - robot.F(q - eps * qdot)) / (2 * eps)
        worst["Fdot_v"] = max(worst["Fdot_v"], float(np.abs(robot.F_dot(q, v) @ v - dF @ v).max()))
        r = robot.reduced_dynamics(q, v)
        worst["K_min_eig"] = min(worst["K_min_eig"], float(np.linalg.eigvalsh(r.K).min()))

        def K_of(qq):
            Fq = robot.F(qq)
            return Fq.T @ robot.mass_matrix(qq) @ Fq

        N = (K_of(q + eps * qdot) - K_of(q - eps * qdot)) / (2 * eps) - 2 * robot.reduced_coriolis_matrix(q, v)
        worst["skew"] = max(worst["skew"], float(np.abs(N + N.T).max()))
        dA = (robot.constraint_matrix(q + eps * qdot) - robot.constraint_matrix(q - eps * qdot)) / (2 * eps)
        M = robot.mass_matrix(q)
        k = robot.k
        kkt = np.block([[M, A.T], [A, np.zeros((k, k))]])
        sol = np.linalg.solve(kkt, np.concatenate([E @ tau - robot.bias_forces(q, qdot), -dA @ qdot]))
        qdd = r.qddot(r.forward(tau))
        worst["kkt"] = max(worst["kkt"], float(np.abs(qdd - sol[: robot.n]).max() / max(1.0, np.abs(qdd).max())))
    frictionless = robot.without_friction()
    q0 = robot.random_configuration(rng)
    v0 = 0.5 * rng.normal(size=robot.nv)
    traj = simulate(frictionless, None, q0, v0, t_final, 1e-3)
    energy = traj.energy()
    drift = float(np.abs(energy - energy[0]).max() / robot.kinetic_energy(q0, traj.qdot[0]))
    return ModelChecks(robot.name, **worst, energy_drift=drift, t_final=t_final)


def format_checks(rows: list[ModelChecks]) -> str:
    """A fixed-width table of :class:`ModelChecks`."""
    head = f"{'robot':<22}{'|AF|':>10}{'Fdot v':>10}{'min eig K':>11}{'skew':>10}{'KKT':>10}{'energy':>10}"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r.robot:<22}{r.AF:>10.1e}{r.Fdot_v:>10.1e}{r.K_min_eig:>11.3g}{r.skew:>10.1e}{r.kkt:>10.1e}"
            f"{r.energy_drift:>10.1e}"
        )
    return "\n".join(lines)
