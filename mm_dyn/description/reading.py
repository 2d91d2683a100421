"""One reading of a robot description: the final URDF text, read once, for every consumer.

:func:`read_description` turns a ``.urdf`` or ``.urdf.xacro`` file into a
:class:`Description`: xacro is expanded (``$(find pkg)`` resolved by
:class:`~mm_dyn.description.packages.PackageIndex`), every mesh ``filename``
(``package://``, ``file://``, relative) that can be found is replaced by the
file's absolute path, and the resulting URDF text is checked once
(:func:`mm_dyn.urdf_validation.validate_urdf_xml`). Every consumer then reads
that same text:

- Pinocchio's kinematic model (:meth:`Description.model`, ``buildModelFromXML``);
- the ``<mimic>`` joints and the wheel geometry, from one yourdfpy parse
  (:attr:`Description.urdf`, without loading meshes);
- the wheel radii (:meth:`Description.wheel_radius`: a cylinder or sphere, or
  the vertices of a mesh, see :mod:`mm_dyn.description.meshes`);
- the visual geometry (:meth:`Description.visual_geometry`,
  ``buildGeomFromUrdfString``).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Literal

import pinocchio as pin

from ..exceptions import InvalidArgumentError, PackageNotFoundError, URDFError
from ..urdf_model import MimicSpec, unique_frame_names
from ..urdf_validation import validate_urdf_xml
from . import _unresolved
from .meshes import mesh_vertices, mesh_wheel_radius
from .packages import PackageIndex
from .xacro import XacroResult, expand_xacro

RadiusSource = Literal["primitive", "mesh", "given"]
#: The ``filename`` of a ``<mesh>`` or ``<texture>`` element (not of Gazebo's ``<plugin>``).
_FILENAME = re.compile(r"""(<(?:mesh|texture)\b[^>]*?\bfilename\s*=\s*)(["'])(.*?)\2""", re.S)


@dataclass(frozen=True)
class WheelRadius:
    """A wheel's radius and where it came from.

    Attributes:
        joint: The wheel joint.
        radius: The radius [m]; None when the description gives none.
        source: ``"primitive"`` (a ``<cylinder>`` or ``<sphere>`` of the wheel link),
            ``"mesh"`` (the vertices of the link's mesh), ``"given"`` (by the user); None without a radius.
        detail: The primitive (``"cylinder"``, ``"sphere"``) or the mesh file.
    """

    joint: str
    radius: float | None
    source: RadiusSource | None
    detail: str = ""

    def describe(self) -> str:
        """One line, e.g. ``wheel_left_joint: 0.0985 m, mesh (/.../wheel.stl)`` or ``..., primitive (cylinder)``."""
        if self.radius is None:
            return f"{self.joint}: no radius in the description (pass it)"
        return f"{self.joint}: {self.radius:.6g} m, {self.source}" + (f" ({self.detail})" if self.detail else "")


def is_xacro(path: Path, text: str) -> bool:
    """Whether ``path`` needs xacro: a ``.xacro`` file, or one with ``<xacro:...>`` elements.

    A finished URDF that only declares the xacro namespace (as xacro's output often
    does, TIAGo's among them) is read as it is.
    """
    return path.name.lower().endswith(".xacro") or "<xacro:" in text


def robot_name(path: Path) -> str:
    """The default robot name: the file name without ``.xacro`` and ``.urdf``."""
    name = path.name[: -len(".xacro")] if path.name.lower().endswith(".xacro") else path.name
    return Path(name).stem


def _escape(value: str, quote: str) -> str:
    return value.replace("&", "&amp;").replace("<", "&lt;").replace(quote, "&quot;" if quote == '"' else "&apos;")


@dataclass(eq=False)
class Description:
    """A robot description read once (see the module docstring).

    Attributes:
        path: The file given.
        xml: The final URDF text (xacro expanded, found mesh files as absolute paths).
        packages: Where packages were looked for.
        xacro: The xacro expansion (None for a plain URDF).
        meshes: {filename as written: the file found} for every mesh and texture found.
        missing: {filename as written: where it was looked for} for the ones not found.
    """

    path: Path
    xml: str = field(repr=False)
    packages: PackageIndex = field(repr=False)
    xacro: XacroResult | None = field(default=None, repr=False)
    meshes: dict[str, Path] = field(default_factory=dict, repr=False)
    missing: dict[str, str] = field(default_factory=dict)
    _radii: dict[str, WheelRadius] = field(default_factory=dict, init=False, repr=False)

    @property
    def name(self) -> str:
        """The default robot name (the file name without ``.xacro`` and ``.urdf``)."""
        return robot_name(self.path)

    def model(self) -> pin.Model:
        """Pinocchio's model of the description (fixed root), with unique frame names; a new one each call."""
        try:
            model = pin.buildModelFromXML(self.xml)
        except (RuntimeError, ValueError, IndexError, KeyError) as exc:
            raise URDFError(str(self.path), f"Pinocchio's URDF parser failed: {exc}") from exc
        return unique_frame_names(model)

    @cached_property
    def urdf(self):
        """The yourdfpy ``URDF`` of the same text (meshes not loaded)."""
        import yourdfpy  # noqa: PLC0415  (a dependency of mm-dyn)
        from lxml import etree  # noqa: PLC0415  (a dependency of yourdfpy)

        parser = etree.XMLParser(remove_blank_text=True, remove_comments=True, resolve_entities=False, no_network=True)
        try:  # strictly, and with no entity or network access: yourdfpy's own load would recover from bad XML
            root = etree.fromstring(self.xml.encode("utf-8"), parser)
        except etree.XMLSyntaxError as exc:
            raise URDFError(str(self.path), f"not well-formed XML: {exc}") from exc
        etree.cleanup_namespaces(root)
        try:  # the last step of yourdfpy.URDF.load, on the element parsed above
            return yourdfpy.URDF(
                robot=yourdfpy.URDF._parse_robot(xml_element=root),
                build_scene_graph=False,
                load_meshes=False,
                build_collision_scene_graph=False,
                load_collision_meshes=False,
            )
        except Exception as exc:  # yourdfpy raises many types on malformed files
            raise URDFError(str(self.path), f"yourdfpy could not read it: {exc}") from exc

    def mimics(self) -> list[MimicSpec]:
        """The ``<mimic>`` tags: q_joint = multiplier · q_primary + offset."""
        out = []
        for j in self.urdf.robot.joints:
            m = j.mimic
            if m is None:
                continue
            if not m.joint:
                raise URDFError(str(self.path), f"joint {j.name!r}: <mimic> without a joint attribute")
            out.append(MimicSpec(j.name, m.joint, float(m.multiplier), float(m.offset)))
        return out

    def _mesh_file(self, filename: str, joint: str) -> Path:
        path = Path(filename)
        if path.is_file():
            return path
        where = self.missing.get(filename) or f"no file {filename}"
        raise PackageNotFoundError(
            str(self.path),
            filename,
            self.packages.searched,
            f"wheel {joint!r}: its mesh {filename!r} not found ({where})",
        )

    def wheel_radius(self, joint: str) -> WheelRadius:
        """The radius of the wheel on ``joint``, from the description (computed once).

        The largest ``<cylinder>`` (or, failing that, ``<sphere>``) radius of the
        wheel link's collision and visual geometry; failing both, the largest
        radius of its collision meshes (or, failing those, its visual meshes)
        about the joint axis (:func:`~mm_dyn.description.meshes.mesh_wheel_radius`).

        Raises:
            PackageNotFoundError: the wheel's mesh cannot be found (the file and the directories searched).
            WheelError: the mesh is not centred on the spin axis.
        """
        if joint in self._radii:
            return self._radii[joint]
        urdf = self.urdf
        j = urdf.joint_map.get(joint)
        link = urdf.link_map.get(j.child) if j is not None else None
        result = WheelRadius(joint, None, None)
        if link is not None and j.type in ("revolute", "continuous"):  # other joints are refused as wheels later
            geoms = [g for g in list(link.collisions) + list(link.visuals) if g.geometry is not None]
            cyl = [g.geometry.cylinder.radius for g in geoms if g.geometry.cylinder is not None]
            sph = [g.geometry.sphere.radius for g in geoms if g.geometry.sphere is not None]
            meshes = [g for g in link.collisions if g.geometry is not None and g.geometry.mesh is not None]
            meshes = meshes or [g for g in link.visuals if g.geometry is not None and g.geometry.mesh is not None]
            if cyl or sph:
                result = WheelRadius(joint, float(max(cyl or sph)), "primitive", "cylinder" if cyl else "sphere")
            elif meshes:
                best = None
                for g in meshes:
                    file = self._mesh_file(g.geometry.mesh.filename, joint)
                    r = mesh_wheel_radius(
                        mesh_vertices(file), j.axis, g.origin, g.geometry.mesh.scale, joint=joint, file=str(file)
                    ).radius
                    if best is None or r > best[0]:
                        best = (r, str(file))
                result = WheelRadius(joint, best[0], "mesh", best[1])
        self._radii[joint] = result
        return result

    def wheel_radii(self, platform) -> tuple[WheelRadius, ...]:
        """Every wheel radius the platform needs: given ones as ``"given"``, the others from the description."""
        out = []
        for joint, given in platform.wheel_radius_specs():
            out.append(WheelRadius(joint, float(given), "given") if given is not None else self.wheel_radius(joint))
        return tuple(out)

    def visual_geometry(self, model: pin.Model) -> pin.GeometryModel:
        """Pinocchio's visual ``GeometryModel`` of the description for ``model`` (built from :meth:`model`).

        Raises:
            PackageNotFoundError: a visual mesh cannot be found (the file and the directories searched).
        """
        for link in self.urdf.robot.links:
            for g in link.visuals:
                mesh = g.geometry.mesh if g.geometry is not None else None
                if mesh is not None and not Path(mesh.filename).is_file():
                    where = self.missing.get(mesh.filename) or f"no file {mesh.filename}"
                    raise PackageNotFoundError(
                        str(self.path),
                        mesh.filename,
                        self.packages.searched,
                        f"the visual mesh {mesh.filename!r} of link {link.name!r} not found ({where})",
                    )
        dirs = [d for d in self.packages.searched if os.path.isdir(d)]
        try:
            return pin.buildGeomFromUrdfString(model, self.xml, pin.GeometryType.VISUAL, package_dirs=dirs)
        except (RuntimeError, ValueError) as exc:
            raise URDFError(
                str(self.path), f"its visual geometry could not be loaded ({exc}); pass package_dirs=[...]"
            ) from exc


def _resolve_meshes(text: str, base: Path, packages: PackageIndex) -> tuple[str, dict[str, Path], dict[str, str]]:
    found: dict[str, Path] = {}
    missing: dict[str, str] = {}

    def swap(m: re.Match) -> str:
        raw = m.group(3).strip()
        name = raw.replace("&amp;", "&").replace("&lt;", "<").replace("&quot;", '"').replace("&apos;", "'")
        path, where = packages.resolve(name, base)
        if path is None:
            pkg = _unresolved.package_in(name)  # a $(find pkg) of a package not found (see _unresolved)
            missing[name] = f"$(find {pkg}): ROS package {pkg!r} not found" if pkg else where
            return m.group(0)
        found[name] = path
        return f"{m.group(1)}{m.group(2)}{_escape(str(path), m.group(2))}{m.group(2)}"

    return _FILENAME.sub(swap, text), found, missing


def read_description(
    source: str | os.PathLike,
    *,
    package_dirs: Sequence[str | os.PathLike] | None = None,
    xacro_args: Mapping[str, object] | None = None,
) -> Description:
    """Read a ``.urdf`` or ``.urdf.xacro`` file once (see the module docstring).

    Args:
        source: The file.
        package_dirs: Directories with ROS packages (or packages themselves), searched
            before ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH`` for ``$(find pkg)``
            and ``package://pkg/...``.
        xacro_args: Arguments of a xacro file, {name: value} (``name:=value`` for ``xacro``).

    Returns:
        The :class:`Description`.

    Raises:
        URDFError: the file is missing, a directory, or not a URDF.
        XacroError, PackageNotFoundError: xacro failed, or a ``$(find pkg)`` is not found.
        InvalidArgumentError: ``xacro_args`` for a file that is not xacro, or unknown to it.
    """
    path = Path(source)
    if path.is_dir():
        raise URDFError(str(path), "it is a directory, not a URDF file")
    if not path.is_file():
        raise URDFError(str(path), "no such file")
    text = path.read_text(errors="replace")
    packages = PackageIndex(package_dirs or (), source=path)
    expanded = None
    if is_xacro(path, text):
        expanded = expand_xacro(path, xacro_args, packages, text)
        text = expanded.xml
    elif xacro_args:
        raise InvalidArgumentError(
            "xacro_args", dict(xacro_args), f"none: {path.name} is not a xacro file (no .xacro suffix or xacro tags)"
        )
    if "<robot" not in text:
        raise URDFError(str(path), "not a URDF file (no <robot> element)")
    text, found, missing = _resolve_meshes(text, path.parent.resolve(), packages)
    validate_urdf_xml(text, str(path))
    return Description(path, text, packages, expanded, found, missing)
