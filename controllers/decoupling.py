"""Input-output linearizing-decoupling control on the state-space model, Eq. (33)-(38).

For outputs y = c(x) of the configuration (:mod:`mm_dyn.controllers.outputs`) on the
state-space model (12) x' = a(x) + B(x) τ, x = [q; v], each output y_i is
differentiated until τ appears (Eq. 35): y_i and y_i' = H_i F v do not depend on τ,
and

.. math::
    \\ddot y = c^*(x) + M^*(x)\\,\\tau, \\qquad
    M^* = H F K^{-1} S, \\qquad c^* = H F K^{-1} C + H \\dot F v + \\dot H \\dot q \\quad (36)

so every relative degree ν_i is 2 where the row of M* is not zero (checked
numerically at each state). With a*(x) = α_0 ∘ y + α_1 ∘ y' and Λ = diag(λ_i),
the law (34) with the ERRATA fix of (37a)

.. math::
    \\tau = v(x) + F(x)\\,w, \\qquad v(x) = -M^{*-1}(c^* + a^*), \\qquad F(x) = M^{*-1}\\Lambda

gives the decoupled linear outputs (38)

.. math:: \\ddot y_i + \\alpha_{i1}\\dot y_i + \\alpha_{i0}\\,y_i = \\lambda_i w_i, \\qquad i = 1..m

each w_i driving y_i alone. To track y_d(t), pass ``reference=``: then
w = Λ⁻¹(y_d'' + α_1 y_d' + α_0 y_d) and the error e = y - y_d obeys
e'' + α_1 e' + α_0 e = 0. M* must be square and invertible: as many outputs as
reduced velocities (m = nv), away from singular configurations.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from mm_dyn.exceptions import InvalidArgumentError, NonFiniteError, ShapeError, SingularConfigurationError

from .base import ControlLawNotApplicableError, Controller, as_positive_vector, as_state
from .outputs import Output, OutputMap, OutputTerms
from .references import Reference, as_reference


def as_alpha(value, m: int) -> np.ndarray:
    """α ∈ R^{m×2}: columns (α_i0, α_i1) of the characteristic polynomials s² + α_i1 s + α_i0.

    Accepts a pair (applied to every output) or an (m, 2) array; every entry must be
    positive for the outputs' error dynamics to be stable (Hurwitz).
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError("alpha", (m, 2), (), f"not numeric: {exc}") from exc
    if arr.shape == (2,):
        arr = np.tile(arr, (m, 1))
    if arr.shape != (m, 2):
        raise ShapeError("alpha", (m, 2), arr.shape, "(alpha_0, alpha_1) or one such pair per output")
    if not np.isfinite(arr).all():
        raise NonFiniteError("alpha", np.flatnonzero(~np.isfinite(arr.ravel())))
    if (arr <= 0).any():
        raise InvalidArgumentError("alpha", arr.tolist(), "positive coefficients (a Hurwitz s² + α1 s + α0)")
    return arr


def alpha_from_poles(lam, m: int) -> np.ndarray:
    """α for a double pole at -λ per output: (α_0, α_1) = (λ², 2λ); λ scalar or (m,) [1/s]."""
    lam = as_positive_vector("lam", lam, m)
    return np.column_stack([lam * lam, 2.0 * lam])


def _new_input(w, m: int) -> Callable[[float], np.ndarray]:
    if callable(w) and not isinstance(w, Reference):
        return w
    if isinstance(w, Reference):
        raise InvalidArgumentError("w", w, "a callable t -> (m,) or a constant array; pass a Reference as reference=")
    arr = np.asarray(w, dtype=float)
    if arr.ndim == 0:
        arr = np.full(m, float(arr))
    if arr.shape != (m,):
        raise ShapeError("w", (m,), arr.shape, "one new input per output")
    if not np.isfinite(arr).all():
        raise NonFiniteError("w", np.flatnonzero(~np.isfinite(arr)))

    def const(t: float) -> np.ndarray:
        return arr

    return const


def _raise_singular(what: str, cond: float, hint: str) -> None:
    raise SingularConfigurationError(what, cond, hint)


