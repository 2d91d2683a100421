"""Frame kinematics on the kinematic coordinates q_k (platform pose and arm joints), for planning.

The planner and the costs evaluate a frame's world position p(q_k) ∈ R^3, its
Jacobian J(q_k) = ∂p/∂q_k ∈ R^{3×n_k} (or the 6×n_k twist Jacobian) and the time
derivative J'(q_k, q_k') many thousands of times per plan, so they call Pinocchio
directly on a private ``pinocchio.Data`` instead of the validated public methods
of :class:`~mm_dyn.MobileManipulator` (which re-check the arguments on every
call). The wheel angles move no frame other than the wheels' own, so they are
held at zero here; they are reconstructed after planning from the rolling
constraints (:meth:`~mm_dyn.MobileManipulator.complete_qdot`).

The map from q_k to Pinocchio's configuration (continuous joints as (cos, sin))
is probed once through the public :meth:`~mm_dyn.MobileManipulator.to_pinocchio`.
"""

from __future__ import annotations

import weakref

import numpy as np
import pinocchio as pin

from .._indexing import index_or_slice

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: FrameKinematics.shared's instances, per robot (dropped with the robot).
_SHARED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class FrameKinematics:
    """Position, Jacobian and Jacobian derivative of one frame w.r.t. the kinematic coordinates.

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator`.
        frame: Frame name (default: the robot's end effector).

    Attributes:
        kinematic_indices: Indices of q_k in the full q, shape (n_k,).
        n: n_k, the number of kinematic coordinates.
    """

    def __init__(self, robot, frame: str | None = None) -> None:
        self._last: tuple[bytes, np.ndarray, np.ndarray] | None = None
        self._pin_key: bytes | None = None  # the q_k (bytes) whose Pinocchio configuration _qpin holds
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.fid = robot.frame_id(frame)
        self.frame = frame if frame is not None else robot.end_effector
        self.kinematic_indices = np.asarray(robot.kinematic_indices, dtype=int)
        self.n = len(self.kinematic_indices)
        self._cols = index_or_slice(self.kinematic_indices)
        self._v = np.zeros(robot.n)  # Pinocchio's velocity: only the kinematic entries are ever written
        self._oMf = self.data.oMf  # the frame placements (a reference into self.data)
        # Where each kinematic coordinate lands in Pinocchio's configuration, probed through the
        # public to_pinocchio(): one entry (plain joint) or a (cos, sin) pair (continuous joint).
        zero = np.zeros(robot.n)
        self._qpin = robot.to_pinocchio(zero)
        plain_k, plain_p, cont_k, cont_p = [], [], [], []
        for j, i in enumerate(self.kinematic_indices):
            probe = zero.copy()
            probe[i] = 0.3
            changed = np.flatnonzero(np.abs(robot.to_pinocchio(probe) - self._qpin) > 1e-12)
            if len(changed) == 1:
                plain_k.append(j)
                plain_p.append(changed[0])
            else:
                cont_k.append(j)
                cont_p.append(changed[0])
        self._plain_k, self._plain_p = index_or_slice(plain_k), index_or_slice(plain_p)
        self._cont_k, self._cont_p = np.array(cont_k, dtype=int), np.array(cont_p, dtype=int)
        self._translation = self._live_translation()

    def _pin(self, qk: np.ndarray, key: bytes) -> np.ndarray:
        """Pinocchio's configuration of q_k (float array; ``key``: its bytes), rebuilt only when q_k changed."""
        if key == self._pin_key:
            return self._qpin
        qp = self._qpin
        qp[self._plain_p] = qk[self._plain_k]
        if self._cont_k.size:
            a = qk[self._cont_k]
            qp[self._cont_p] = np.cos(a)
            qp[self._cont_p + 1] = np.sin(a)
        self._pin_key = key
        return qp

    def _live_translation(self) -> np.ndarray | None:
        """The frame's translation as a view into ``self.data`` (Pinocchio's binding returns one), or ``None``
        where this Pinocchio version copies it. Reading the view skips the placement's Python wrapper."""
        view = self._oMf[self.fid].translation
        before = view.copy()
        probe = np.full(self.n, 0.7)
        pin.framesForwardKinematics(self.model, self.data, self._pin(probe, probe.tobytes()))
        fresh = self._oMf[self.fid].translation
        live = np.array_equal(view, fresh) and not np.array_equal(before, fresh)
        return view if live else None

    def _position(self) -> np.ndarray:
        """A copy of the frame's position from the placements last computed in ``self.data``."""
        view = self._translation
        return view.copy() if view is not None else self._oMf[self.fid].translation.copy()

    def _fortran_columns(self, M: np.ndarray) -> np.ndarray:
        """M[:, kinematic_indices] as a Fortran-ordered copy, the layout a gather gives (BLAS's summation
        order on a product with it depends on the layout, so the planner's results do too)."""
        if isinstance(self._cols, slice):
            return np.asfortranarray(M[:, self._cols])  # cheaper than the gather, same values and layout
        return M[:, self._cols]

    @classmethod
    def shared(cls, robot, frame: str | None = None) -> FrameKinematics:
        """The one instance of a robot and frame that the planner and its costs share.

        Within one right-hand side of the planner, the task map and a cost such as
        :class:`~mm_dyn.planning.TorqueNorm` ask for the same frame's Jacobian at the
        same q_k; one instance answers the second from its last result. A new
        instance is made after :meth:`~mm_dyn.MobileManipulator.refresh`.
        """
        per_robot = _SHARED.setdefault(robot, {})
        key = frame if frame is not None else robot.end_effector
        entry = per_robot.get(key)
        # robot.refresh() (after an in-place edit of robot.model) gives the robot new data: start afresh
        if entry is None or entry[0] is not robot.data:
            entry = per_robot[key] = (robot.data, cls(robot, frame))
        return entry[1]

    def jacobian6(self, qk: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position p ∈ R^3 [m] and twist Jacobian [linear; angular] ∈ R^{6×n_k} at q_k (read-only arrays)."""
        qk = np.asarray(qk, dtype=float)
        key = qk.tobytes()
        last = self._last
        if last is not None and last[0] == key:
            return last[1], last[2]
        J = pin.computeFrameJacobian(self.model, self.data, self._pin(qk, key), self.fid, _LWA)
        p, Jk = self._position(), self._fortran_columns(J)
        p.setflags(write=False)
        Jk.setflags(write=False)
        self._last = (key, p, Jk)
        return p, Jk

    def last_jacobian(self) -> tuple[bytes, np.ndarray, np.ndarray] | None:
        """The latest answer of :meth:`jacobian6`, (q_k's bytes, p, J), to hand back to :meth:`recall`."""
        return self._last

    def recall(self, entry: tuple[bytes, np.ndarray, np.ndarray] | None) -> None:
        """Make ``entry`` (from :meth:`last_jacobian`) the answer :meth:`jacobian6` reuses: a caller that
        visits several configurations in turn (the planner's ensembles) gets each one's Jacobian back
        without recomputing it."""
        self._last = entry

    def jacobian(self, qk: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position p ∈ R^3 [m] and position Jacobian J = ∂p/∂q_k ∈ R^{3×n_k} at q_k."""
        p, J = self.jacobian6(qk)
        return p, J[:3]

    def position(self, qk: np.ndarray) -> np.ndarray:
        """World position p(q_k) ∈ R^3 [m]."""
        qk = np.asarray(qk, dtype=float)
        pin.framesForwardKinematics(self.model, self.data, self._pin(qk, qk.tobytes()))
        return self._position()

    def jacobian6_dot(self, qk: np.ndarray, qk_dot: np.ndarray) -> np.ndarray:
        """J'(q_k, q_k') = Σ_i ∂J/∂q_i q_i' ∈ R^{6×n_k}: the twist Jacobian's time derivative along q_k'.

        With q_k' = e_i it is the partial derivative ∂J/∂q_i (exact, Pinocchio's
        analytic derivative; no finite difference).
        """
        return self._fortran_columns(self.frame_jacobian_dot(qk, qk_dot))

    def frame_jacobian_dot(self, qk: np.ndarray, qk_dot: np.ndarray) -> np.ndarray:
        """J' of :meth:`jacobian6_dot` on all of Pinocchio's velocity coordinates, 6×nv (columns of the
        wheels included; select the kinematic ones with ``kinematic_indices``)."""
        qk = np.asarray(qk, dtype=float)
        self._v[self._cols] = qk_dot
        pin.computeJointJacobiansTimeVariation(self.model, self.data, self._pin(qk, qk.tobytes()), self._v)
        return pin.getFrameJacobianTimeVariation(self.model, self.data, self.fid, _LWA)

    def jacobian_dot(self, qk: np.ndarray, qk_dot: np.ndarray) -> np.ndarray:
        """Position rows of :meth:`jacobian6_dot`, ∈ R^{3×n_k} [m/s per unit q']."""
        return self.jacobian6_dot(qk, qk_dot)[:3]

    def jacobian_partials(self, qk: np.ndarray, rows: slice | np.ndarray = slice(0, 3)) -> np.ndarray:
        """∂J/∂q_i for every kinematic coordinate, shape (n_k, len(rows), n_k)."""
        out = []
        e = np.zeros(self.n)
        for i in range(self.n):
            e[i] = 1.0
            out.append(self.jacobian6_dot(qk, e)[rows])
            e[i] = 0.0
        return np.array(out)


def is_planar(robot, frame: str | None = None, samples: int = 3, tol: float = 1e-12) -> bool:
    """True when no kinematic coordinate moves the frame vertically (a planar mobile manipulator)."""
    kin = FrameKinematics(robot, frame)
    rng = np.random.default_rng(0)
    for _ in range(samples):
        q = robot.random_configuration(rng)[kin.kinematic_indices]
        _, J = kin.jacobian(q)
        if np.abs(J[2]).max() > tol:
            return False
    return True
