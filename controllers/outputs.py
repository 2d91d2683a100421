"""Outputs y = h(q) of the configuration, with their Jacobian and drift, for output-space control.

An output is a function of the configuration only (Eq. 33 with M(x, t) = 0), so

.. math::
    \\dot y = H(q)\\,\\dot q, \\qquad
    \\ddot y = H(q)\\,\\ddot q + \\dot H(q, \\dot q)\\,\\dot q, \\qquad
    H = \\partial h / \\partial q \\in \\mathbb{R}^{m\\times n}

and, with q' = F v and q'' = F v' + F' v on the reduced model K v' = S τ + C,

.. math:: \\ddot y = H F K^{-1} (S\\tau + C) + H \\dot F v + \\dot H \\dot q

τ appears at the second derivative (relative degree 2) wherever the row of
H F K⁻¹ S is not zero. The kinds:

- :class:`FramePosition`: a frame's position in the world (default: the end effector);
- :class:`PlatformPoint`: a point fixed in the platform frame, in the world (the set
  point p_s of Eq. 57);
- :class:`FrameInPlatform`: a frame's position in the platform frame (the arm's end
  point ^p p_e of Eq. 55);
- :class:`JointPosition`: one coordinate of q (a joint angle, the platform heading).

:class:`OutputMap` binds a list of outputs to a robot (checking the frame and joint
names) and evaluates y, y', H and Ḣq' at a state with one kinematics pass per model.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mm_dyn._indexing import index_or_slice
from mm_dyn.exceptions import InvalidArgumentError, ShapeError
from mm_dyn.robot import MobileManipulator

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_AXES = {"x": 0, "y": 1, "z": 2}


def _axes(axes: str | Sequence[int]) -> tuple[int, ...]:
    if isinstance(axes, str):
        bad = [a for a in axes if a not in _AXES]
        if bad or not axes or len(set(axes)) != len(axes):
            raise InvalidArgumentError("axes", axes, "distinct letters among 'x', 'y', 'z', e.g. 'xy'")
        return tuple(_AXES[a] for a in axes)
    out = tuple(int(a) for a in axes)
    if not out or any(a not in (0, 1, 2) for a in out) or len(set(out)) != len(out):
        raise InvalidArgumentError("axes", axes, "distinct indices among 0, 1, 2")
    return out


class Output(ABC):
    """One block of outputs, a function of the configuration q (abstract).

    Every kind reduces to the position of a frame in one of two Pinocchio models: the
    robot's (world positions; a platform point becomes an operational frame on the
    platform body) or the robot with its planar base locked at the origin (positions
    in the platform frame: the arm hangs below the platform joint, so its pose
    relative to the platform does not depend on x, y, phi). Pinocchio then gives y,
    H = ∂y/∂q and Ḣq' (the classical acceleration at q'' = 0) directly.
    """

    size: int
    names: tuple[str, ...]

    @abstractmethod
    def _check(self, robot: MobileManipulator) -> None:
        """Raise if the output's frame or joint does not exist on ``robot``."""


class FramePosition(Output):
    """World position of a frame, y = ^w p_f(q)[axes] [m] (Eq. 2; Eq. 47 for the planar robot).

    Args:
        frame: Frame name (default: the robot's end effector).
        axes: World axes kept, e.g. ``"xy"`` or ``"xyz"``.
    """

    def __init__(self, frame: str | None = None, axes: str | Sequence[int] = "xyz") -> None:
        self.frame = frame
        self.axes = _axes(axes)
        self.size = len(self.axes)
        label = frame or "end_effector"
        self.names = tuple(f"{label}.{'xyz'[a]} [m]" for a in self.axes)

    def _check(self, robot):
        robot.frame_id(self.frame)


