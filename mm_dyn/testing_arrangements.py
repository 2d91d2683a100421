"""Random wheel arrangements for :func:`mm_dyn.testing.random_robot`, one per wheel kind mm-dyn supports.

Each arrangement writes its wheels (and casters) onto the platform body of a
:class:`PlatformBuilder` and returns the matching :class:`~mm_dyn.Platform` spec. A new
wheel kind is one function and one :func:`register_arrangement` call::

    def my_wheels(rng, b, defect):
        ...  # b.wheel(...), b.caster(...), mm_dyn.testing.steered_module(b, ...)
        return mm_dyn.SomePlatform(...)

    register_arrangement("my_wheels", my_wheels, defects={"...": mm_dyn.PlatformError})

``defects`` name deliberately broken variants of the arrangement (``defect=`` of
:func:`~mm_dyn.testing.random_robot`) and the mm-dyn error that loading them must raise.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ._urdf_writer import UrdfWriter, cylinder, cylinder_inertia, rpy_z_to, unit
from .exceptions import InvalidArgumentError, MmDynError, PlatformError, WheelError
from .platforms import Caster, DifferentialDrive, Mecanum, Omnidirectional, Platform, Wheel

BASE_LINK = "base_link"


@dataclass
class PlatformBuilder:
    """Writes wheels and casters on the platform body ``base_link`` of a :class:`UrdfWriter`.

    Attributes:
        urdf: The writer.
        rng: Random generator.
        damping: Whether wheel joints get random viscous damping.
        wheel_joints: Names of the wheel and caster joints written.
    """

    urdf: UrdfWriter
    rng: np.random.Generator
    damping: bool = True
    wheel_joints: list[str] = field(default_factory=list)

    def _damping(self) -> float:
        return float(self.rng.uniform(0.0, 0.2)) if self.damping and self.rng.random() < 0.5 else 0.0

    def wheel(
        self,
        name: str,
        center,
        axle,
        radius: float,
        parent: str = BASE_LINK,
        kind: str = "continuous",
    ) -> str:
        """A wheel joint ``name`` (its link ``name + '_link'``) with its centre [m] and axle in the parent frame."""
        axle = unit(axle)
        width = radius * float(self.rng.uniform(0.2, 0.6))
        mass = float(self.rng.uniform(0.2, 2.0))
        geom = cylinder(radius, width, rpy_z_to(axle)) if abs(axle[2]) < 1e-9 else cylinder(radius, width)
        link = self.urdf.link(name + "_link", mass, inertia=cylinder_inertia(mass, radius, width, axle), geometry=geom)
        limits = (-math.pi, math.pi) if kind == "revolute" else None
        self.urdf.joint(name, kind, parent, link, xyz=center, axis=axle, limits=limits, damping=self._damping())
        self.wheel_joints.append(name)
        return name

    def caster(
        self, name: str, position, radius: float, trail: float, actuated: bool, swivel_axis=(0.0, 0.0, 1.0)
    ) -> Caster:
        """A castor at ``position`` (x, y) [m]: swivel joint ``name + '_swivel'``, wheel joint ``name + '_wheel'``."""
        rng = self.rng
        height = radius + float(rng.uniform(0.02, 0.1))
        fork = self.urdf.link(
            name + "_fork", float(rng.uniform(0.05, 0.5)), inertia=np.diag([1e-4, 1e-4, 1e-4]) * rng.uniform(1, 10)
        )
        sign = float(rng.choice([-1.0, 1.0]))
        swivel = self.urdf.joint(
            name + "_swivel",
            "continuous",
            BASE_LINK,
            fork,
            xyz=(position[0], position[1], height),
            axis=sign * unit(swivel_axis),
            damping=self._damping(),
        )
        beta = float(rng.uniform(-math.pi, math.pi))
        offset = np.array([-trail * math.cos(beta), -trail * math.sin(beta), radius - height])
        axle = float(rng.choice([-1.0, 1.0])) * np.array([-math.sin(beta), math.cos(beta), 0.0])
        wheel = self.wheel(name + "_wheel", offset, axle, radius, parent=fork)
        self.wheel_joints.append(swivel)
        return Caster(swivel=swivel, wheel=wheel, actuated=actuated)


ArrangementFn = Callable[[np.random.Generator, PlatformBuilder, "str | None"], Platform]


@dataclass(frozen=True)
class Arrangement:
    """A registered wheel arrangement.

    Attributes:
        name: Its name (``kind=`` of :func:`~mm_dyn.testing.random_robot`).
        build: ``build(rng, builder, defect) -> Platform``.
        defects: Defect name -> the mm-dyn error class loading such a robot raises.
    """

    name: str
    build: ArrangementFn
    defects: Mapping[str, type[MmDynError]]


ARRANGEMENTS: dict[str, Arrangement] = {}


def register_arrangement(
    name: str, build: ArrangementFn, defects: Mapping[str, type[MmDynError]] | None = None
) -> Arrangement:
    """Add a wheel arrangement to :data:`ARRANGEMENTS` (and so to :func:`~mm_dyn.testing.random_robot`).

    Args:
        name: Its name, unique.
        build: ``build(rng, builder, defect) -> Platform``; ``defect`` is None or a key of ``defects``.
        defects: Broken variants it can write and the error each must raise when loaded.
    """
    if not isinstance(name, str) or not name or name in ARRANGEMENTS:
        raise InvalidArgumentError("name", name, f"a new arrangement name (taken: {sorted(ARRANGEMENTS)})")
    entry = Arrangement(name, build, dict(defects or {}))
    ARRANGEMENTS[name] = entry
    return entry


def _radius(rng: np.random.Generator) -> float:
    return float(rng.uniform(0.03, 0.15))


def _passive_casters(rng: np.random.Generator, b: PlatformBuilder, count: int, defect: str | None) -> list[Caster]:
    out = []
    for i in range(count):
        pos = rng.uniform(-0.4, 0.4, size=2)
        trail = 0.0 if (defect == "zero_trail" and i == 0) else float(rng.uniform(0.01, 0.06))
        axis = (0.2, 0.0, 1.0) if (defect == "tilted_swivel" and i == 0) else (0.0, 0.0, 1.0)
        out.append(b.caster(f"caster{i}", pos, _radius(rng) * 0.5, trail, actuated=False, swivel_axis=axis))
    return out


def differential_drive(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """Two fixed wheels on one axle (at a random yaw and offset), 0-4 passive casters."""
    r = _radius(rng)
    psi = float(rng.uniform(-math.pi, math.pi))  # direction of the axle in the platform frame
    axle = np.array([math.cos(psi), math.sin(psi), 0.0])
    mid = rng.uniform(-0.2, 0.2, size=2)
    half = float(rng.uniform(0.1, 0.4))
    left_c = np.array([mid[0] + half * axle[0], mid[1] + half * axle[1], r])
    right_c = np.array([mid[0] - half * axle[0], mid[1] - half * axle[1], r])
    if defect == "split_axle":  # parallel axles that are not one line: no differential drive
        fwd = np.array([-axle[1], axle[0], 0.0])
        right_c = right_c + 0.2 * fwd
    left_axle = axle if defect != "tilted_axle" else unit(axle + np.array([0.0, 0.0, 0.3]))
    left = b.wheel("wheel_left", left_c, float(rng.choice([-1.0, 1.0])) * left_axle, r)
    right = b.wheel("wheel_right", right_c, float(rng.choice([-1.0, 1.0])) * axle, r)
    if defect == "skid_steer":  # a second axle, its wheels named as constrained wheels too: the base locks
        fwd = float(rng.uniform(0.2, 0.4)) * np.array([-axle[1], axle[0], 0.0])
        extra = [b.wheel(f"wheel_{s}2", c + fwd, axle, r) for s, c in (("left", left_c), ("right", right_c))]
        return Platform([Wheel(j) for j in (left, right, *extra)], independent="wheels")
    n_casters = int(rng.integers(0, 5))
    if defect in ("zero_trail", "tilted_swivel"):
        n_casters = max(n_casters, 1)
    casters = _passive_casters(rng, b, n_casters, defect)
    return DifferentialDrive(left, right, casters=casters)


def _swedish_layout(rng: np.random.Generator, count: int) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """(centre, axle, roller angle) per wheel such that the base velocity fixes every wheel speed with rank 3."""
    while True:
        rho = float(rng.uniform(0.15, 0.5))
        start = float(rng.uniform(-math.pi, math.pi))
        out, rows = [], []
        for i in range(count):
            theta = start + 2 * math.pi * i / count + float(rng.uniform(-0.3, 0.3))
            p = np.array([rho * math.cos(theta), rho * math.sin(theta)])
            alpha = theta + float(rng.uniform(-0.6, 0.6))  # axle roughly radial
            a = np.array([math.cos(alpha), math.sin(alpha)])
            gamma = float(rng.choice([-1.0, 1.0]) * rng.uniform(math.radians(25), math.radians(90)))
            t = np.array([-a[1], a[0]])
            u = math.cos(gamma) * a + math.sin(gamma) * t
            rows.append([u[0], u[1], p[0] * u[1] - p[1] * u[0]])
            out.append((p, a, gamma))
        sv = np.linalg.svd(np.array(rows) / np.array([1.0, 1.0, rho]), compute_uv=False)
        if sv[-1] > 0.2:  # full mobility, well conditioned
            return out


def swedish(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """3-6 Swedish wheels at random positions, axles and roller angles (25-90 deg) with full mobility."""
    count = int(rng.integers(3, 7))
    r = _radius(rng)
    wheels = []
    for i, (p, a, gamma) in enumerate(_swedish_layout(rng, count)):
        axle = float(rng.choice([-1.0, 1.0])) * np.array([a[0], a[1], 0.0])
        if defect == "tilted_axle" and i == 0:
            axle = unit(axle + np.array([0.0, 0.0, 0.5]))
        joint = b.wheel(f"wheel{i}", (p[0], p[1], r), axle, r)
        wheels.append(Wheel(joint, "swedish", roller_angle=gamma))
    casters = _passive_casters(rng, b, int(rng.integers(0, 2)), defect)
    return Omnidirectional(wheels, casters=casters)


def mecanum(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """Four mecanum wheels at (±l, ±w), either handedness, axles along ±y."""
    r = _radius(rng)
    l, w = rng.uniform(0.15, 0.4, size=2)
    names = {}
    for key, (sx, sy) in {
        "front_left": (1, 1),
        "front_right": (1, -1),
        "rear_left": (-1, 1),
        "rear_right": (-1, -1),
    }.items():
        axle = (0.0, float(rng.choice([-1.0, 1.0])), 0.0)
        names[key] = b.wheel(f"wheel_{key}", (sx * l, sy * w, r), axle, r)
    angles = None
    if rng.random() < 0.5:  # the other handedness
        angles = {
            "front_left": -math.pi / 4,
            "front_right": math.pi / 4,
            "rear_left": math.pi / 4,
            "rear_right": -math.pi / 4,
        }
    return Mecanum(**names, roller_angles=angles)


def powered_casters(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """2-4 powered casters (PR2-like): omnidirectional, over-actuated."""
    count = int(rng.integers(2, 5))
    casters = []
    start = float(rng.uniform(-math.pi, math.pi))
    for i in range(count):
        theta = start + 2 * math.pi * i / count + float(rng.uniform(-0.4, 0.4))
        rho = float(rng.uniform(0.15, 0.4))
        trail = 0.0 if (defect == "zero_trail" and i == 0) else float(rng.uniform(0.01, 0.06))
        pos = (rho * math.cos(theta), rho * math.sin(theta))
        casters.append(b.caster(f"caster{i}", pos, _radius(rng) * 0.6, trail, actuated=True))
    return Omnidirectional([], casters=casters)


register_arrangement(
    "differential_drive",
    differential_drive,
    {
        "split_axle": PlatformError,
        "skid_steer": PlatformError,
        "tilted_axle": WheelError,
        "zero_trail": WheelError,
        "tilted_swivel": WheelError,
    },
)
register_arrangement("swedish", swedish, {"tilted_axle": WheelError})
register_arrangement("mecanum", mecanum)
register_arrangement("powered_casters", powered_casters, {"zero_trail": WheelError})
