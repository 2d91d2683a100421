"""Controllers for mm-dyn robots: callables ``(t, q, v) -> tau`` for :func:`mm_dyn.simulate` (Section 4).

- :class:`ComputedTorqueController`: feedback linearization in joint space, Eq. (29)-(32);
- :class:`LinearizingDecouplingController`: input-output linearizing-decoupling, Eq. (33)-(38);
- :class:`TwoStepController`: the two-step decoupling of a differential drive, Eq. (55)-(65);
- :class:`SlidingModeController`: robust sliding mode, Eq. (39)-(46);
- the reference interface (:mod:`mm_dyn.controllers.reference`), its shapes (:mod:`mm_dyn.controllers.references`)
  and outputs (:mod:`mm_dyn.controllers.outputs`).

Every controller takes the robot it believes in (which may differ from the plant), a
``model="full" | "no_coupling" | "decoupled"`` switch, its gains and a reference::

    import numpy as np
    import mm_dyn
    from mm_dyn.controllers import ComputedTorqueController, Ramp, SmoothStart, Stack, StraightLine

    plant, est = mm_dyn.load("omni_3dof_real"), mm_dyn.load("omni_3dof")
    ref = SmoothStart(Stack([StraightLine([0, 0], [0.1, 0]), Ramp(0, 0.0175), Ramp(0, 0.1),
                             Ramp(0.4, 0.05), Ramp(-0.8, 0.08)]), 1.0)   # q_d of (x, y, phi, joints)
    ctrl = ComputedTorqueController(est, ref, lam=3.0)                    # Eq. (29)-(31) on the estimate
    q0 = est.neutral()
    q0[est.independent_indices] = ref.position(0.0)
    traj = mm_dyn.simulate(plant, ctrl, q0, np.zeros(est.nv), t_final=5.0)
"""

from .base import ControlLawNotApplicableError, Controller
from .computed_torque import ComputedTorqueController
from .decoupling import DecouplingTerms, LinearizingDecouplingController, alpha_from_poles
from .outputs import FrameInPlatform, FramePosition, JointPosition, Output, OutputMap, OutputTerms, PlatformPoint
from .references import (
    Circle,
    Constant,
    FunctionReference,
    Oscillation,
    Ramp,
    Reference,
    ReferenceSample,
    SmoothStart,
    Stack,
    StraightLine,
)
from .sliding_mode import ParameterUncertainty, SlidingModeController
from .two_step import TwoStepController, arm_target

__all__ = [
    "Circle",
    "ComputedTorqueController",
    "Constant",
    "ControlLawNotApplicableError",
    "Controller",
    "DecouplingTerms",
    "FrameInPlatform",
    "FramePosition",
    "FunctionReference",
    "JointPosition",
    "LinearizingDecouplingController",
    "Oscillation",
    "Output",
    "OutputMap",
    "OutputTerms",
    "ParameterUncertainty",
    "PlatformPoint",
    "Ramp",
    "Reference",
    "ReferenceSample",
    "SlidingModeController",
    "SmoothStart",
    "Stack",
    "StraightLine",
    "TwoStepController",
    "alpha_from_poles",
    "arm_target",
]
