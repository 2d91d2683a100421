"""Kinematics in minimal coordinates: frame poses, Jacobians J(q), J'(q, q') q', manipulability.

Every Jacobian is taken with respect to the minimal coordinates q ∈ R^n and
expressed in the world frame at the frame's origin (Pinocchio's
``LOCAL_WORLD_ALIGNED``): for a frame at position p(q) with angular velocity w,

.. math:: [\\dot p;\\ \\omega] = J(q)\\,\\dot q, \\qquad J(q) \\in \\mathbb{R}^{6\\times n}

(the paper's Eq. 4 with the position rows; Eq. 47-48 for the planar robot).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .exceptions import FrameNotFoundError
from .urdf_model import find_frame

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class KinematicsMixin:
    """Kinematics methods of :class:`~mm_dyn.MobileManipulator`."""

    def frame_id(self, frame: str | None = None) -> int:
        """Pinocchio index of a frame (default: the end effector)."""
        if frame is None:
            return self.ee_frame_id
        fid = find_frame(self.model, frame)
        if fid is None:
            raise FrameNotFoundError(str(frame), [f.name for f in self.model.frames if f.name != "universe"])
        return fid

    def transform_frame_to_world(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """Homogeneous transform of a frame to the world, ^wT_frame ∈ R^{4×4} [m] (Eq. 1)."""
        q = self._check_q(q)
        fid = self.frame_id(frame)
        return self._placement(q, fid).homogeneous

    def _placement(self, q: np.ndarray, fid: int) -> pin.SE3:
        pin.forwardKinematics(self.model, self.data, self._to_pin(q))
        return pin.updateFramePlacement(self.model, self.data, fid)

    def transform_end_effector_to_world(self, q: np.ndarray) -> np.ndarray:
        """^wT_e(q) ∈ R^{4×4}, the end-effector pose in the world [m]."""
        return self.transform_frame_to_world(q)

    def transform_platform_to_world(self, q: np.ndarray) -> np.ndarray:
        """^wT_p(q) ∈ R^{4×4}, the platform frame (x, y, phi) in the world [m]."""
        return self.transform_frame_to_world(q, "platform")

    def end_effector_position(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """World position f(q) ∈ R^3 of the end effector (or ``frame``) [m] (Eq. 2)."""
        q = self._check_q(q)
        return self._placement(q, self.frame_id(frame)).translation.copy()

    def frame_position_in_platform(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """Position of a frame (default end effector) in the platform frame, ^p p ∈ R^3 [m]."""
        q = self._check_q(q)
        pin.forwardKinematics(self.model, self.data, self._to_pin(q))
        oMf = pin.updateFramePlacement(self.model, self.data, self.frame_id(frame))
        oMp = pin.updateFramePlacement(self.model, self.data, self.platform_frame_id)
        return oMp.actInv(oMf).translation.copy()

    def jacobian(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """J(q) ∈ R^{6×n}: [linear; angular] velocity of a frame per unit q', world axes."""
        q = self._check_q(q)
        return self._jacobian(q, self.frame_id(frame))

    def _jacobian(self, q: np.ndarray, fid: int) -> np.ndarray:
        return pin.computeFrameJacobian(self.model, self.data, self._to_pin(q), fid, _LWA)

    def position_jacobian(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """J_p(q) ∈ R^{3×n}: d f(q) / d q, the position rows of :meth:`jacobian`."""
        return self.jacobian(q, frame)[:3]

    def jacobian_dot_qdot(self, q: np.ndarray, qdot: np.ndarray, frame: str | None = None) -> np.ndarray:
        """J'(q, q') q' ∈ R^6: the frame's classical acceleration at q'' = 0 [m/s², rad/s²].

        Its first three entries are d²f/dt² - J q'' for the position f(q).
        """
        q = self._check_q(q)
        qdot = self._check_qdot(qdot)
        return self._jacobian_dot_qdot(q, qdot, self.frame_id(frame))

    def _jacobian_dot_qdot(self, q: np.ndarray, qdot: np.ndarray, fid: int) -> np.ndarray:
        pin.forwardKinematics(self.model, self.data, self._to_pin(q), qdot, np.zeros(self.n))
        return pin.getFrameClassicalAcceleration(self.model, self.data, fid, _LWA).vector.copy()

    def manipulability(self, q: np.ndarray, frame: str | None = None, rows: slice | list[int] = slice(0, 3)) -> float:
        """Yoshikawa's manipulability sqrt(det(J Jᵀ)) of the selected rows of J (default: position)."""
        J = self.jacobian(q, frame)[rows]
        return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))