class PlatformPoint(Output):
    """World position of a point fixed in the platform frame (the set point p_s, Eq. 56-57).

    .. math:: y = p_p + R_p(\\varphi)\\,{}^p c, \\qquad {}^p c = (l_x, l_y, l_z)

    Args:
        point: ^p c in the platform frame, shape (2,) or (3,) [m].
        axes: World axes kept (default ``"xy"``).
    """

    def __init__(self, point=(0.0, 0.0, 0.0), axes: str | Sequence[int] = "xy") -> None:
        c = np.asarray(point, dtype=float).ravel()
        if c.shape not in ((2,), (3,)):
            raise ShapeError("point", (3,), c.shape, "(l_x, l_y) or (l_x, l_y, l_z) in the platform frame [m]")
        if not np.isfinite(c).all():
            raise InvalidArgumentError("point", c.tolist(), "finite coordinates [m]")
        self.point = np.concatenate([c, [0.0]]) if c.size == 2 else c
        self.axes = _axes(axes)
        self.size = len(self.axes)
        self.names = tuple(f"set_point.{'xyz'[a]} [m]" for a in self.axes)

    def _check(self, robot):
        return None


class FrameInPlatform(Output):
    """Position of a frame in the platform frame, y = R_pᵀ (p_f - p_p)[axes] [m] (Eq. 55).

    Args:
        frame: Frame name (default: the end effector).
        axes: Platform-frame axes kept, e.g. ``"xy"``.
    """

    def __init__(self, frame: str | None = None, axes: str | Sequence[int] = "xyz") -> None:
        self.frame = frame
        self.axes = _axes(axes)
        self.size = len(self.axes)
        label = frame or "end_effector"
        self.names = tuple(f"{label}.p{'xyz'[a]} [m]" for a in self.axes)

    def _check(self, robot):
        robot.frame_id(self.frame)


class JointPosition(Output):
    """One coordinate of q: y = q_i (a joint angle [rad], or platform_x/y [m], platform_yaw [rad]).

    Args:
        joint: Coordinate name (``robot.coordinate_names``).
    """

    def __init__(self, joint: str) -> None:
        if not isinstance(joint, str):
            raise InvalidArgumentError("joint", joint, "a coordinate name (see robot.coordinate_names)")
        self.joint = joint
        self.size = 1
        self.names = (joint,)

    def _check(self, robot):
        robot.index(self.joint)


@dataclass(frozen=True)
class OutputTerms:
    """Outputs and their derivatives' ingredients at one state.

    Attributes:
        y: Outputs, shape (m,).
        ydot: y' = H q', shape (m,).
        H: ∂y/∂q, shape (m, n).
        drift: Ḣ q' (the part of y'' at q'' = 0), shape (m,).
    """

    y: np.ndarray
    ydot: np.ndarray
    H: np.ndarray
    drift: np.ndarray


