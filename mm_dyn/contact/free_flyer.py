"""The robot's tree on a free-flyer base: the floor's out-of-plane reactions as Lagrange multipliers.

The planar base joint silently absorbs the vertical force and the two horizontal moments that
the floor supplies. On the same tree with a free-flyer base, the flat motion is three more
constraints, v_z = ω_x = ω_y = 0 in the base frame (their drift is zero: for a free-flyer the
joint acceleration is the time derivative of the base-frame twist), and Pinocchio's KKT solve
returns their multipliers, (F_z, M_x, M_y) of the contact wrench about the base origin, beside
those of the wheel constraints. With the base at the identity pose the results are in the
platform frame (gravity is vertical: the heading changes nothing but that frame).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..body_frame import tree_on_base


def planar_columns(n: int) -> np.ndarray:
    """Indices of ν (planar body model, n entries) in the free-flyer body model's velocity (n + 3 entries).

    (v_x, v_y, ω_z) of the base go to entries 0, 1 and 5, the joint speeds to 6, 7, ...: shape (n,).
    """
    return np.r_[0, 1, 5, 6 : n + 3]


def free_flyer_body_model(robot) -> pin.Model:
    """The robot's tree on a free-flyer base, continuous joints as 1-DOF revolute joints (nv = n + 3).

    Its velocity is (v_x, v_y, v_z, ω_x, ω_y, ω_z, the joint speeds) in the base frame
    (:func:`planar_columns` places the planar body model's ν in it).
    """
    model = robot.model
    out = tree_on_base(model, pin.JointModelFreeFlyer(), "_free_flyer", "platform_free_flyer")
    out.armature = np.concatenate([np.zeros(3), np.asarray(model.armature, dtype=float)])
    return out


__all__ = ["free_flyer_body_model", "planar_columns"]