def check_condition(M_star: np.ndarray, max_condition: float, what: str, hint: str) -> float:
    """Condition number of M* (ratio of extreme singular values); raises above ``max_condition``."""
    sv = np.linalg.svd(M_star, compute_uv=False)
    cond = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
    if not np.isfinite(cond) or cond > max_condition:
        _raise_singular(what, cond, hint)
    return float(cond)


def checked_inverse(M_star: np.ndarray, max_condition: float, what: str, hint: str) -> np.ndarray:
    """M*⁻¹ of a square M*, after checking its 1-norm condition number ‖M*‖₁ ‖M*⁻¹‖₁.

    Raises:
        SingularConfigurationError: the condition number exceeds ``max_condition``.
    """
    # LAPACK gesv against the identity, as np.linalg.inv computes it, without its per-call
    # overhead (a control law calls this at every integration stage)
    _, _, inv, info = lapack.dgesv(M_star, np.eye(M_star.shape[0]))
    if info != 0:
        _raise_singular(what, np.inf, hint)
    cond = np.abs(M_star).sum(axis=0).max() * np.abs(inv).sum(axis=0).max()
    if not np.isfinite(cond) or cond > max_condition:
        _raise_singular(what, cond, hint)
    return inv


def solve_decoupling(M_star: np.ndarray, rhs: np.ndarray, max_condition: float, what: str, hint: str) -> np.ndarray:
    """x with M* x = rhs (least-norm when M* is wide); raises where M* is singular."""
    if M_star.shape[0] != M_star.shape[1]:
        check_condition(M_star, max_condition, what, hint)
        return np.linalg.lstsq(M_star, rhs, rcond=None)[0]
    return checked_inverse(M_star, max_condition, what, hint) @ rhs


@dataclass(frozen=True)
class DecouplingTerms:
    """The terms of Eq. (35)-(36) at one state.

    Attributes:
        outputs: y, y', H, Ḣq' (:class:`~mm_dyn.controllers.outputs.OutputTerms`).
        c_star: c*(x), the drift of y'', shape (m,).
        M_star: M*(x) = H F K⁻¹ S, the decoupling matrix, shape (m, nu).
        relative_degree: ν_i, shape (m,) (2 for outputs of the configuration).
    """

    outputs: OutputTerms
    c_star: np.ndarray
    M_star: np.ndarray
    relative_degree: np.ndarray


