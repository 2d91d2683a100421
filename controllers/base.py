"""The controller protocol and what every control law shares.

A controller is a callable

.. math:: \\tau = \\kappa(t, q, v) \\in \\mathbb{R}^{n_u}

with t [s], q ∈ R^n the minimal coordinates and v ∈ R^{nv} the reduced velocity
of the plant, which :func:`mm_dyn.simulate` evaluates at every integration
stage. It holds the robot it believes in (its model of the plant, which may
carry other parameters than the plant: ``omni_3dof`` controlling
``omni_3dof_real``) and a model variant, ``"full"``, ``"no_coupling"`` or
``"decoupled"`` (see :mod:`mm_dyn.dynamics`), that selects which platform–arm
interaction terms the law compensates.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from scipy.linalg import lapack

from mm_dyn.dynamics import MODEL_VARIANTS
from mm_dyn.exceptions import (
    InvalidArgumentError,
    MmDynError,
    ModelVariantError,
    NonFiniteError,
    ShapeError,
    SingularConfigurationError,
)
from mm_dyn.robot import MobileManipulator


class ControlLawNotApplicableError(MmDynError, ValueError):
    """A control law that does not apply to this robot or to these outputs.

    Attributes:
        law: The controller's name.
        reason: Why it does not apply.
    """

    def __init__(self, law: str, reason: str) -> None:
        self.law = law
        self.reason = reason
        super().__init__(f"{law} does not apply: {reason}")


class Controller(ABC):
    """Base class of the control laws: a callable (t, q, v) -> τ for :func:`mm_dyn.simulate`.

    Args:
        robot: The robot the controller believes in (its model of the plant).
        model: Model variant used by the law: ``"full"``, ``"no_coupling"`` or ``"decoupled"``.

    Raises:
        InvalidArgumentError: ``robot`` is not a :class:`~mm_dyn.MobileManipulator`.
        ModelVariantError: unknown ``model``.
    """

    #: Name used in messages and tables.
    law_name: str = "controller"

    def __init__(self, robot: MobileManipulator, model: str = "full") -> None:
        if not isinstance(robot, MobileManipulator):
            raise InvalidArgumentError("robot", robot, "a MobileManipulator (mm_dyn.load or mm_dyn.compose)")
        if model not in MODEL_VARIANTS:
            raise ModelVariantError(model, MODEL_VARIANTS)
        self.robot = robot
        self.model = model

    @abstractmethod
    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Input τ ∈ R^{nu} [N·m, N] in the order of ``robot.input_names``."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(robot={self.robot.name!r}, model={self.model!r})"


def require_integrable(robot: MobileManipulator, law: str) -> None:
    """Raise unless the robot's reduced velocity v is the derivative of q[independent_indices].

    That holds when the platform has no nonholonomic constraint on its pose
    (omnidirectional platforms, or no wheels): then (x, y, phi) are among the
    independent coordinates and every entry of v integrates to a configuration
    coordinate that a law in joint space can track.

    Raises:
        ControlLawNotApplicableError: a nonholonomic platform (a differential drive).
    """
    if robot.constraint.k_kinematic > 0 or not set(robot.base_indices) <= set(robot.independent_indices.tolist()):
        raise ControlLawNotApplicableError(
            law,
            f"robot {robot.name!r} has a nonholonomic platform ({type(robot.platform).__name__}): its reduced "
            "velocity v = (" + ", ".join(robot.reduced_velocity_names[:6]) + ", ...) does not integrate to the "
            "platform pose, so the pose cannot be tracked in joint space; use an omnidirectional platform, or "
            "LinearizingDecouplingController / TwoStepController with outputs of the configuration",
        )


def require_fully_actuated(robot: MobileManipulator, law: str, samples: int = 3) -> None:
    """Raise unless S = Fᵀ E has full row rank nv, so that any v' has an input τ.

    Passive joints (``passive_joints=``), passive casters that leave the base
    under-actuated, or a platform whose inputs do not reach every reduced
    velocity make S rank-deficient: a law that inverts S (computed torque,
    sliding mode) would then silently apply the least-squares torque.

    Raises:
        ControlLawNotApplicableError: S has rank < nv at a sampled configuration.
    """
    rng = np.random.default_rng(0)
    for _ in range(samples):
        q = robot.random_configuration(rng)
        S = robot.F(q)[robot.input_indices].T
        rank = np.linalg.matrix_rank(S)
        if rank < robot.nv:
            missing = [n for n in robot.reduced_velocity_names if n not in robot.input_names]
            raise ControlLawNotApplicableError(
                law,
                f"robot {robot.name!r} is under-actuated: S = Fᵀ E has rank {rank} < nv = {robot.nv}, so some "
                "accelerations need inputs that do not exist (unactuated reduced velocities: "
                + (", ".join(missing[:6]) or "none")
                + "); lock those joints (locked_joints=[...]), actuate them, or use a law on fewer outputs "
                "(LinearizingDecouplingController)",
            )


def as_gain_matrix(name: str, value, size: int, *, what: str = "gain") -> np.ndarray:
    """A symmetric positive definite gain matrix ∈ R^{size×size} from a scalar, a vector or a matrix.

    A scalar λ gives λ I, a vector of length ``size`` the diagonal matrix.

    Raises:
        ShapeError: wrong shape.
        NonFiniteError: NaN or inf.
        InvalidArgumentError: not symmetric positive definite.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, (size, size), (), f"not numeric: {exc}") from exc
    if arr.ndim == 0:
        arr = arr * np.eye(size)
    elif arr.shape == (size,):
        arr = np.diag(arr)
    elif arr.shape != (size, size):
        raise ShapeError(name, (size, size), arr.shape, f"a scalar, a vector of {size} or a {size}×{size} {what}")
    if not np.isfinite(arr).all():
        raise NonFiniteError(name, np.flatnonzero(~np.isfinite(arr.ravel())))
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-12):
        raise InvalidArgumentError(name, arr.tolist(), f"a symmetric {what}")
    eig = np.linalg.eigvalsh(arr)
    if eig.min() <= 0.0:
        raise InvalidArgumentError(
            name, arr.tolist(), f"a positive definite {what} (smallest eigenvalue {eig.min():g})"
        )
    return arr


