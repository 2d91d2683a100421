"""From a robot description to the Pinocchio model of a mobile manipulator.

Helpers of :func:`mm_dyn.load` and :func:`mm_dyn.compose`, working on the one
reading of each description (:mod:`mm_dyn.description`): make frame names
unique, put the planar base joints under the root link, lock joints
(Pinocchio's ``buildReducedModel``) and assemble the visual geometry.

Names that clash: a URDF may use one name for a link and a joint (Unitree's z1
has a link and a fixed joint ``gripperStator``). The link keeps the name as a
frame; the joint's frame is renamed ``<name>_joint`` (``_joint2``, ... if that
is taken too), so every frame can be looked up by name. Joint names (the
coordinates) are not changed.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .exceptions import InvalidArgumentError, JointNotFoundError, URDFError

BASE_JOINT_NAMES: tuple[str, str, str] = ("platform_x", "platform_y", "platform_yaw")
PLATFORM_FRAME = "platform"
#: Frame types in the order a name is looked up.
FRAME_TYPE_ORDER = (
    pin.FrameType.BODY,
    pin.FrameType.OP_FRAME,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.JOINT,
    pin.FrameType.SENSOR,
)


@dataclass(frozen=True)
class MimicSpec:
    """A ``<mimic>`` tag of a URDF: q_joint = multiplier · q_primary + offset."""

    joint: str
    primary: str
    multiplier: float
    offset: float


def find_frame(model: pin.Model, name: str) -> int | None:
    """Index of the frame called ``name``, looked up by type (body, operational, joint); None if absent."""
    if not isinstance(name, str) or not model.existFrame(name):
        return None
    for ftype in FRAME_TYPE_ORDER:
        if model.existFrame(name, ftype):
            return model.getFrameId(name, ftype)
    return None


def unique_frame_names(model: pin.Model) -> pin.Model:
    """The model with every frame name unique (a link keeps its name, a clashing joint frame gets ``_joint``)."""
    seen: dict[str, list[int]] = {}
    for i, f in enumerate(model.frames):
        seen.setdefault(f.name, []).append(i)
    clashes = {n: ids for n, ids in seen.items() if len(ids) > 1}
    if not clashes:
        return model
    taken = set(seen)
    for name, ids in clashes.items():
        order = {t: k for k, t in enumerate(FRAME_TYPE_ORDER)}
        ids = sorted(ids, key=lambda i: order.get(model.frames[i].type, 99))
        for i in ids[1:]:
            f = model.frames[i]
            suffix = "_joint" if f.type in (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT) else "_frame"
            new, k = name + suffix, 2
            while new in taken:
                new, k = f"{name}{suffix}{k}", k + 1
            taken.add(new)
            f.name = new
            model.frames[i] = f
    return model


def base_model() -> tuple[pin.Model, int]:
    """The planar base (``platform_x``, ``platform_y``, ``platform_yaw``) and its ``platform`` frame."""
    base = pin.Model()
    parent = 0
    for jm, name in zip((pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()), BASE_JOINT_NAMES, strict=True):
        parent = base.addJoint(parent, jm, pin.SE3.Identity(), name)
        base.addJointFrame(parent)
    frame = base.addFrame(
        pin.Frame(
            PLATFORM_FRAME, parent, base.getFrameId(BASE_JOINT_NAMES[2]), pin.SE3.Identity(), pin.FrameType.OP_FRAME
        )
    )
    return base, frame


def append(parent: pin.Model, child: pin.Model, frame: int, placement: pin.SE3, source: str) -> pin.Model:
    """pin.appendModel with its failures as URDFError naming the source."""
    try:
        return pin.appendModel(parent, child, frame, placement)
    except (RuntimeError, ValueError, IndexError, KeyError) as exc:
        raise URDFError(source, f"Pinocchio could not assemble the model: {exc}") from exc


def match_joints(model: pin.Model, patterns: Sequence[str], what: str) -> list[str]:
    """Joint names of ``model`` (base excluded) matching names or glob patterns; each pattern must match."""
    names = list(model.names)[4:]
    out: list[str] = []
    for p in patterns:
        if not isinstance(p, str) or not p:
            raise InvalidArgumentError(what, p, "joint names or glob patterns such as 'hand_*'")
        hit = [n for n in names if fnmatch.fnmatchcase(n, p)]
        if not hit:
            raise JointNotFoundError(p, names, f"{what} entry (name or glob pattern)")
        out += [n for n in hit if n not in out]
    return out


def normalize_locked(locked) -> dict[str, float | None]:
    """``locked_joints`` as {pattern: value or None}: a name, a list of names/patterns or a dict."""
    if locked is None:
        return {}
    if isinstance(locked, str):
        return {locked: None}
    if isinstance(locked, Mapping):
        out = {}
        for k, v in locked.items():
            if v is not None:
                try:
                    v = float(v)
                except (TypeError, ValueError) as exc:
                    raise InvalidArgumentError("locked_joints", {k: v}, "a value [rad or m] or None") from exc
                if not math.isfinite(v):
                    raise InvalidArgumentError("locked_joints", {k: v}, "a finite value [rad or m]")
            out[k] = v
        return out
    if isinstance(locked, Sequence):
        return dict.fromkeys(locked)
    raise InvalidArgumentError(
        "locked_joints", locked, "joint names or glob patterns, or a dict {name or pattern: value}"
    )


def lock_joints(
    model: pin.Model, locked: Mapping[str, float | None], mimics: Sequence[MimicSpec], protected: set[str]
) -> tuple[pin.Model, list[int], np.ndarray, dict[str, float], list[MimicSpec]]:
    """Freeze joints with ``pin.buildReducedModel``.

    Returns:
        (reduced model, locked joint ids in ``model``, reference configuration of
        ``model``, {locked joint: value}, the mimic joints that stay).
    """
    values: dict[str, float] = {}
    for pattern, val in locked.items():
        for name in match_joints(model, [pattern], "locked_joints"):
            if name in protected:
                raise InvalidArgumentError(
                    "locked_joints", name, "joints that are not wheels or caster joints of the platform"
                )
            jid = model.getJointId(name)
            if val is None:
                lo, hi = model.lowerPositionLimit, model.upperPositionLimit
                j = model.joints[jid]
                val = float(np.clip(0.0, lo[j.idx_q], hi[j.idx_q])) if j.nq == 1 else 0.0
            values[name] = val
    # a joint that mimics a locked joint is locked with it
    for m in mimics:
        if m.primary in values and m.joint not in values and model.existJointName(m.joint):
            values[m.joint] = m.multiplier * values[m.primary] + m.offset
    kept = [m for m in mimics if m.joint not in values]
    if not values:
        return model, [], pin.neutral(model), {}, kept
    qref = pin.neutral(model)
    ids = []
    for name, val in values.items():
        jid = model.getJointId(name)
        j = model.joints[jid]
        if j.nq == 1:
            qref[j.idx_q] = val
        elif j.nq == 2:
            qref[j.idx_q], qref[j.idx_q + 1] = math.cos(val), math.sin(val)
        else:
            raise InvalidArgumentError("locked_joints", name, "1-DOF joints")
        ids.append(jid)
    ids.sort()
    try:
        reduced = pin.buildReducedModel(model, ids, qref)
    except (RuntimeError, ValueError) as exc:
        raise URDFError(model.name, f"Pinocchio could not lock {sorted(values)}: {exc}") from exc
    return unique_frame_names(reduced), ids, qref, values, kept


def prefixed(model: pin.Model, prefix: str, names: set[str]) -> pin.Model:
    """Copy of ``model`` with ``prefix`` before every joint and frame name in ``names``."""
    out = model.copy()
    for i, f in enumerate(out.frames):
        if f.name in names:
            f.name = prefix + f.name
            out.frames[i] = f
    for i in range(out.njoints):
        if out.names[i] in names:
            out.names[i] = prefix + out.names[i]
    return out


def visual_from_urdf(base, parts, locked_ids=(), qref=None) -> pin.GeometryModel:
    """Visual geometry of base + appended descriptions, built like the kinematic model.

    Each part is (description, model_built_from_it, model_to_append, placement, mount_frame_id[, prefix]),
    the description a :class:`~mm_dyn.description.Description` (its ``visual_geometry``);
    geometry names that an earlier part already uses get the part's prefix (default ``arm_``).
    With ``locked_ids``, the geometry follows the same ``buildReducedModel``.
    """
    geom = pin.GeometryModel()
    combined_model = base
    for desc, parsed, appended, placement, fid, *prefix in parts:
        g = desc.visual_geometry(parsed)
        taken = {go.name for go in geom.geometryObjects}
        for i, go in enumerate(g.geometryObjects):
            if go.name in taken:  # e.g. the platform's and the arm's base_link_0
                go.name = (prefix[0] if prefix else "arm_") + go.name
                g.geometryObjects[i] = go
        combined_model, geom = pin.appendModel(combined_model, appended, geom, g, fid, placement)
    if locked_ids:
        _, geom = pin.buildReducedModel(combined_model, geom, list(locked_ids), qref)
    return geom
