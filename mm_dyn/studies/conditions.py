"""Conditions a study varies from run to run: parameter scaling, payloads, initial offsets.

Each condition resolves its targets on the nominal plant once (:meth:`resolve`, which
checks every name), draws its values from a run's generator (:meth:`draw`) and applies
them to a freshly built plant (:func:`apply_conditions`):

- ``scale``: multiply a parameter of some bodies (or joints) by a factor a > 0:
  ``mass`` (m → a m, centre of mass and rotational inertia about it kept),
  ``inertia`` (I_c → a I_c, the rotational inertia about the centre of mass),
  ``com`` (c → a c, the centre of mass in the body frame) or ``damping``
  (d_j → a d_j, viscous coefficient [N·m·s/rad]); one factor per target, or one
  shared by all (``shared = true``);
- ``payload``: a point mass m_p [kg] rigidly fixed at a frame's origin;
- ``initial_offset``: q_r(0) = q_d(0) + δ for chosen tracked coordinates [m or rad].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import StudySpecError
from .samplers import Normal, Uniform, distribution_from_dict

#: Kinds of a ``[[conditions]]`` entry.
CONDITION_KINDS: tuple[str, ...] = ("initial_offset", "payload", "scale")
#: Parameters a ``scale`` condition can multiply.
SCALE_PARAMETERS: tuple[str, ...] = ("com", "damping", "inertia", "mass")

_KEYS = {
    "scale": {"kind", "parameter", "bodies", "joints", "shared", "distribution", "low", "high", "mean", "std"},
    "payload": {"kind", "frame", "distribution", "low", "high", "mean", "std"},
    "initial_offset": {"kind", "coordinates", "distribution", "low", "high", "mean", "std"},
}


def body_names(robot) -> dict[str, int]:
    """Bodies that carry inertia, by the name of their first body frame (URDF link) -> joint id."""
    m = robot.model
    out: dict[str, int] = {}
    for f in m.frames:
        j = f.parentJoint
        if f.type == pin.FrameType.BODY and j > 0 and m.inertias[j].mass > 0 and j not in out.values():
            out[f.name] = j
    return out


def _targets(requested, options: list[str], key: str, aliases: dict[str, str] | None = None) -> tuple[str, ...]:
    if requested is None or requested == "all":
        return tuple(options)
    if isinstance(requested, str):
        requested = [requested]
    if not isinstance(requested, list | tuple) or not requested:
        raise StudySpecError(key, requested, "'all' or a non-empty list of names")
    out = []
    for name in requested:
        name = (aliases or {}).get(name, name)
        if name not in options:
            raise StudySpecError(key, name, ["all", *options])
        out.append(name)
    return tuple(out)


@dataclass(frozen=True)
class Condition:
    """One ``[[conditions]]`` entry, resolved on the nominal plant.

    Attributes:
        kind: ``"scale"``, ``"payload"`` or ``"initial_offset"``.
        parameter: For ``scale``: ``"mass"``, ``"inertia"``, ``"com"`` or ``"damping"``.
        targets: Bodies (link names), joints, one frame, or tracked coordinates.
        distribution: Of the factor [-], payload mass [kg] or offset [m or rad].
        shared: One value for every target instead of one each.
    """

    kind: str
    parameter: str
    targets: tuple[str, ...]
    distribution: Uniform | Normal
    shared: bool = False

    def labels(self) -> list[str]:
        """Column names of the drawn values, e.g. ``scale.mass.link2``."""
        if self.kind == "scale":
            return [f"scale.{self.parameter}.{t}" for t in self.targets]
        return [f"{self.kind}.{t}" for t in self.targets]

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """Values of this condition for one run (in target order)."""
        if self.shared:
            x = self.distribution.sample(rng)
            return dict.fromkeys(self.labels(), x)
        return {lab: self.distribution.sample(rng) for lab in self.labels()}

    def to_dict(self) -> dict:
        d = {"kind": self.kind, **self.distribution.to_dict()}
        if self.kind == "scale":
            d["parameter"] = self.parameter
            d["joints" if self.parameter == "damping" else "bodies"] = list(self.targets)
            d["shared"] = self.shared
        elif self.kind == "payload":
            d["frame"] = self.targets[0]
        else:
            d["coordinates"] = list(self.targets)
        return d


def condition_from_dict(entry: dict, robot, where: str) -> Condition:
    """Check one ``[[conditions]]`` table against the nominal plant and resolve its targets."""
    if not isinstance(entry, dict):
        raise StudySpecError(where, entry, "a table with a 'kind' key")
    kind = entry.get("kind")
    if kind not in CONDITION_KINDS:
        raise StudySpecError(f"{where}.kind", kind, CONDITION_KINDS)
    for k in entry:
        if k not in _KEYS[kind]:
            raise StudySpecError(f"{where}.{k}", entry[k], f"a key of a '{kind}' condition: {sorted(_KEYS[kind])}")
    dist = distribution_from_dict(entry, where)
    lo, _ = dist.support()
    if kind == "scale":
        par = entry.get("parameter")
        if par not in SCALE_PARAMETERS:
            raise StudySpecError(f"{where}.parameter", par, SCALE_PARAMETERS)
        if lo <= 0:
            raise StudySpecError(
                f"{where}.{'low' if isinstance(dist, Uniform) else 'mean'}",
                lo,
                "positive scale factors (a uniform low > 0; a normal mean − 4·std > 0)",
            )
        if par == "damping":
            options = [n for n in robot.coordinate_names[3:]]
            requested = entry.get("joints", "all")
            if requested == "all":
                requested = [n for n, d in zip(robot.coordinate_names, robot.damping, strict=True) if d > 0]
            targets = _targets(requested, options, f"{where}.joints")
        else:
            bodies = body_names(robot)
            aliases = {robot.model.names[j]: b for b, j in bodies.items()}
            targets = _targets(entry.get("bodies", "all"), list(bodies), f"{where}.bodies", aliases)
        shared = entry.get("shared", False)
        if not isinstance(shared, bool):
            raise StudySpecError(f"{where}.shared", shared, "true or false")
        return Condition(kind, par, targets, dist, shared)
    if kind == "payload":
        frame = entry.get("frame", robot.end_effector)
        options = [f.name for f in robot.model.frames][1:]
        if frame not in options:
            raise StudySpecError(f"{where}.frame", frame, options)
        if lo < 0:
            raise StudySpecError(f"{where}.low", lo, "payload masses ≥ 0 [kg]")
        return Condition(kind, "mass", (frame,), dist)
    options = list(robot.reduced_velocity_names)
    targets = _targets(entry.get("coordinates", "all"), options, f"{where}.coordinates")
    return Condition(kind, "offset", targets, dist)


def apply_conditions(robot, conditions, values: dict[str, float]) -> np.ndarray:
    """Change a freshly built plant in place by one run's values; return the initial offset δ (nv,).

    Args:
        robot: The plant (its own Pinocchio model; it is edited and refreshed).
        conditions: The resolved :class:`Condition` entries.
        values: The run's drawn values, by label.

    Returns:
        δ of the tracked coordinates, shape (nv,) [m or rad] (zeros without an offset condition).
    """
    m = robot.model
    bodies = body_names(robot)
    damping = robot.damping.copy()
    offset = np.zeros(robot.nv)
    names = list(robot.reduced_velocity_names)
    for cond in conditions:
        for target, label in zip(cond.targets, cond.labels(), strict=True):
            x = values[label]
            if cond.kind == "scale" and cond.parameter == "damping":
                damping[robot.coordinate_names.index(target)] *= x
            elif cond.kind == "scale":
                j = bodies[target]
                inertia = m.inertias[j]
                mass, c, i_c = inertia.mass, inertia.lever.copy(), inertia.inertia.copy()
                if cond.parameter == "mass":
                    mass *= x
                elif cond.parameter == "inertia":
                    i_c *= x
                else:
                    c *= x
                m.inertias[j] = pin.Inertia(mass, c, i_c)
            elif cond.kind == "payload":
                f = m.frames[m.getFrameId(target)]
                j = f.parentJoint
                m.inertias[j] = m.inertias[j] + pin.Inertia(x, f.placement.translation.copy(), np.zeros((3, 3)))
            else:
                offset[names.index(target)] += x
    robot.refresh()
    robot.damping = damping
    return offset


__all__ = ["CONDITION_KINDS", "SCALE_PARAMETERS", "Condition", "apply_conditions", "body_names", "condition_from_dict"]