class OutputMap:
    """Outputs bound to a robot: y = [h_1(q); h_2(q); ...] ∈ R^m.

    Args:
        robot: The robot.
        outputs: The :class:`Output` blocks, in order.

    Raises:
        FrameNotFoundError, JointNotFoundError: a name the robot does not have.
        InvalidArgumentError: an entry that is not an :class:`Output`.
    """

    def __init__(self, robot: MobileManipulator, outputs: Sequence[Output]) -> None:
        outputs = [outputs] if isinstance(outputs, Output) else list(outputs)
        if not outputs:
            raise InvalidArgumentError("outputs", outputs, "at least one Output")
        for i, o in enumerate(outputs):
            if not isinstance(o, Output):
                raise InvalidArgumentError(
                    f"outputs[{i}]", o, "an Output (FramePosition, PlatformPoint, FrameInPlatform, JointPosition)"
                )
            o._check(robot)
        self.robot = robot
        self.outputs = tuple(outputs)
        self.size = sum(o.size for o in outputs)
        self.names = tuple(n for o in outputs for n in o.names)
        n = robot.n
        world = robot.model.copy()
        locked = None
        rows: list[tuple[str, int, list[int]]] = []  # (model, frame id or coordinate, rows of y)
        for k, o in enumerate(outputs):
            ax = list(getattr(o, "axes", ()))
            if isinstance(o, FramePosition):
                rows.append(("world", world.getFrameId(robot.model.frames[robot.frame_id(o.frame)].name), ax))
            elif isinstance(o, PlatformPoint):
                pf = world.frames[robot.platform_frame_id]
                placement = pf.placement * pin.SE3(np.eye(3), o.point)
                fid = world.addFrame(
                    pin.Frame(
                        f"_output_{k}", pf.parentJoint, robot.platform_frame_id, placement, pin.FrameType.OP_FRAME
                    )
                )
                rows.append(("world", fid, ax))
            elif isinstance(o, FrameInPlatform):
                if locked is None:
                    locked = pin.buildReducedModel(robot.model, [1, 2, 3], pin.neutral(robot.model))
                name = robot.model.frames[robot.frame_id(o.frame)].name
                rows.append(("platform", locked.getFrameId(name), ax))
            else:
                rows.append(("joint", robot.index(o.joint), [0]))
        # (kind, index, axes, their count); consecutive axes as slices: basic indexing costs a
        # fraction of a gather, at every stage
        self._rows = [(kind, idx, index_or_slice(ax), len(ax)) for kind, idx, ax in rows]
        self._world, self._world_data = world, world.createData()
        self._locked = locked
        self._locked_data = None if locked is None else locked.createData()
        self._need_world = any(r[0] == "world" for r in rows)
        self._zeros_n = np.zeros(n)
        self._zeros_arm = np.zeros(n - 3)

    def evaluate(self, q: np.ndarray, qdot: np.ndarray) -> OutputTerms:
        """y, y', H and Ḣq' at (q, q'), each of shape (n,)."""
        return self._evaluate(self.robot._check_q(q), self.robot._check_qdot(qdot))

    def _evaluate(self, q: np.ndarray, qdot: np.ndarray) -> OutputTerms:
        """:meth:`evaluate` at float arrays q, q' of shape (n,) the caller has checked (a control law's state)."""
        robot = self.robot
        n = robot.n
        qp = robot._to_pin(q)
        if self._need_world:
            m, d = self._world, self._world_data
            pin.computeJointJacobians(m, d, qp)
            pin.forwardKinematics(m, d, qp, qdot, self._zeros_n)
            pin.updateFramePlacements(m, d)
        if self._locked is not None:
            ml, dl = self._locked, self._locked_data
            qa, va = qp[3:], qdot[3:]
            pin.computeJointJacobians(ml, dl, qa)
            pin.forwardKinematics(ml, dl, qa, va, self._zeros_arm)
            pin.updateFramePlacements(ml, dl)
        H = np.zeros((self.size, n))
        y = np.empty(self.size)
        drift = np.zeros(self.size)
        i = 0
        for kind, idx, ax, k in self._rows:
            if kind == "joint":
                y[i] = q[idx]
                H[i, idx] = 1.0
            elif kind == "world":
                m, d = self._world, self._world_data
                y[i : i + k] = d.oMf[idx].translation[ax]
                H[i : i + k] = pin.getFrameJacobian(m, d, idx, _LWA)[ax]
                drift[i : i + k] = pin.getFrameClassicalAcceleration(m, d, idx, _LWA).linear[ax]
            else:
                m, d = self._locked, self._locked_data
                y[i : i + k] = d.oMf[idx].translation[ax]
                H[i : i + k, 3:] = pin.getFrameJacobian(m, d, idx, _LWA)[ax]
                drift[i : i + k] = pin.getFrameClassicalAcceleration(m, d, idx, _LWA).linear[ax]
            i += k
        return OutputTerms(y, H @ qdot, H, drift)

    def value(self, q: np.ndarray) -> np.ndarray:
        """y = h(q) ∈ R^m."""
        return self.evaluate(q, self._zeros_n).y


__all__ = [
    "FrameInPlatform",
    "FramePosition",
    "JointPosition",
    "Output",
    "OutputMap",
    "OutputTerms",
    "PlatformPoint",
]