class LinearizingDecouplingController(Controller):
    """τ = M*⁻¹ (Λ w - c* - a*) (Eq. 34, 37 with the ERRATA fix), outputs of the configuration.

    Args:
        robot: The controller's model of the plant.
        outputs: The outputs, e.g. ``[PlatformPoint((0.6, 0)), FrameInPlatform(axes="xy")]``;
            as many entries in all as reduced velocities (m = nv).
        reference: Desired y_d(t) (a Reference of dimension m): w = Λ⁻¹(y_d'' + α_1 y_d' + α_0 y_d).
        w: The new input directly instead: a callable t -> (m,) or a constant (m,) array.
        alpha: (α_0, α_1) [1/s², 1/s] for every output, or an (m, 2) array; default a double pole at -2.
        Lambda: λ_i > 0, scalar or (m,) (Eq. 36).
        model: ``"full"``, ``"no_coupling"`` or ``"decoupled"``: the K, C used in M* and c*.
        max_condition: Largest condition number of M* accepted.

    Raises:
        ControlLawNotApplicableError: m ≠ nv, or an output whose τ-dependence does not
            appear at its second derivative.
        FrameNotFoundError, JointNotFoundError: an output naming a frame or joint the robot lacks.
        SingularConfigurationError: (when called) M* singular at the state.
    """

    law_name = "linearizing-decoupling"

    def __init__(
        self,
        robot,
        outputs: Sequence[Output] | Output,
        *,
        reference: Reference | None = None,
        w=None,
        alpha=(4.0, 4.0),
        Lambda=1.0,
        model: str = "full",
        max_condition: float = 1e8,
    ) -> None:
        super().__init__(robot, model)
        self.outputs = OutputMap(robot, outputs)
        m = self.outputs.size
        if m != robot.nv:
            raise ControlLawNotApplicableError(
                "LinearizingDecouplingController",
                f"{m} outputs ({', '.join(self.outputs.names)}) for {robot.nv} reduced velocities "
                f"({', '.join(robot.reduced_velocity_names[:10])}); M* must be square: add JointPosition "
                "outputs for the coordinates left free, or remove outputs",
            )
        if (reference is None) == (w is None):
            raise InvalidArgumentError("reference/w", (reference, w), "exactly one of reference= and w=")
        self.alpha = as_alpha(alpha, m)
        self.Lambda = as_positive_vector("Lambda", Lambda, m)
        self.reference = None if reference is None else as_reference(reference, m, "reference")
        self._w = None if w is None else _new_input(w, m)
        self.max_condition = float(max_condition)
        self._check_relative_degrees()

    def _check_relative_degrees(self, samples: int = 3) -> None:
        """Raise if an output's τ-coefficient at y'' vanishes at every one of a few random states.

        A row of M* can vanish at a singular configuration (the arm stretched out); an
        output whose row vanishes everywhere does not depend on the actuated motion
        (relative degree > 2, e.g. a point of the platform body seen from the platform).
        """
        rng = np.random.default_rng(0)
        robot = self.robot
        generic = np.zeros(self.outputs.size, dtype=bool)
        for _ in range(samples):
            q = robot.random_configuration(rng)
            generic |= self.terms(q, rng.normal(size=robot.nv)).relative_degree == 2
        if not generic.all():
            bad = [self.outputs.names[i] for i in np.flatnonzero(~generic)]
            raise ControlLawNotApplicableError(
                "LinearizingDecouplingController",
                f"the inputs do not appear in the second derivative of {bad} (relative degree > 2): such an "
                "output does not depend on the actuated coordinates; choose another output",
            )

    def terms(self, q: np.ndarray, v: np.ndarray) -> DecouplingTerms:
        """y, c*, M* and the relative degrees at (q, v) (Eq. 35-36)."""
        q, v = as_state(self.robot, q, v)
        r = self.robot.reduced_dynamics(q, v, self.model)
        out = self.outputs._evaluate(q, r.qdot)  # q checked above, q' = F v computed
        HF = out.H @ r.F
        KiSC = np.linalg.solve(r.K, np.column_stack([r.S, r.C]))
        M_star = HF @ KiSC[:, :-1]
        c_star = HF @ KiSC[:, -1] + out.H @ r.Fdot_v + out.drift
        rows = np.abs(M_star).max(axis=1)
        degree = np.where(rows > 1e-12 * max(1.0, float(rows.max(initial=0.0))), 2, 3)
        return DecouplingTerms(out, c_star, M_star, degree)

    def relative_degrees(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """ν_i of every output at (q, v): the order of the first derivative whose τ-coefficient is not zero.

        y and y' = H F v never contain τ for outputs of the configuration; ν_i = 2 where
        the row i of M* = H F K⁻¹ S is not zero. A 3 marks a row that vanishes at this
        state (a singular configuration: the law does not apply there).
        """
        return self.terms(q, v).relative_degree

    def decoupling_matrix(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """M*(x) ∈ R^{m×nu} (Eq. 36)."""
        return self.terms(q, v).M_star

    def new_input(self, t: float, y: np.ndarray | None = None) -> np.ndarray:
        """w(t) ∈ R^m: given, or Λ⁻¹(y_d'' + α_1 y_d' + α_0 y_d) from the reference."""
        if self._w is not None:
            w = np.asarray(self._w(t), dtype=float)
            if w.shape != (self.outputs.size,):
                raise ShapeError("w(t)", (self.outputs.size,), w.shape, "one new input per output")
            return w
        ref = self.reference.evaluate(t)
        a0, a1 = self.alpha[:, 0], self.alpha[:, 1]
        return (ref.acceleration + a1 * ref.velocity + a0 * ref.position) / self.Lambda

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        d = self.terms(q, v)
        y, ydot = d.outputs.y, d.outputs.ydot
        a_star = self.alpha[:, 0] * y + self.alpha[:, 1] * ydot
        rhs = self.Lambda * self.new_input(t) - d.c_star - a_star
        return solve_decoupling(
            d.M_star,
            rhs,
            self.max_condition,
            "the decoupling matrix M* = H F K⁻¹ S (Eq. 36)",
            "the outputs are not independent here (an arm singularity, or a platform point on the wheel axis)",
        )


__all__ = ["DecouplingTerms", "LinearizingDecouplingController", "alpha_from_poles", "as_alpha"]
