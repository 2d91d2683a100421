"""Closed-loop simulation of the reduced dynamics: :func:`simulate` and :class:`Trajectory`.

The state is x = [q; v] and its derivative

.. math:: \\dot q = F(q)\\,v, \\qquad \\dot v = K^{-1}(S\\tau + C), \\qquad \\tau = \\kappa(t, q, v)

is integrated with fixed-step fourth-order Runge-Kutta (the controller κ is
evaluated at every stage, as a continuous-time law), with SciPy's adaptive
Dormand-Prince integrators, or with ``"implicitfast"``: semi-implicit Euler with
the viscous joint damping D treated implicitly, as MuJoCo's ``implicitfast``
integrator does,

.. math::
    (K + h\\,F^T D F)\\,(v_{k+1} - v_k) = h\\,(S\\tau + C(q_k, v_k)), \\qquad
    q_{k+1} = q_k + h\\,F(q_k)\\,v_{k+1},

which is first order but stable for any damping-to-inertia rate (stiff hand
joints whose URDF damping makes explicit steps diverge). The wheel constraints hold by construction
(q' = F v at every stage), so along the trajectory A(q) q' = 0 up to round-off.
"""

from __future__ import annotations

import math
import sys
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ._validation import as_positive
from .exceptions import InvalidArgumentError, ShapeError, SimulationError

Controller = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
METHODS: tuple[str, ...] = ("DOP853", "RK45", "implicitfast", "rk4")
#: Largest stable step of explicit methods on x' = -λ x, as h_max λ.
STABILITY_LIMIT: dict[str, float] = {"rk4": 2.785, "RK45": 3.3, "DOP853": 3.3}


@dataclass
class Trajectory:
    """A simulated (or planned) motion sampled on a time grid.

    Attributes:
        robot: The plant's :class:`~mm_dyn.MobileManipulator`.
        t: Times [s], shape (N,).
        q: Minimal coordinates, shape (N, n).
        v: Reduced velocities, shape (N, nv).
        qdot: q' = F(q) v, shape (N, n).
        tau: Inputs applied at each sample, shape (N, nu) [N·m, N].
        ee_position: End-effector world position, shape (N, 3) [m].
        wall_time: Seconds spent integrating.
        info: Integrator details (method, steps, function evaluations).
    """

    robot: object
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    qdot: np.ndarray
    tau: np.ndarray
    ee_position: np.ndarray
    wall_time: float = 0.0
    info: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)

    def constraint_violation(self) -> np.ndarray:
        """A(q_i) q'_i for every sample, shape (N, k) [m/s]."""
        cons = self.robot.constraint
        return np.array([cons.matrix(self.robot._to_pin(q)) @ qd for q, qd in zip(self.q, self.qdot, strict=True)])

    def energy(self) -> np.ndarray:
        """Kinetic plus potential energy at every sample, shape (N,) [J]."""
        r = self.robot
        return np.array(
            [r.kinetic_energy(q, qd) + r.potential_energy(q) for q, qd in zip(self.q, self.qdot, strict=True)]
        )

    def dissipated_power(self) -> np.ndarray:
        """Power lost to viscous friction q'ᵀ D q' at every sample, shape (N,) [W]."""
        return np.einsum("ij,j,ij->i", self.qdot, self.robot.damping, self.qdot)

    def input_power(self) -> np.ndarray:
        """Power delivered by the inputs τᵀ q'[inputs] at every sample, shape (N,) [W]."""
        return np.einsum("ij,ij->i", self.tau, self.qdot[:, self.robot.input_indices])

    # -- ground contact (mm_dyn.contact), computed on first use ------------------------------------
    @property
    def ground(self):
        """:class:`~mm_dyn.contact.series.GroundSeries` of the run: ground forces at every (q, v, τ) sample.

        Computed on first use and kept (from the samples as they are then). Raises
        :class:`~mm_dyn.exceptions.PlatformError` for a robot without a support polygon.
        """
        cached = self.__dict__.get("_ground_series")
        if cached is None:
            from .contact.series import ground_series  # noqa: PLC0415

            cached = ground_series(self.robot, self.t, self.q, self.v, self.tau)
            self.__dict__["_ground_series"] = cached
        return cached

    @property
    def ground_forces(self) -> tuple:
        """The :class:`~mm_dyn.contact.GroundForces` of every sample."""
        return self.ground.forces

    @property
    def zmp(self) -> np.ndarray:
        """Zero-moment point at every sample, shape (N, 3) [m]."""
        return self.ground.zmp

    @property
    def tip_over_margin(self) -> np.ndarray:
        """Signed tip-over margin at every sample, shape (N,) [m] (negative: tipping)."""
        return self.ground.tip_over_margin

    @property
    def friction_utilisation(self) -> np.ndarray:
        """|f_t| / (μ N) of every contact at every sample, shape (N, m) [-] (> 1: slipping)."""
        return self.ground.friction_utilisation

    def plot_stability(self, *, title: str = "", axes=None):
        """ZMP path in the support polygon, tip-over margin and friction utilisation over time (matplotlib)."""
        from .contact.series import plot_stability  # noqa: PLC0415

        return plot_stability(self.ground, title=title, axes=axes)


