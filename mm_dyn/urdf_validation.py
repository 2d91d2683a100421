"""Checks on URDF text before any parser builds a model from it: :func:`validate_urdf_xml`.

The XML is read with the standard library's expat parser configured so that it expands
no entity and reads no file: a document type declaration that declares any entity
(the "billion laughs" expansion bomb, ``SYSTEM`` entities that would read local files or
URLs) or names an external DTD is refused at that declaration, before anything is
expanded (:func:`parse_safely`). The document is
then checked as a URDF, and every problem is a :class:`~mm_dyn.exceptions.URDFError` that
names the element at fault:

- ``<robot>`` is the root; every ``<link>`` and ``<joint>`` has a unique non-empty name;
- joint types are ``revolute``, ``continuous``, ``prismatic`` or ``fixed`` (mm-dyn models
  1-DOF joints; ``floating`` and ``planar`` are refused with the supported list);
- each joint's ``<parent>`` and ``<child>`` name existing links, no link is the child of
  two joints, exactly one link is the root (not two, not none: a loop), every link is
  reachable from it;
- numbers (``<origin>``, ``<axis>``, ``<mass>``, ``<inertia>``, ``<limit>``, ``<dynamics>``,
  ``<mimic>``, geometry sizes) parse and are finite with ``|x| <= MAX_MAGNITUDE`` (joint
  limits: finite, any size, as files write ±1e16 for "none"); masses,
  damping, friction, effort and velocity limits are ``>= 0``; ``lower <= upper``; revolute
  and prismatic joints have a ``<limit>``;
- an inertia is positive semi-definite (principal moments, up to
  ``INERTIA_RELATIVE_TOLERANCE`` of the largest plus ``INERTIA_ABSOLUTE_TOLERANCE``); one
  that breaks the triangle inequality ``I_1 <= I_2 + I_3`` gives a :class:`URDFWarning` and
  loads (many published files, PR2's and ANYmal's among them, carry such inertias; they
  keep the mass matrix positive definite);
- an ``<axis>`` is not the zero vector (a non-unit axis is normalised by the parser, as
  URDF specifies, so it is accepted);
- a ``<mimic>`` names another existing joint and mimic joints form no cycle;
- a moving joint that carries no mass (no link below it has a positive ``<mass>``, as
  in grippers published with massless fingers) gives a :class:`URDFWarning`: it makes
  the mass matrix singular unless it is locked (``locked_joints=[...]``);
- at most ``MAX_LINKS`` links and ``MAX_CHARACTERS`` characters.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
import xml.parsers.expat
from collections.abc import Iterable

import numpy as np

from .exceptions import URDFError

#: Joint types mm-dyn models.
SUPPORTED_JOINT_TYPES: tuple[str, ...] = ("revolute", "continuous", "prismatic", "fixed")
#: Joint types of the URDF format that mm-dyn refuses (more than one degree of freedom).
UNSUPPORTED_JOINT_TYPES: tuple[str, ...] = ("floating", "planar")
#: Largest magnitude of any number in a URDF [m, kg, kg·m², rad, N, N·m, ...].
MAX_MAGNITUDE = 1e9
#: An inertia's principal moments may break positivity or the triangle inequality by this much
#: [kg·m²] (plus the relative tolerance): real files carry such rounding (TIAGo's antenna links
#: have a moment of -3.5e-8 kg·m²), which changes no dynamics that matters.
INERTIA_ABSOLUTE_TOLERANCE = 1e-6
#: Relative tolerance of the inertia checks (of the largest principal moment).
INERTIA_RELATIVE_TOLERANCE = 1e-6
#: Largest number of links (a real robot has tens to a few hundred).
MAX_LINKS = 5000
#: Largest document [characters].
MAX_CHARACTERS = 50_000_000


class URDFWarning(UserWarning):
    """A URDF that loads but holds doubtful values (an inertia against the triangle inequality, a massless joint)."""


class _Refused(Exception):
    """Raised inside the expat handlers; becomes a URDFError."""


def _no_entities(*_args) -> None:
    raise _Refused("the document declares an XML entity; URDF files need none and mm-dyn expands none")


def _no_external(*_args) -> None:
    raise _Refused("the document refers to an external entity; mm-dyn reads no file or URL named in a URDF")


def _no_external_dtd(name, system_id, public_id, _has_internal_subset) -> None:
    if system_id or public_id:
        raise _Refused(
            f"the document type declaration names an external DTD ({system_id or public_id!r}); "
            "mm-dyn reads no file or URL named in a URDF"
        )


def parse_safely(text: str, source: str) -> ET.Element:
    """The element tree of ``text``, parsed without expanding any entity or reading any file.

    A first pass of expat (no element callbacks, so at C speed) refuses a document type
    declaration that names an external DTD or declares any entity, before anything could
    be expanded; the element tree is then built by ElementTree's C parser, which with no
    entity declared and no external subset has nothing to expand or fetch.

    Raises:
        URDFError: not well-formed XML, or a document that declares entities or names an external DTD.
    """
    guard = xml.parsers.expat.ParserCreate()
    guard.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    guard.StartDoctypeDeclHandler = _no_external_dtd
    guard.EntityDeclHandler = _no_entities
    guard.UnparsedEntityDeclHandler = _no_entities
    guard.ExternalEntityRefHandler = _no_external
    try:
        guard.Parse(text, True)
    except _Refused as exc:
        raise URDFError(source, f"{exc} (line {guard.CurrentLineNumber})") from None
    except xml.parsers.expat.ExpatError as exc:
        reason = xml.parsers.expat.ErrorString(exc.code)
        raise URDFError(source, f"not well-formed XML: {reason} (line {exc.lineno}, column {exc.offset})") from None
    try:
        return ET.fromstring(text)
    except ET.ParseError as exc:
        raise URDFError(source, f"not well-formed XML: {exc}") from None


def _where(elem: ET.Element, parent: ET.Element | None = None) -> str:
    name = elem.get("name")
    own = f"<{elem.tag} name={name!r}>" if name is not None else f"<{elem.tag}>"
    if parent is None:
        return own
    pname = parent.get("name")
    return f"<{parent.tag} name={pname!r}> {own}" if pname is not None else own


def _numbers(source: str, text: str | None, count: int, what: str, bound: float = MAX_MAGNITUDE) -> list[float]:
    parts = (text or "").split()
    if len(parts) != count:
        raise URDFError(source, f"{what} must hold {count} number(s), got {text!r}")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise URDFError(source, f"{what} must hold numbers, got {text!r}") from None
    for x in values:
        if not math.isfinite(x) or abs(x) > bound:
            limit = f" with |x| <= {bound:g}" if math.isfinite(bound) else ""
            raise URDFError(source, f"{what} holds {x!r}: numbers must be finite{limit}")
    return values


def _attr(
    source: str,
    elem: ET.Element,
    attr: str,
    where: str,
    *,
    required: bool,
    nonnegative: bool = False,
    bound: float = MAX_MAGNITUDE,
):
    value = elem.get(attr)
    if value is None:
        if required:
            raise URDFError(source, f"{where} has no {attr!r} attribute")
        return None
    (x,) = _numbers(source, value, 1, f"{where} {attr}", bound)
    if nonnegative and x < 0:
        raise URDFError(source, f"{where} {attr} = {x!r} is negative; it must be >= 0")
    return x


def _origin(source: str, elem: ET.Element, where: str) -> None:
    for o in elem.findall("origin"):
        for attr in ("xyz", "rpy"):
            if o.get(attr) is not None:
                _numbers(source, o.get(attr), 3, f"{where} <origin {attr}>")


def _inertial(source: str, link: ET.Element) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return
    where = _where(link)
    _origin(source, inertial, where + " <inertial>")
    mass = inertial.find("mass")
    if mass is None:
        raise URDFError(source, f"{where} <inertial> has no <mass>")
    _attr(source, mass, "value", f"{where} <mass>", required=True, nonnegative=True)
    inertia = inertial.find("inertia")
    if inertia is None:
        raise URDFError(source, f"{where} <inertial> has no <inertia>")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    vals = {k: _attr(source, inertia, k, f"{where} <inertia>", required=True) for k in keys}
    matrix = np.array(
        [
            [vals["ixx"], vals["ixy"], vals["ixz"]],
            [vals["ixy"], vals["iyy"], vals["iyz"]],
            [vals["ixz"], vals["iyz"], vals["izz"]],
        ]
    )
    moments = np.linalg.eigvalsh(matrix)
    tol = INERTIA_RELATIVE_TOLERANCE * float(np.abs(moments).max()) + INERTIA_ABSOLUTE_TOLERANCE
    if moments[0] < -tol:
        raise URDFError(
            source, f"{where} <inertia> is not positive semi-definite (principal moments {moments.tolist()})"
        )
    if moments[2] > moments[0] + moments[1] + tol:
        warnings.warn(
            f"{source}: {where} <inertia> violates the triangle inequality: principal moments "
            f"{moments.tolist()} (the largest exceeds the sum of the other two; no rigid body has such an "
            "inertia); loaded as written",
            URDFWarning,
            stacklevel=4,
        )


def _geometry(source: str, link: ET.Element) -> None:
    for tag in ("visual", "collision"):
        for item in link.findall(tag):
            where = _where(link) + f" <{tag}>"
            _origin(source, item, where)
            geom = item.find("geometry")
            if geom is None:
                continue
            for shape, attrs in (("cylinder", ("radius", "length")), ("sphere", ("radius",))):
                for s in geom.findall(shape):
                    for a in attrs:
                        x = _attr(source, s, a, f"{where} <{shape}>", required=True, nonnegative=True)
                        if x == 0:
                            raise URDFError(source, f"{where} <{shape}> {a} is 0; it must be > 0")
            for s in geom.findall("box"):
                for x in _numbers(source, s.get("size"), 3, f"{where} <box size>"):
                    if x <= 0:
                        raise URDFError(source, f"{where} <box size> holds {x!r}; sizes must be > 0")
            for s in geom.findall("mesh"):
                if not s.get("filename"):
                    raise URDFError(source, f"{where} <mesh> has no filename")
                if s.get("scale") is not None:
                    _numbers(source, s.get("scale"), 3, f"{where} <mesh scale>")


def _names(source: str, elems: Iterable[ET.Element], tag: str) -> dict[str, ET.Element]:
    out: dict[str, ET.Element] = {}
    for e in elems:
        name = e.get("name")
        if not name:
            raise URDFError(source, f"a <{tag}> has no name")
        if name in out:
            raise URDFError(source, f"two <{tag}> elements are named {name!r}; names must be unique")
        out[name] = e
    return out


def _joint(source: str, joint: ET.Element, links: dict[str, ET.Element]) -> tuple[str, str]:
    where = _where(joint)
    jtype = joint.get("type")
    if jtype in UNSUPPORTED_JOINT_TYPES:
        raise URDFError(
            source,
            f"{where} is of type {jtype!r}, which mm-dyn does not support: it models 1-DOF joints "
            f"{SUPPORTED_JOINT_TYPES[:3]} and fixed joints (the planar base is its own)",
        )
    if jtype not in SUPPORTED_JOINT_TYPES:
        raise URDFError(source, f"{where} has type {jtype!r}; valid types are {SUPPORTED_JOINT_TYPES}")
    ends = []
    for tag in ("parent", "child"):
        elems = joint.findall(tag)
        if len(elems) != 1 or not elems[0].get("link"):
            raise URDFError(source, f"{where} needs exactly one <{tag} link=...>")
        link = elems[0].get("link")
        if link not in links:
            raise URDFError(source, f"{where} names the {tag} link {link!r}, which the file does not define")
        ends.append(link)
    if ends[0] == ends[1]:
        raise URDFError(source, f"{where} has link {ends[0]!r} as both parent and child (a loop)")
    _origin(source, joint, where)
    axis = joint.find("axis")
    if axis is not None and jtype != "fixed":
        vec = _numbers(source, axis.get("xyz", "1 0 0"), 3, f"{where} <axis xyz>")
        if math.sqrt(sum(x * x for x in vec)) < 1e-9:
            raise URDFError(source, f"{where} <axis xyz={axis.get('xyz')!r}> is the zero vector; give a unit axis")
    limit = joint.find("limit")
    if jtype in ("revolute", "prismatic") and limit is None:
        raise URDFError(source, f"{where} is {jtype} but has no <limit lower=... upper=... effort=... velocity=...>")
    if limit is not None:
        lw = f"{where} <limit>"
        lo = _attr(source, limit, "lower", lw, required=False, bound=math.inf)
        hi = _attr(source, limit, "upper", lw, required=False, bound=math.inf)
        for a in ("effort", "velocity"):
            _attr(source, limit, a, lw, required=False, nonnegative=True, bound=math.inf)
        if lo is not None and hi is not None and lo > hi and jtype != "continuous":
            raise URDFError(source, f"{lw} lower = {lo!r} > upper = {hi!r}")
    dyn = joint.find("dynamics")
    if dyn is not None:
        for a in ("damping", "friction"):
            _attr(source, dyn, a, f"{where} <dynamics>", required=False, nonnegative=True)
    mimic = joint.find("mimic")
    if mimic is not None:
        for a in ("multiplier", "offset"):
            _attr(source, mimic, a, f"{where} <mimic>", required=False)
    return ends[0], ends[1]


def _tree(source: str, links: dict[str, ET.Element], edges: dict[str, tuple[str, str]]) -> None:
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    for jname, (parent, child) in edges.items():
        if child in parent_of:
            raise URDFError(
                source,
                f"<link name={child!r}> is the child of two joints, {parent_of[child]!r} and {jname!r} "
                "(a kinematic loop; URDF describes trees)",
            )
        parent_of[child] = jname
        children.setdefault(parent, []).append(child)
    roots = [name for name in links if name not in parent_of]
    if len(roots) > 1:
        shown = ", ".join(repr(r) for r in roots[:6]) + (f", ... ({len(roots)} in all)" if len(roots) > 6 else "")
        raise URDFError(source, f"the links {shown} are all roots (no parent joint); a URDF tree has one root")
    if not roots:
        raise URDFError(source, "every link is the child of a joint, so there is no root: the joints form a loop")
    seen = {roots[0]}
    stack = [roots[0]]
    while stack:
        for c in children.get(stack.pop(), ()):
            if c not in seen:
                seen.add(c)
                stack.append(c)
    cut = [n for n in links if n not in seen]
    if cut:
        raise URDFError(
            source, f"the links {cut[:6]} are not connected to the root {roots[0]!r}: their joints form a loop"
        )


def _mass(link: ET.Element) -> float:
    mass = link.find("inertial/mass")
    return float(mass.get("value")) if mass is not None else 0.0


def _moving_mass(
    source: str, links: dict[str, ET.Element], joints: dict[str, ET.Element], edges: dict[str, tuple[str, str]]
) -> None:
    """Every moving joint carries mass: otherwise its column of the mass matrix is zero (singular)."""
    children: dict[str, list[str]] = {}
    for parent, child in edges.values():
        children.setdefault(parent, []).append(child)
    below: dict[str, float] = {}

    def subtree(link: str) -> float:  # iterative: a chain of thousands of links
        stack, order = [link], []
        while stack:
            x = stack.pop()
            order.append(x)
            stack.extend(c for c in children.get(x, ()) if c not in below)
        for x in reversed(order):
            below[x] = _mass(links[x]) + sum(below[c] for c in children.get(x, ()))
        return below[link]

    for name, (_, child) in edges.items():
        if joints[name].get("type") != "fixed" and joints[name].find("mimic") is None:
            if (below[child] if child in below else subtree(child)) <= 0.0:
                warnings.warn(
                    f"{source}: {_where(joints[name])} moves no mass: its child link {child!r} and every link "
                    "below it have no <inertial> (or zero mass), so the mass matrix is singular and the dynamics "
                    "raise SingularConfigurationError; lock the joint (locked_joints=[...]), or give a link below "
                    "it a mass",
                    URDFWarning,
                    stacklevel=4,
                )


def _mimics(source: str, joints: dict[str, ET.Element]) -> None:
    target: dict[str, str] = {}
    for name, joint in joints.items():
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        other = mimic.get("joint")
        if not other:
            raise URDFError(source, f"{_where(joint)} <mimic> has no joint attribute")
        if other == name:
            raise URDFError(source, f"{_where(joint)} <mimic joint={other!r}> mimics itself")
        if other not in joints:
            raise URDFError(
                source, f"{_where(joint)} <mimic> names the joint {other!r}, which the file does not define"
            )
        target[name] = other
    for start in target:
        chain, j = [start], target[start]
        while j in target:
            if j in chain:
                cycle = [*chain[chain.index(j) :], j]
                raise URDFError(source, f"the <mimic> joints form a cycle: {' -> '.join(cycle)}")
            chain.append(j)
            j = target[j]


def validate_urdf_xml(text: str, source: str) -> None:
    """Check URDF text for what would make a wrong or unsafe model; return None when it is usable.

    Safe on hostile input: no entity is expanded and no file or URL is read (see the
    module's docstring for every check). Pinocchio then parses the same text.

    Args:
        text: The URDF document.
        source: Its path or name, for the messages.

    Raises:
        URDFError: naming the element at fault and what is valid.
    """
    if not isinstance(text, str):
        raise URDFError(source, f"the description must be text (str), got {type(text).__name__}")
    if len(text) > MAX_CHARACTERS:
        raise URDFError(source, f"the file has {len(text)} characters; mm-dyn reads at most {MAX_CHARACTERS}")
    root = parse_safely(text, source)
    if root.tag != "robot":
        raise URDFError(source, f"the root element is <{root.tag}>, not <robot>")
    link_elems = root.findall("link")
    if not link_elems:
        raise URDFError(source, "<robot> has no <link>")
    if len(link_elems) > MAX_LINKS:
        raise URDFError(source, f"the file has {len(link_elems)} links; mm-dyn loads at most {MAX_LINKS}")
    links = _names(source, link_elems, "link")
    joints = _names(source, root.findall("joint"), "joint")
    for link in links.values():
        _inertial(source, link)
        _geometry(source, link)
    edges = {name: _joint(source, j, links) for name, j in joints.items()}
    _tree(source, links, edges)
    _mimics(source, joints)
    _moving_mass(source, links, joints, edges)


__all__ = [
    "INERTIA_ABSOLUTE_TOLERANCE",
    "INERTIA_RELATIVE_TOLERANCE",
    "MAX_CHARACTERS",
    "MAX_LINKS",
    "MAX_MAGNITUDE",
    "SUPPORTED_JOINT_TYPES",
    "UNSUPPORTED_JOINT_TYPES",
    "URDFWarning",
    "parse_safely",
    "validate_urdf_xml",
]
