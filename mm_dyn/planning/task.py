"""A single end-effector task of a multi-task plan (Section 3, Eq. 16-17 and 25).

Task i asks the end effector to follow x_d,i(t) over [t_i0, t_if] while the
motion minimises μ_i ∫ V_i dt with

.. math:: V_i(q, \\dot q) = \\tfrac12 \\dot q^T \\Sigma_i \\dot q + \\beta_i(q)

and, optionally, a static force f acts on the end effector (its torques Jᵀ f
enter β through :class:`~mm_dyn.planning.costs.TorqueNorm`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import InvalidArgumentError, NonFiniteError, ShapeError
from .costs import Cost, SumCost

PathFunction = Callable[[float], np.ndarray]

#: Step [s] of the central differences that stand in for missing path derivatives.
DERIVATIVE_STEP = 1e-4


def _finite(name: str, value) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(name, value, "a finite number") from exc
    if not np.isfinite(out):
        raise InvalidArgumentError(name, value, "a finite number")
    return out


@dataclass(frozen=True)
class Task:
    """One end-effector task: path x_d(t), criterion V = ½ q'ᵀΣq' + β(q), weight μ, static force.

    Args:
        t0: Start time [s].
        tf: End time [s] (> t0).
        position: x_d(t) ∈ R^m [m], a callable of t.
        velocity: x_d'(t) [m/s]; ``None``: central differences of ``position``
            (step :data:`DERIVATIVE_STEP`, error ~1e-8 relative).
        acceleration: x_d''(t) [m/s²]; ``None``: central differences of ``velocity``.
        sigma: Σ: a scalar (Σ = σ I), a diagonal (n_p,) or a matrix (n_p×n_p) over
            the planned coordinates (platform pose and arm joints) [per (m/s)² or (rad/s)²].
        beta: Configuration cost(s) β(q): a :class:`~mm_dyn.planning.costs.Cost`, a
            sequence of them (summed), or ``None`` for β = 0.
        mu: μ > 0, the task's weight in V_o = Σ μ_i ∫ V_i dt.
        force: Static end-effector force in world axes, (3,) [N] (or a wrench
            [force; moment], (6,) [N, N·m]); used by ``TorqueNorm(robot)``
            without its own force, and in reports.
        rows: Which rows of the end-effector position (0: x, 1: y, 2: z) x_d gives,
            m of them; ``None``: the planner's default ((x, y) for a planar robot,
            (x, y, z) otherwise).
        name: A label for tables and figures.

    Attributes:
        m: Number of entries of x_d (set from ``position(t0)``).
    """

    t0: float
    tf: float
    position: PathFunction
    velocity: PathFunction | None = None
    acceleration: PathFunction | None = None
    sigma: float | Sequence[float] | np.ndarray = 1.0
    beta: Cost | Sequence[Cost] | None = None
    mu: float = 1.0
    force: Sequence[float] | np.ndarray | None = None
    rows: Sequence[int] | None = None
    name: str = ""
    m: int = field(init=False, compare=False)
    _beta: SumCost = field(init=False, repr=False, compare=False)
    # (start, velocity, t0, zero) of a Task.line path, whose x_d, x_d', x_d'' need no checks per call
    _line: tuple | None = field(init=False, default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        t0, tf = _finite("t0", self.t0), _finite("tf", self.tf)
        if tf <= t0:
            raise InvalidArgumentError("tf", self.tf, f"an end time after t0 = {t0}")
        object.__setattr__(self, "t0", t0)
        object.__setattr__(self, "tf", tf)
        for name in ("position", "velocity", "acceleration"):
            fun = getattr(self, name)
            if fun is not None and not callable(fun):
                raise InvalidArgumentError(name, fun, "a callable t -> array (or None for velocity/acceleration)")
        if self.position is None:
            raise InvalidArgumentError("position", None, "a callable t -> x_d(t)")
        mu = _finite("mu", self.mu)
        if mu <= 0:
            raise InvalidArgumentError("mu", self.mu, "a positive task weight")
        object.__setattr__(self, "mu", mu)
        if self.force is not None:
            f = np.asarray(self.force, dtype=float)
            if f.shape not in ((3,), (6,)):
                raise ShapeError("force", (3,), f.shape, "a force (3,) [N] or a wrench (6,) [N, N·m] in world axes")
            if not np.isfinite(f).all():
                raise NonFiniteError("force", np.flatnonzero(~np.isfinite(f)))
            object.__setattr__(self, "force", f)
        if self.rows is not None:
            rows = tuple(int(r) for r in self.rows)
            if not rows or len(set(rows)) != len(rows) or any(r not in (0, 1, 2) for r in rows):
                raise InvalidArgumentError("rows", self.rows, "distinct position rows among 0, 1, 2 (x, y, z)")
            object.__setattr__(self, "rows", rows)
        beta = self.beta
        if beta is None:
            costs: list[Cost] = []
        elif isinstance(beta, Cost):
            costs = [beta]
        else:
            costs = list(beta)
        summed = SumCost(costs).for_task(self)
        object.__setattr__(self, "_beta", summed)
        x0 = self.reference(t0)[0]
        object.__setattr__(self, "m", x0.size)

    # -- the path and its derivatives --------------------------------------------------------
    def _call(self, name: str, fun: PathFunction, t: float) -> np.ndarray:
        out = np.atleast_1d(np.asarray(fun(t), dtype=float))
        if out.ndim != 1:
            raise ShapeError(f"{name}(t)", (out.size,), out.shape, "a vector x_d(t) ∈ R^m")
        return out

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_d, x_d', x_d'') at time t [s]: [m], [m/s], [m/s²], each of shape (m,)."""
        if self._line is not None:
            p0, v, t0, zero = self._line
            return p0 + v * (t - t0), v, zero
        x = self._call("position", self.position, t)
        h = DERIVATIVE_STEP
        if self.velocity is not None:
            v = self._call("velocity", self.velocity, t)
        else:
            v = (self._call("position", self.position, t + h) - self._call("position", self.position, t - h)) / (2 * h)
        if self.acceleration is not None:
            a = self._call("acceleration", self.acceleration, t)
        elif self.velocity is not None:
            a = (self._call("velocity", self.velocity, t + h) - self._call("velocity", self.velocity, t - h)) / (2 * h)
        else:
            a = (
                self._call("position", self.position, t + h) - 2 * x + self._call("position", self.position, t - h)
            ) / h**2
        if not (x.shape == v.shape == a.shape):
            raise ShapeError("velocity(t)", x.shape, v.shape if v.shape != x.shape else a.shape, "as x_d(t)")
        return x, v, a

    @property
    def duration(self) -> float:
        """tf - t0 [s]."""
        return self.tf - self.t0

    @property
    def cost(self) -> SumCost:
        """β(q) as the planner uses it (the sum of ``beta``, bound to this task's force)."""
        return self._beta

    def sigma_matrix(self, n: int) -> np.ndarray:
        """Σ as an n×n matrix (symmetric, positive semi-definite)."""
        s = np.asarray(self.sigma, dtype=float)
        if s.ndim == 0:
            S = float(s) * np.eye(n)
        elif s.shape == (n,):
            S = np.diag(s)
        elif s.shape == (n, n):
            S = 0.5 * (s + s.T)
        else:
            raise ShapeError("sigma", (n,), s.shape, f"a scalar, a diagonal ({n},) or a ({n}, {n}) matrix")
        if not np.isfinite(S).all():
            raise NonFiniteError("sigma", np.flatnonzero(~np.isfinite(S.ravel())))
        if np.linalg.eigvalsh(S).min() < -1e-12:
            raise InvalidArgumentError("sigma", self.sigma, "a positive semi-definite weight")
        return S

    # -- constructors ------------------------------------------------------------------------
    @classmethod
    def line(cls, t0: float, tf: float, start, velocity, **kwargs) -> Task:
        """The straight path x_d(t) = start + velocity·(t - t0) (Eq. 53's form).

        Args:
            t0, tf: Times [s].
            start: x_d(t0) ∈ R^m [m].
            velocity: Constant x_d' ∈ R^m [m/s].
            **kwargs: The other :class:`Task` fields (sigma, beta, mu, force, rows, name).
        """
        p0 = np.atleast_1d(np.asarray(start, dtype=float)).copy()
        v = np.atleast_1d(np.asarray(velocity, dtype=float)).copy()
        if p0.ndim != 1 or p0.shape != v.shape:
            raise ShapeError("velocity", p0.shape, v.shape, "start and velocity must have the same length m")
        t0f = _finite("t0", t0)
        zero = np.zeros_like(v)
        task = cls(
            t0,
            tf,
            lambda t: p0 + v * (t - t0f),
            lambda t: v,
            lambda t: zero,
            **kwargs,
        )
        object.__setattr__(task, "_line", (p0, v, t0f, zero))
        return task


__all__ = ["DERIVATIVE_STEP", "PathFunction", "Task"]