def as_positive_vector(name: str, value, size: int, *, allow_zero: bool = False) -> np.ndarray:
    """A vector ∈ R^size of positive (or non-negative) entries from a scalar or a vector.

    Raises:
        ShapeError: wrong shape.
        NonFiniteError: NaN or inf.
        InvalidArgumentError: an entry ≤ 0 (< 0 with ``allow_zero``).
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, (size,), (), f"not numeric: {exc}") from exc
    if arr.ndim == 0:
        arr = np.full(size, float(arr))
    if arr.shape != (size,):
        raise ShapeError(name, (size,), arr.shape, f"a scalar or a vector of {size}")
    if not np.isfinite(arr).all():
        raise NonFiniteError(name, np.flatnonzero(~np.isfinite(arr)))
    bad = arr < 0 if allow_zero else arr <= 0
    if bad.any():
        raise InvalidArgumentError(name, arr.tolist(), "non-negative entries" if allow_zero else "positive entries")
    return arr


def as_state(robot: MobileManipulator, q, v) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) as float arrays, with the robot's shape and finiteness checks."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    if q.shape != (robot.n,) or v.shape != (robot.nv,) or not (np.isfinite(q).all() and np.isfinite(v).all()):
        q = robot._check_q(q)
        v = robot._check_v(v)
    return q, v


def solve_inputs(S: np.ndarray, f: np.ndarray) -> np.ndarray:
    """τ with S τ = f, S = F[input rows]ᵀ ∈ R^{nv×nu}: exact for square S, least-norm otherwise.

    The square case is one LAPACK ``gesv`` call: ``np.linalg.solve`` costs several times
    more on the small systems of a control law, which runs at every integration stage.

    Raises:
        SingularConfigurationError: a square S is singular at this state.
    """
    if S.shape[0] != S.shape[1]:
        return np.linalg.lstsq(S, f, rcond=None)[0]
    _, _, tau, info = lapack.dgesv(S, f)
    if info != 0:
        raise SingularConfigurationError(
            "the input map S = F[inputs]ᵀ", np.inf, "the inputs cannot produce every reduced force here"
        )
    return tau


__all__ = [
    "ControlLawNotApplicableError",
    "Controller",
    "as_gain_matrix",
    "as_positive_vector",
    "as_state",
    "require_fully_actuated",
    "require_integrable",
    "solve_inputs",
]