def _zero_controller(nu: int) -> Controller:
    z = np.zeros(nu)

    def ctrl(t, q, v):
        return z

    return ctrl


def simulate(
    plant,
    controller: Controller | None,
    q0: np.ndarray,
    v0: np.ndarray,
    t_final: float,
    dt: float = 1e-3,
    *,
    method: str = "rk4",
    rtol: float = 1e-9,
    atol: float = 1e-11,
    progress: bool | None = None,
) -> Trajectory:
    """Integrate the plant's full reduced dynamics under a controller.

    Args:
        plant: The :class:`~mm_dyn.MobileManipulator` that is simulated (the truth).
        controller: ``(t, q, v) -> tau`` with tau of shape (nu,) [N·m, N], or
            ``None`` for zero input. It may hold a different robot than the plant
            (estimated parameters); only its output is used.
        q0: Initial minimal coordinates, shape (n,).
        v0: Initial reduced velocity, shape (nv,).
        t_final: End time [s].
        dt: Step [s] for ``"rk4"`` and ``"implicitfast"``; sampling period of the output otherwise.
        method: ``"rk4"`` (fixed step), ``"implicitfast"`` (fixed step, semi-implicit Euler
            with implicit joint damping: for stiff damping, first order), ``"RK45"`` or
            ``"DOP853"`` (adaptive, SciPy).
        rtol, atol: Tolerances of the adaptive methods.
        progress: Show a progress bar (tqdm); ``None`` shows one for runs of more
            than 20,000 steps on an interactive terminal.

    Returns:
        The :class:`Trajectory`, sampled every ``dt`` from 0 to ``t_final`` (a last,
        shorter step ends exactly at ``t_final`` when it is not a multiple of ``dt``).

    Raises:
        SimulationError: the state or the controller output became NaN/inf; a diverged
            state names the coordinates whose damping-to-inertia rate makes the step
            unstable, the largest stable step and the remedies.
        ShapeError: the controller returned the wrong shape.
    """
    q0 = plant._check_q(q0)
    v0 = plant._check_v(v0, "v0")
    t_final = as_positive("t_final", t_final)
    dt = as_positive("dt", dt)
    if method not in METHODS:
        raise InvalidArgumentError("method", method, f"one of {METHODS}")
    if controller is None:
        controller = _zero_controller(plant.nu)
    elif not callable(controller):
        raise InvalidArgumentError("controller", controller, "a callable (t, q, v) -> tau")
    if method != "rk4":
        rtol = as_positive("rtol", rtol)
        atol = as_positive("atol", atol)
    steps = int(np.floor(t_final / dt + 1e-9))
    t = np.arange(steps + 1) * dt
    if t_final - t[-1] > 1e-9 * dt:  # a last, shorter step ends exactly at t_final
        t = np.append(t, t_final)
        steps += 1
    n, nv, nu = plant.n, plant.nv, plant.nu
    cons = plant.constraint

    def control(ti, q, v):
        if not math.isfinite(q.dot(q) + v.dot(v)):  # a stage of the step already blew up: divergence
            raise SimulationError(ti, divergence_report(plant, [(q0, v0)], dt, method))
        tau = np.asarray(controller(ti, q, v), dtype=float)
        if tau.shape != (nu,):
            raise ShapeError("controller output tau", (nu,), tau.shape, "inputs: " + ", ".join(plant.input_names))
        if not np.isfinite(tau).all():
            raise SimulationError(ti, f"the controller returned a non-finite torque {tau}")
        return tau

    def rhs(ti, q, v):
        tau = control(ti, q, v)
        qd, vd = plant._qdot_vdot(q, v, tau)
        return qd, vd, tau

    Q = np.empty((steps + 1, n))
    V = np.empty((steps + 1, nv))
    TAU = np.empty((steps + 1, nu))
    bar = _progress_bar(steps, progress)
    start = _time.perf_counter()
    info: dict = {"method": method}
    if method == "rk4":
        q, v = q0.copy(), v0.copy()
        h, h2 = dt, dt / 2
        for i in range(steps):
            ti = t[i]
            if i == steps - 1:
                h = t[i + 1] - ti
                h2 = h / 2
            Q[i], V[i] = q, v
            k1q, k1v, TAU[i] = rhs(ti, q, v)
            k2q, k2v, _ = rhs(ti + h2, q + h2 * k1q, v + h2 * k1v)
            k3q, k3v, _ = rhs(ti + h2, q + h2 * k2q, v + h2 * k2v)
            # t[i + 1], not ti + h (which may differ in the last bit): the next step's first stage is at t[i + 1]
            k4q, k4v, _ = rhs(t[i + 1], q + h * k3q, v + h * k3v)
            q = q + (h / 6) * (k1q + 2 * k2q + 2 * k3q + k4q)
            v = v + (h / 6) * (k1v + 2 * k2v + 2 * k3v + k4v)
            if not (np.isfinite(q).all() and np.isfinite(v).all()):
                raise SimulationError(t[i + 1], divergence_report(plant, [(q0, v0), (Q[i], V[i])], h, method))
            if bar is not None and i % 100 == 0:
                bar.update(min(100, steps - i))
        Q[steps], V[steps] = q, v
        TAU[steps] = control(t[steps], q, v)
        info["steps"] = steps
        info["evaluations"] = 4 * steps + 1
    elif method == "implicitfast":
        q, v = q0.copy(), v0.copy()
        damping = plant.damping
        for i in range(steps):
            ti, h = t[i], t[i + 1] - t[i]
            Q[i], V[i] = q, v
            TAU[i] = tau = control(ti, q, v)
            r = plant._reduced(q, v, "full")
            KD = r.K + h * (r.F.T * damping) @ r.F
            try:
                dv = np.linalg.solve(KD, h * (r.S @ tau + r.C))
            except np.linalg.LinAlgError as exc:
                raise SimulationError(ti, divergence_report(plant, [(q0, v0), (q, v)], h, method)) from exc
            v = v + dv
            q = q + h * (r.F @ v)
            if not (np.isfinite(q).all() and np.isfinite(v).all()):
                raise SimulationError(t[i + 1], divergence_report(plant, [(q0, v0), (Q[i], V[i])], h, method))
            if bar is not None and i % 100 == 0:
                bar.update(min(100, steps - i))
        Q[steps], V[steps] = q, v
        TAU[steps] = control(t[steps], q, v)
        info["steps"] = steps
        info["evaluations"] = steps + 1
    else:
        from scipy.integrate import solve_ivp

        def f(ti, y):
            qd, vd, _ = rhs(ti, y[:n], y[n:])
            return np.concatenate([qd, vd])

        sol = solve_ivp(f, (0.0, t[-1]), np.concatenate([q0, v0]), method=method, t_eval=t, rtol=rtol, atol=atol)
        if not sol.success or not np.isfinite(sol.y).all():
            t_fail = float(sol.t[-1]) if sol.t.size else 0.0
            ok = np.isfinite(sol.y).all(axis=0)
            last = sol.y[:, ok][:, -1] if ok.any() else np.concatenate([q0, v0])
            raise SimulationError(
                t_fail, f"{sol.message}; " + divergence_report(plant, [(q0, v0), (last[:n], last[n:])], dt, method)
            )
        Q[:] = sol.y[:n].T
        V[:] = sol.y[n:].T
        for i in range(steps + 1):
            TAU[i] = control(t[i], Q[i], V[i])
        info["evaluations"] = int(sol.nfev)
        info["steps"] = int(sol.nfev // (12 if method == "DOP853" else 6))
    wall = _time.perf_counter() - start
    if bar is not None:
        bar.close()
    QD = np.array([cons.basis_at(Q[i]) @ V[i] for i in range(steps + 1)])
    EE = np.array([plant._placement(Q[i], plant.ee_frame_id).translation.copy() for i in range(steps + 1)])
    return Trajectory(plant, t, Q, V, QD, TAU, EE, wall, info)


def damping_rates(plant, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Damping-to-inertia rates λ [1/s] of the viscous modes and the coordinate that dominates each.

    The modes solve (Fᵀ D F) x = λ K x: along x the damping alone gives v' = -λ v, and an
    explicit method with step h is stable for it only when h λ stays below its stability
    limit (2.785 for RK4). Returns (λ sorted decreasing, shape (nv,); the share of each
    reduced velocity in each mode's kinetic energy, xᵢ (K x)ᵢ, shape (nv, nv), columns summing to 1).
    """
    from scipy.linalg import eigh  # noqa: PLC0415

    r = plant._reduced(q, v, "full")
    FDF = (r.F.T * plant.damping) @ r.F
    lam, X = eigh(FDF, r.K)
    order = np.argsort(lam)[::-1]
    lam, X = lam[order], X[:, order]
    weight = X * (r.K @ X)  # energy share of each coordinate in each mode (columns sum to 1)
    return np.maximum(lam, 0.0), weight


def divergence_report(plant, states, dt: float, method: str) -> str:
    """Why a simulation diverged: stiff coordinates, their rates, the largest stable step, remedies.

    Args:
        plant: The simulated robot.
        states: (q, v) pairs where the rates are evaluated (the initial and the last finite
            state); the stiffest one is reported.
        dt: The step [s].
        method: The integration method.
    """
    msg = "the state diverged (NaN or inf)"
    best = None
    for q, v in states:
        try:
            rates, dominant = damping_rates(plant, q, v)
        except Exception:  # noqa: BLE001, S112 (the last finite state may already be singular)
            continue
        if best is None or rates.max(initial=0.0) > best[0].max(initial=0.0):
            best = (rates, dominant)
    if best is None:
        return msg + f"; try a smaller dt (now {dt:.3g} s) or method='implicitfast'"
    rates, dominant = best
    limit = STABILITY_LIMIT.get(method)
    names = plant.reduced_velocity_names
    if limit is not None and rates.max(initial=0.0) * dt > limit:
        stiff = [j for j in range(len(rates)) if rates[j] * dt > limit]
        seen, parts = set(), []
        for j in stiff:
            for i in np.argsort(-np.abs(dominant[:, j])):
                if abs(dominant[i, j]) < 0.1:
                    break
                if names[i] not in seen:
                    seen.add(names[i])
                    parts.append(f"{names[i]} ({rates[j]:.4g} 1/s)")
        shown = ", ".join(parts[:8]) + (f" and {len(parts) - 8} more" if len(parts) > 8 else "")
        h_max = limit / rates.max()
        return (
            f"{msg}: the viscous joint damping of {len(stiff)} mode(s) is too stiff for {method} at "
            f"dt = {dt:.3g} s; coordinates (damping-to-inertia rate λ of FᵀDF x = λ K x): {shown}. "
            f"The largest stable step is {h_max:.3g} s. Remedies: dt <= {h_max:.3g} s, "
            "method='implicitfast' (damping treated implicitly), locking these joints "
            "(load(..., locked_joints=[...])) or friction=False"
        )
    top = ", ".join(
        f"{names[int(np.argmax(np.abs(dominant[:, j])))]} ({rates[j]:.4g} 1/s)"
        for j in range(min(3, len(rates)))
        if rates[j] > 0
    )
    return (
        f"{msg}; joint damping is not the cause at dt = {dt:.3g} s (largest damping-to-inertia rates: "
        f"{top or 'none'}): try a smaller dt, an adaptive method ('DOP853'), or check the controller's gains"
    )


def _progress_bar(steps: int, progress: bool | None):
    if progress is None:
        progress = steps > 20000 and sys.stderr.isatty()
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=steps, unit="step", desc="simulate")


__all__ = ["METHODS", "STABILITY_LIMIT", "Controller", "Trajectory", "damping_rates", "divergence_report", "simulate"]
