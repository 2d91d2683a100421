"""Random robots for testing code against mobile manipulators nobody chose.

:func:`random_robot` writes the URDF of a random wheeled mobile manipulator (every wheel
kind mm-dyn supports, arms of random depth with revolute, continuous and prismatic joints
about random axes, valid random inertias, damping, mimic, locked and passive joints) and
returns it with the matching platform spec::

    import numpy as np
    import mm_dyn
    from mm_dyn.testing import random_robot

    for seed in range(100):
        rr = random_robot(seed)          # URDF text, platform spec, end effector, locked/passive joints
        robot = rr.load()                # mm_dyn.load(<temporary file>, platform=rr.platform, ...)
        controller = my_controller(robot)  # yours: (t, q, v) -> tau
        q0 = robot.random_configuration(seed)
        traj = mm_dyn.simulate(robot, controller, q0, np.zeros(robot.nv), t_final=1.0, dt=1e-3)
        assert np.isfinite(traj.q).all(), f"random_robot({seed}) [{rr.arrangement}]"

The same seed (and options) gives the same robot, so a failing seed is a regression case;
with Hypothesis, draw the seed (``@given(st.integers(0, 2**31 - 1))``) and let it shrink and
store the failures. ``random_robot(seed, kind="mecanum")`` fixes the wheel arrangement,
``defect="skid_steer"`` (and the other keys of :data:`ARRANGEMENTS`' ``defects``) writes a
layout without a valid model, whose :attr:`RandomRobot.expected_error` loading must raise.
:data:`ARRANGEMENTS` holds the wheel arrangements; :func:`register_arrangement` adds one
(:func:`steered_module` writes a steering joint with its wheel or two-wheel module).
On a base with several steered wheels ``robot.random_configuration`` is steering-consistent
(the coordinated steering angles meet the instantaneous centre of rotation of the others);
pass a configuration of your own through ``robot.consistent_steering(q)`` first.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._urdf_writer import UrdfWriter, box, random_inertia, random_unit, rotation_rpy
from .exceptions import InvalidArgumentError, MmDynError
from .platforms import Platform
from .testing_arrangements import ARRANGEMENTS, BASE_LINK, Arrangement, PlatformBuilder, register_arrangement
from .testing_steered import steered_module  # registers the steered and skid-steer arrangements
from .urdf_model import MimicSpec

ARM_JOINT_KINDS: tuple[str, ...] = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class RandomRobot:
    """A generated wheeled mobile manipulator: its URDF and everything needed to load it.

    Attributes:
        seed: The seed it was generated from (the same seed and options give the same robot).
        name: Robot name (``random_<seed>``).
        urdf: The URDF document.
        arrangement: Name of the wheel arrangement (a key of
            :data:`mm_dyn.testing.ARRANGEMENTS`).
        platform: The matching platform spec (None where the defect is in the spec itself: ``spec_error``).
        end_effector: End-effector frame (a massless tool link at the end of the first arm).
        arm_joints: Every arm joint (revolute, continuous or prismatic), arms in order.
        wheel_joints: The wheel and caster joints.
        locked_joints: Joints to lock, ``{name: value [rad or m]}`` (``load(locked_joints=...)``).
        passive_joints: Unactuated arm joints (``load(passive_joints=...)``).
        mimics: The ``<mimic>`` joints written in the URDF.
        massless_links: Links written without ``<inertial>``.
        defect: The deliberate defect (None for a valid robot).
        expected_error: The mm-dyn error that loading must raise (None for a valid robot).
        spec_error: For a defect of the platform spec itself (a skid-steer side with one wheel), the
            error its constructor raised when the robot was generated; :meth:`load` raises it.
    """

    seed: int
    name: str
    urdf: str
    arrangement: str
    platform: Platform | None
    end_effector: str
    arm_joints: tuple[str, ...]
    wheel_joints: tuple[str, ...]
    locked_joints: Mapping[str, float] = field(default_factory=dict)
    passive_joints: tuple[str, ...] = ()
    mimics: tuple[MimicSpec, ...] = ()
    massless_links: tuple[str, ...] = ()
    defect: str | None = None
    expected_error: type[MmDynError] | None = None
    spec_error: MmDynError | None = None

    def write(self, directory: str | Path) -> Path:
        """Write the URDF as ``<directory>/<name>.urdf`` and return its path."""
        path = Path(directory) / f"{self.name}.urdf"
        path.write_text(self.urdf)
        return path

    def load_kwargs(self) -> dict:
        """The keyword arguments of :func:`mm_dyn.load` for this robot (besides the path)."""
        return {
            "platform": self.platform,
            "end_effector": self.end_effector,
            "locked_joints": dict(self.locked_joints),
            "passive_joints": list(self.passive_joints),
            "name": self.name,
        }

    def load(self, directory: str | Path | None = None, **kwargs):
        """Write the URDF and load it with :func:`mm_dyn.load`.

        Args:
            directory: Where the URDF goes; ``None`` uses a temporary directory that is removed
                when the returned robot is garbage-collected.
            **kwargs: Passed to :func:`mm_dyn.load`, overriding :meth:`load_kwargs` (e.g. ``friction=False``).

        Returns:
            The :class:`~mm_dyn.MobileManipulator`.

        Raises:
            MmDynError: ``expected_error`` for a robot generated with a ``defect``.
        """
        from .loading import load  # noqa: PLC0415

        if self.spec_error is not None:
            raise self.spec_error

        tmp = None
        if directory is None:
            tmp = tempfile.mkdtemp(prefix="mm_dyn_random_")
            directory = tmp
        try:
            robot = load(self.write(directory), **{**self.load_kwargs(), **kwargs})
        except BaseException:
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
            raise
        if tmp is not None:
            weakref.finalize(robot, shutil.rmtree, tmp, True)
        return robot


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


@dataclass
class _Arms:
    rng: np.random.Generator
    urdf: UrdfWriter
    mass_range: tuple[float, float]
    damping: bool
    massless: bool
    joints: list[tuple[str, str, np.ndarray]] = field(default_factory=list)  # (name, kind, axis)
    massless_links: list[str] = field(default_factory=list)
    limits: dict[str, tuple[float, float]] = field(default_factory=dict)

    def body(self, name: str, length: float, allow_massless: bool) -> str:
        rng = self.rng
        if allow_massless and self.massless and rng.random() < 0.15:
            self.massless_links.append(name)
            return self.urdf.link(name)
        mass = _log_uniform(rng, *self.mass_range)
        com = rng.uniform(-0.5, 0.5, size=3) * length + np.array([0.0, 0.0, 0.5 * length])
        return self.urdf.link(name, mass, com, random_inertia(rng, mass, length), box((0.05, 0.05, max(length, 0.01))))

    def arm(self, index: int, depth: int, kinds: Sequence[str]) -> str:
        rng = self.rng
        parent = BASE_LINK
        mount = (*rng.uniform(-0.3, 0.3, size=2), float(rng.uniform(0.1, 0.4)))
        prev_axis = None  # the previous joint's axis in the arm's base frame
        prev_massless = False
        frame = np.eye(3)  # orientation of the current joint frame in the arm's base frame (at q = 0)
        for k in range(depth):
            kind = str(rng.choice(list(kinds)))
            axis = random_unit(rng)
            length = float(rng.uniform(0.05, 0.5))
            xyz = mount if k == 0 else tuple(rng.uniform(-0.3, 0.3, size=3) * length + (0.0, 0.0, length))
            rpy = tuple(rng.uniform(-math.pi, math.pi, size=3))
            frame = frame @ rotation_rpy(rpy)
            if prev_massless and prev_axis is not None:
                # behind a massless link, a joint (nearly) parallel to the previous one would move the
                # same bodies the same way: M singular. Draw the axis away from it.
                while abs(float((frame @ axis) @ prev_axis)) > 0.9:
                    axis = random_unit(rng)
            # a massless link is never the last nor follows another (two in a row could leave three
            # joint axes that move one body along dependent directions)
            link = self.body(f"arm{index}_link{k}", length, allow_massless=k < depth - 1 and not prev_massless)
            limits = None
            if kind == "revolute":
                lo = float(rng.uniform(-3.0, -0.5))
                limits = (lo, lo + float(rng.uniform(1.0, 5.0)))
            elif kind == "prismatic":
                lo = float(rng.uniform(-0.5, 0.0))
                limits = (lo, lo + float(rng.uniform(0.1, 1.0)))
            damping = float(rng.uniform(0.0, 2.0)) if self.damping and rng.random() < 0.6 else 0.0
            name = self.urdf.joint(
                f"arm{index}_joint{k}", kind, parent, link, xyz, rpy, axis, limits=limits, damping=damping
            )
            if limits is not None:
                self.limits[name] = limits
            self.joints.append((name, kind, axis))
            prev_axis, prev_massless, parent = frame @ axis, link in self.massless_links, link
        tool = self.urdf.link(f"arm{index}_tool")
        self.urdf.joint(
            f"arm{index}_tool_joint", "fixed", parent, tool, tuple(rng.uniform(-0.1, 0.1, size=3)), (0.0, 0.0, 0.0)
        )
        return tool


def random_robot(
    seed: int,
    *,
    kind: str | None = None,
    arms: int | None = None,
    max_depth: int = 4,
    joint_kinds: Sequence[str] = ARM_JOINT_KINDS,
    mass_range: tuple[float, float] = (0.05, 20.0),
    damping: bool = True,
    mimic: bool = True,
    locked: bool = True,
    passive: bool = True,
    massless: bool = True,
    defect: str | None = None,
) -> RandomRobot:
    """Generate a random wheeled mobile manipulator: a valid URDF and the matching platform spec.

    The platform is a box-like body (5-50 kg, a random valid inertia) carrying the wheels
    of one arrangement of :data:`~mm_dyn.testing.ARRANGEMENTS` (differential drive with 0-4
    passive casters at any trail and offset; 3-6 Swedish wheels at random positions, axles
    and roller angles with full mobility; four mecanum wheels of either handedness; 2-4
    powered casters; one steered wheel with 1-3 casters, class (2,1); a car-like base with
    Ackermann front steering, class (1,1); a swerve base of 2-4 steered modules, single
    wheels or PR2-type pairs, class (1,2); a skid-steer base with 2-3 wheels per side:
    :mod:`mm_dyn.testing_steered`), then 1-3 arms of 1-``max_depth`` joints (revolute, continuous or
    prismatic, each about a random unit axis at a random origin and orientation). Link
    masses are log-uniform in ``mass_range`` [kg], each inertia positive definite with the
    triangle inequality (:func:`mm_dyn._urdf_writer.random_inertia`). Sometimes an arm
    link is massless (never the last, never two in a row, the next joint axis at least
    25 deg from the previous one, so that the mass matrix stays positive definite), a
    joint mimics an earlier one, a joint is locked or passive; joints get random viscous
    damping. Every name is derived from the arm and joint index (``arm0_joint2``,
    ``arm0_tool``) or the wheel's place (``wheel_left``, ``wheel_front_right``, ``caster1_swivel``).

    Args:
        seed: Seed of the generator (``numpy.random.default_rng(seed)``).
        kind: Arrangement name; None draws one of :data:`ARRANGEMENTS`.
        arms: Number of arms (1-3 drawn when None).
        max_depth: Largest number of joints per arm (>= 1).
        joint_kinds: Arm joint types to draw from, a subset of ``ARM_JOINT_KINDS``.
        mass_range: (lowest, highest) link mass [kg], 0 < lowest <= highest.
        damping: Random ``<dynamics damping>`` on some joints.
        mimic: Sometimes a ``<mimic>`` joint.
        locked: Sometimes a locked arm joint.
        passive: Sometimes a passive arm joint.
        massless: Sometimes a massless intermediate arm link.
        defect: A deliberately broken variant, a key of the arrangement's ``defects``
            (e.g. ``"skid_steer"``, ``"split_axle"``, ``"zero_trail"``, ``"tilted_axle"``,
            ``"tilted_steering"``, ``"coincident_axles"``, ``"one_wheel_side"``); loading it must
            raise :attr:`RandomRobot.expected_error`. A defect of the spec itself (``"one_wheel_side"`` of
            ``skid_steer``) is raised by the spec's constructor here; it is caught when it is the
            expected error and kept as :attr:`RandomRobot.spec_error`, which ``load()`` raises.

    Returns:
        The :class:`RandomRobot`; ``.load()`` gives the :class:`~mm_dyn.MobileManipulator`.
    """
    if not isinstance(seed, int | np.integer) or isinstance(seed, bool) or seed < 0:
        raise InvalidArgumentError("seed", seed, "a non-negative integer")
    seed = int(seed)
    rng = np.random.default_rng(seed)
    if kind is None:
        kind = str(rng.choice(sorted(ARRANGEMENTS)))
    if kind not in ARRANGEMENTS:
        raise InvalidArgumentError("kind", kind, f"one of {sorted(ARRANGEMENTS)}")
    entry = ARRANGEMENTS[kind]
    if defect is not None and defect not in entry.defects:
        raise InvalidArgumentError("defect", defect, f"None or one of {sorted(entry.defects)} for kind {kind!r}")
    if arms is not None and (not isinstance(arms, int) or not 1 <= arms <= 10):
        raise InvalidArgumentError("arms", arms, "an integer from 1 to 10, or None")
    if not isinstance(max_depth, int) or max_depth < 1:
        raise InvalidArgumentError("max_depth", max_depth, "an integer >= 1")
    kinds = tuple(joint_kinds)
    if not kinds or any(k not in ARM_JOINT_KINDS for k in kinds):
        raise InvalidArgumentError("joint_kinds", joint_kinds, f"a non-empty subset of {ARM_JOINT_KINDS}")
    lo, hi = (float(x) for x in mass_range)
    if not (0 < lo <= hi < math.inf):
        raise InvalidArgumentError("mass_range", mass_range, "(lowest, highest) [kg] with 0 < lowest <= highest")
    name = f"random_{seed}"
    urdf = UrdfWriter(name)
    body_mass = float(rng.uniform(5.0, 50.0))
    urdf.link(BASE_LINK, body_mass, (*rng.uniform(-0.05, 0.05, size=2), 0.1), random_inertia(rng, body_mass, 0.6))
    builder = PlatformBuilder(urdf, rng, damping=damping)
    spec_error = None
    try:
        platform = entry.build(rng, builder, defect)
    except MmDynError as exc:  # the spec refused the defect: loading raises it (RandomRobot.spec_error)
        if defect is None or not isinstance(exc, entry.defects[defect]):
            raise
        platform, spec_error = None, exc
    n_arms = arms if arms is not None else int(rng.integers(1, 4))
    chain = _Arms(rng, urdf, (lo, hi), damping, massless)
    tools = [chain.arm(i, int(rng.integers(1, max_depth + 1)), kinds) for i in range(n_arms)]
    joints = [j[0] for j in chain.joints]
    free = list(joints)
    locked_joints: dict[str, float] = {}
    passive_joints: list[str] = []
    mimics: list[MimicSpec] = []
    if locked and len(free) > 1 and rng.random() < 0.3:
        j = free.pop(int(rng.integers(1, len(free))))
        lim = chain.limits.get(j, (-math.pi, math.pi))
        locked_joints[j] = float(rng.uniform(*lim))
    if mimic and len(free) > 1 and rng.random() < 0.3:
        k = int(rng.integers(1, len(free)))
        joint, primary = free[k], free[int(rng.integers(0, k))]
        free.remove(joint)
        spec = MimicSpec(
            joint, primary, float(rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 2.0)), float(rng.uniform(-0.2, 0.2))
        )
        mimics.append(spec)
        urdf.elements = [_add_mimic(e, spec) for e in urdf.elements]
    if passive and len(free) > 1 and rng.random() < 0.3:
        passive_joints.append(free.pop(int(rng.integers(0, len(free)))))
    return RandomRobot(
        seed=seed,
        name=name,
        urdf=urdf.text(),
        arrangement=kind,
        platform=platform,
        end_effector=tools[0],
        arm_joints=tuple(joints),
        wheel_joints=tuple(builder.wheel_joints),
        locked_joints=locked_joints,
        passive_joints=tuple(passive_joints),
        mimics=tuple(mimics),
        massless_links=tuple(chain.massless_links),
        defect=defect,
        expected_error=entry.defects[defect] if defect is not None else None,
        spec_error=spec_error,
    )


def _add_mimic(element: str, spec: MimicSpec) -> str:
    if not element.startswith(f'  <joint name="{spec.joint}" '):
        return element
    tag = f'    <mimic joint="{spec.primary}" multiplier="{spec.multiplier!r}" offset="{spec.offset!r}"/>\n  </joint>'
    return element.replace("\n  </joint>", "\n" + tag)


__all__ = [
    "ARM_JOINT_KINDS",
    "ARRANGEMENTS",
    "Arrangement",
    "PlatformBuilder",
    "RandomRobot",
    "random_robot",
    "register_arrangement",
    "steered_module",
]
